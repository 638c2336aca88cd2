"""The old path of :mod:`herdphys.engine.sim` (the simulation).

Kept so that plugin files written against it keep working. New code imports the public names
from :mod:`herdphys`, or from :mod:`herdphys.engine.sim`.
"""

from herdphys.engine.sim import *  # noqa: F403
