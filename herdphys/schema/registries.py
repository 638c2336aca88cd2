"""The registries behind two world keys: ``herd.model.kind`` and ``robots.dynamics``.

They live with the schema because the schema validates those keys against them (a world is
checked before any engine exists); what they build lives further up, and each layer adds its
own entries as a plugin does, so that the schema names no layer above it: herd models from
:mod:`herdphys.model` (``register_herd_model`` in :mod:`herdphys.model.herd_models`), robot
dynamics from :mod:`herdphys.engine` (``register_dynamics`` in
:mod:`herdphys.engine.dynamics`). herdphys's own entries are lazy ``module:attr`` strings added
by those packages' ``__init__``, which the loader imports before it validates a world, so
validating a world imports neither model nor dynamics until it names one; a plugin's entries
are added when its file is imported, before the world that names them is validated.
"""

from __future__ import annotations

from typing import Any

from herdphys.schema.registry import Registry

HERD_MODELS: Registry[Any, Any] = Registry("herd model")
"""``herd.model.kind``: a :class:`~herdphys.schema.world.HerdModelSpec` subclass (the
parameters) and the :class:`~herdphys.model.herd_models.HerdModel` it builds."""

ROBOT_DYNAMICS: Registry[Any, Any] = Registry("robot dynamics")
"""``robots.dynamics``: a :class:`~herdphys.engine.dynamics.Dynamics` class (as both spec and
build: a dynamics' parameters, such as ``robots.unicycle``, are keys of ``robots``)."""


def known(registry: Registry[Any, Any], name: str) -> str:
    """``name`` if ``registry`` knows it (asking its ``on_missing`` hook, such as installed
    packages' entry points, only for a name it lacks); else ValueError with the registry's
    "did you mean" message."""
    if name in registry or registry.get(name) is not None:
        return name
    raise ValueError(f"{registry.unknown(name)}; a plugin adds more (--plugin FILE, or "
                     "plugins: in the world)")
