"""Leader controllers and collision-aware layers, registered by name.

``hold`` keeps the robots still; ``fixed_gain`` is the paper's Method 1, ``adaptive_gain`` its
Method 2 and ``potential_field`` its Method 3; ``collect_drive`` drives a herd from behind
(Strömbom 2014) and ``lead_herd`` leads while cows follow and drives otherwise (Strömbom
2026); ``stockman`` drives cattle by working their flight zones; ``gentle``, ``unblock`` and
``slide`` are the shipped layers (:mod:`herdphys.controllers.layers`). The interface and the
registries are in :mod:`herdphys.controllers.base`. Each method's and layer's module is
imported when a world first names it (or when it is asked for as
``herdphys.controllers.fixed_gain``, say).
"""

from __future__ import annotations

import importlib
from types import ModuleType

from herdphys.controllers.base import (
    CONTROLLERS,
    DEFAULT_METHOD,
    LAYERS,
    Context,
    Controller,
    Layer,
    RegistrationError,
    build_controller,
    register,
    register_layer,
)

build = build_controller

_SUBMODULES = ("adaptive_gain", "collect_drive", "fixed_gain", "hold", "layers", "lead_herd",
               "potential_field", "stockman", "tracking")


def __getattr__(name: str) -> ModuleType:
    """The shipped controllers' modules, imported on first use."""
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["CONTROLLERS", "DEFAULT_METHOD", "LAYERS", "Context", "Controller", "Layer",
           "RegistrationError", "build", "build_controller", "register", "register_layer"]
