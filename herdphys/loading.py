"""The old path of :mod:`herdphys.io.loading` (loading world files).

Kept so that plugin files written against it keep working; importing it warns once
(DeprecationWarning). New code imports the public names from :mod:`herdphys`.
"""

from herdphys import _moved
from herdphys.io.loading import *  # noqa: F403

_moved("herdphys.loading", "herdphys.io.loading")
