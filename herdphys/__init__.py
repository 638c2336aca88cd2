"""herdphys: robots leading a herd of cows, in a 2-D rigid-body physics engine.

The public names, for plugins and scripts: everything a plugin needs comes from here::

    from herdphys import Controller, ControllerSpec, Positive, register, load_world, run_world

Each is imported from its module on first use (PEP 562), so ``import herdphys`` costs nothing:
a command or a plugin pays only for what it touches. The modules they come from stay
importable by their own paths (``herdphys.schema.world``, ``herdphys.io.loading``, ...); the
old paths ``herdphys.world``, ``herdphys.state``, ``herdphys.sim`` and ``herdphys.loading`` keep
working, with a DeprecationWarning. The simulation core (this package without
:mod:`herdphys.render`) never imports pygame or matplotlib.
"""

from __future__ import annotations

import importlib as _importlib
import typing as _typing
import warnings as _warnings

from herdphys.schema.version import __version__

_FIELD_TYPES = ("Coordinate", "Count", "CountOrZero", "Damping", "Extent", "Fraction", "Name",
                "NonNegative", "Number", "Positive", "Vec2")
"""The world file's number and name types, for a plugin's spec fields."""

_PUBLIC = {
    "World": "herdphys.schema.world",
    "ControllerSpec": "herdphys.schema.world",
    "LayerSpec": "herdphys.schema.world",
    "HerdModelSpec": "herdphys.schema.world",
    **dict.fromkeys(_FIELD_TYPES, "herdphys.schema.world"),
    "load_world": "herdphys.io.loading",
    "parse_world": "herdphys.io.loading",
    "Simulation": "herdphys.engine.sim",
    "run_world": "herdphys.run",
    "Controller": "herdphys.controllers.base",
    "Context": "herdphys.controllers.base",
    "Layer": "herdphys.controllers.base",
    "register": "herdphys.controllers.base",
    "register_layer": "herdphys.controllers.base",
    "Telemetry": "herdphys.schema.rows",
    "Reporter": "herdphys.engine.metrics",
    "MetricState": "herdphys.engine.metrics",
    "register_metric": "herdphys.engine.metrics",
    "HerdModel": "herdphys.model.herd_models",
    "HerdContext": "herdphys.model.herd_models",
    "SteeringModel": "herdphys.model.herd_models",
    "register_herd_model": "herdphys.model.herd_models",
    "Dynamics": "herdphys.engine.dynamics",
    "register_dynamics": "herdphys.engine.dynamics",
    "SimState": "herdphys.model.state",
    "COW": "herdphys.model.state",
    "ROBOT": "herdphys.model.state",
    "njit": "herdphys.model.kernels",
}
"""Each public name and the module it lives in (``__all__`` and the imports for type checkers
below say the same: tests/test_face.py holds them to it)."""

__all__ = ["COW", "ROBOT", "Context", "Controller", "ControllerSpec", "Coordinate", "Count",
           "CountOrZero", "Damping", "Dynamics", "Extent", "Fraction", "HerdContext", "HerdModel",
           "HerdModelSpec", "Layer", "LayerSpec", "MetricState", "Name", "NonNegative", "Number",
           "Positive", "Reporter", "SimState", "Simulation", "SteeringModel", "Telemetry", "Vec2",
           "World", "__version__", "load_world", "njit", "parse_world", "register",
           "register_dynamics", "register_herd_model", "register_layer", "register_metric",
           "run_world"]

if _typing.TYPE_CHECKING:
    from herdphys.controllers.base import Context, Controller, Layer, register, register_layer
    from herdphys.engine.dynamics import Dynamics, register_dynamics
    from herdphys.engine.metrics import MetricState, Reporter, register_metric
    from herdphys.engine.sim import Simulation
    from herdphys.io.loading import load_world, parse_world
    from herdphys.model.herd_models import (
        HerdContext,
        HerdModel,
        SteeringModel,
        register_herd_model,
    )
    from herdphys.model.kernels import njit
    from herdphys.model.state import COW, ROBOT, SimState
    from herdphys.run import run_world
    from herdphys.schema.rows import Telemetry
    from herdphys.schema.world import (
        ControllerSpec,
        Coordinate,
        Count,
        CountOrZero,
        Damping,
        Extent,
        Fraction,
        HerdModelSpec,
        LayerSpec,
        Name,
        NonNegative,
        Number,
        Positive,
        Vec2,
        World,
    )


def __getattr__(name: str) -> _typing.Any:
    """A public name, imported from its module the first time it is asked for."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'herdphys' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names only (not this module's helpers, nor the subpackages it has loaded)."""
    return sorted(__all__)


def _moved(old: str, new: str) -> None:
    """Warn that module ``old`` is an old path: once, since a shim's import runs once, and on
    the line that imported it (warnings skips the import machinery's frames)."""
    _warnings.warn(f"{old} is an old import path: import from herdphys (or {new})",
                   DeprecationWarning, stacklevel=3)
