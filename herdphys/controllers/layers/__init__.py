"""The collision-aware layers herdphys ships: ``gentle``, ``unblock`` and ``slide``.

Each is written only against the public controller interface (:mod:`herdphys.controllers.base`,
:mod:`herdphys.model.state`, :mod:`herdphys.model.mapgeometry`), exactly as a plugin would be, and
registers itself with :func:`~herdphys.controllers.base.register_layer`; they are the
interface's proof and its examples (docs/controllers.md). Stack them on any method:

    controller: {method: fixed_gain, collision_aware: [gentle, unblock, slide]}

Each is imported when a world first names it (the layer registry knows them by name).
"""

from __future__ import annotations

import importlib
from types import ModuleType

_SUBMODULES = ("gentle", "slide", "unblock")


def __getattr__(name: str) -> ModuleType:
    """The layers' modules, imported on first use."""
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["gentle", "slide", "unblock"]
