"""The old path of :mod:`herdphys.io.loading` (loading world files).

Kept so that plugin files written against it keep working. New code imports the public names
from :mod:`herdphys`, or from :mod:`herdphys.io.loading`.
"""

from herdphys.io.loading import *  # noqa: F403
