"""The old path of :mod:`herdphys.model.state` (the state arrays a controller reads).

Kept so that plugin files written against it keep working. New code imports the public names
from :mod:`herdphys`, or from :mod:`herdphys.model.state`.
"""

from herdphys.model.state import *  # noqa: F403
