"""herdphys: robots leading a herd of cows, in a 2-D rigid-body physics engine.

The public names, for plugins and scripts::

    from herdphys import Controller, ControllerSpec, register, load_world, run_world

Each is imported from its module on first use (PEP 562), so ``import herdphys`` costs nothing:
a command or a plugin pays only for what it touches. The modules they come from stay
importable by their own paths (``herdphys.schema.world``, ``herdphys.io.loading``, ...). The
simulation core (this package without :mod:`herdphys.render`) never imports pygame or
matplotlib.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from herdphys.schema.version import __version__

_PUBLIC = {
    "World": "herdphys.schema.world",
    "ControllerSpec": "herdphys.schema.world",
    "LayerSpec": "herdphys.schema.world",
    "HerdModelSpec": "herdphys.schema.world",
    "load_world": "herdphys.io.loading",
    "Simulation": "herdphys.engine.sim",
    "run_world": "herdphys.run",
    "Controller": "herdphys.controllers.base",
    "Layer": "herdphys.controllers.base",
    "register": "herdphys.controllers.base",
    "register_layer": "herdphys.controllers.base",
    "Reporter": "herdphys.engine.metrics",
    "register_metric": "herdphys.engine.metrics",
    "HerdModel": "herdphys.model.herd_models",
    "register_herd_model": "herdphys.model.herd_models",
    "Dynamics": "herdphys.engine.dynamics",
    "register_dynamics": "herdphys.engine.dynamics",
}
"""Each public name and the module it lives in (``__all__`` and the imports for type checkers
below say the same: tests/test_face.py holds them to it)."""

__all__ = ["Controller", "ControllerSpec", "Dynamics", "HerdModel", "HerdModelSpec", "Layer",
           "LayerSpec", "Reporter", "Simulation", "World", "__version__", "load_world",
           "register", "register_dynamics", "register_herd_model", "register_layer",
           "register_metric", "run_world"]

if TYPE_CHECKING:
    from herdphys.controllers.base import Controller, Layer, register, register_layer
    from herdphys.engine.dynamics import (  # type: ignore[import-not-found, unused-ignore]
        Dynamics,
        register_dynamics,
    )
    from herdphys.engine.metrics import (  # type: ignore[attr-defined, unused-ignore]
        Reporter,
        register_metric,
    )
    from herdphys.engine.sim import Simulation
    from herdphys.io.loading import load_world
    from herdphys.model.herd_models import (  # type: ignore[import-not-found, unused-ignore]
        HerdModel,
        register_herd_model,
    )
    from herdphys.run import run_world
    from herdphys.schema.world import ControllerSpec, HerdModelSpec, LayerSpec, World


def __getattr__(name: str) -> Any:
    """A public name, imported from its module the first time it is asked for."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'herdphys' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
