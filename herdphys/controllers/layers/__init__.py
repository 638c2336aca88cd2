"""The collision-aware layers herdphys ships: ``gentle``, ``unblock`` and ``slide``.

Each is written only against the public controller interface (:mod:`herdphys.controllers.base`,
:mod:`herdphys.model.state`, :mod:`herdphys.model.mapgeometry`), exactly as a plugin would be, and
registers itself with :func:`~herdphys.controllers.base.register_layer`; they are the
interface's proof and its examples (docs/controllers.md). Stack them on any method:

    controller: {method: fixed_gain, collision_aware: [gentle, unblock, slide]}
"""

from herdphys.controllers.layers import gentle, slide, unblock

__all__ = ["gentle", "slide", "unblock"]
