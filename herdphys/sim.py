"""The old path of :mod:`herdphys.engine.sim` (the simulation).

Kept so that plugin files written against it keep working; importing it warns once
(DeprecationWarning). New code imports the public names from :mod:`herdphys`.
"""

from herdphys import _moved
from herdphys.engine.sim import *  # noqa: F403

_moved("herdphys.sim", "herdphys.engine.sim")
