"""``herdphys schema``: the world file schema as JSON Schema (for editors and validators).

The world's own schema names only the bases of its extensible sections (a controller, a
layer, a herd model). Here each becomes ``oneOf`` every registered one, herdphys's and the
plugins' given with ``--plugin``, so that an editor checks a plugin's keys as it does the
shipped ones. ``--controller NAME`` prints one controller's (or layer's) parameters.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from herdphys.controllers import CONTROLLERS, LAYERS
from herdphys.model import HERD_MODELS
from herdphys.schema.errors import UsageError
from herdphys.schema.registry import Registry
from herdphys.schema.world import ControllerSpec, HerdModelSpec, LayerSpec, World

EXTENSIBLE: tuple[tuple[type, Registry[Any, Any], str], ...] = (
    (ControllerSpec, CONTROLLERS, "controller"),
    (LayerSpec, LAYERS, "layer"),
    (HerdModelSpec, HERD_MODELS, "herd model"),
)
"""Each base a world names, the registry of what may stand in its place, and its label."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--controller", metavar="NAME",
                        help="print the parameters of one controller or layer instead "
                             f"(shipped: {', '.join(CONTROLLERS.names())}; "
                             f"layers: {', '.join(LAYERS.names())}; --plugin adds more)")


def main(args: argparse.Namespace) -> int:
    if args.controller is None:
        schema = world_schema()
    else:
        schema = spec_of(args.controller).model_json_schema()
    print(json.dumps(schema, indent=2))
    return 0


def spec_of(name: str) -> Any:
    """The spec class of the controller or layer ``name`` (a plugin's included)."""
    for registry in (CONTROLLERS, LAYERS):
        found = registry.get(name)
        if found is not None:
            return found.spec
    raise UsageError(f"--controller {name}: {CONTROLLERS.unknown(name)} (nor a layer: "
                     f"{', '.join(LAYERS.names())}; a plugin adds more: --plugin FILE)")


def world_schema() -> dict[str, Any]:
    """The world's JSON Schema with every registered controller, layer and herd model."""
    schema = World.model_json_schema()
    defs: dict[str, Any] = schema.setdefault("$defs", {})
    unions: dict[str, Any] = {}
    for base, registry, label in EXTENSIBLE:
        choices: list[dict[str, Any]] = []
        for name in registry.names():
            spec_schema = registry[name].spec.model_json_schema(
                ref_template="#/$defs/{model}")
            defs.update(spec_schema.pop("$defs", {}))
            key = f"{label} {name}"
            defs[key] = spec_schema
            choices.append({"$ref": f"#/$defs/{key}"})
        if base is LayerSpec:   # a layer may be given by its name alone
            choices.append({"type": "string", "enum": registry.names()})
        unions[base.__name__] = {"oneOf": choices,
                                 "description": f"one of the registered {label}s"}
    defs.update(unions)   # last: a spec's own $defs hold the bases it refers to
    return schema
