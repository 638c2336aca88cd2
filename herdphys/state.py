"""The old path of :mod:`herdphys.model.state` (the state arrays a controller reads).

Kept so that plugin files written against it keep working; importing it warns once
(DeprecationWarning). New code imports the public names from :mod:`herdphys`.
"""

from herdphys import _moved
from herdphys.model.state import *  # noqa: F403

_moved("herdphys.state", "herdphys.model.state")
