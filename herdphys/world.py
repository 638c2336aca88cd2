"""The old path of :mod:`herdphys.schema.world` (the world file's models).

Kept so that plugin files written against it keep working. New code imports the public names
from :mod:`herdphys`, or from :mod:`herdphys.schema.world`.
"""

from herdphys.schema.world import *  # noqa: F403
