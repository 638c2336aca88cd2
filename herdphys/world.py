"""The old path of :mod:`herdphys.schema.world` (the world file's models).

Kept so that plugin files written against it keep working; importing it warns once
(DeprecationWarning). New code imports the public names from :mod:`herdphys`.
"""

from herdphys import _moved
from herdphys.schema.world import *  # noqa: F403

_moved("herdphys.world", "herdphys.schema.world")
