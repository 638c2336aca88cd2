"""``herdphys check-controller NAME [--world W] [--plugin X]``: does a controller conform?

See :mod:`herdphys.run.conformance` for the checks. Exit 0 when it conforms, 1 naming the check
that failed.
"""

from __future__ import annotations

import argparse

from herdphys.schema.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("name", metavar="NAME",
                        help="a controller method (fixed_gain, ...) or a layer (gentle, ...)")
    parser.add_argument("--world", default=None, metavar="WORLD",
                        help="world to check it on (default: a small world with a path, a "
                             "goal, a danger region and a fence)")
    parser.add_argument("--layers", default="", metavar="L1,L2",
                        help="layers to stack on the controller while checking it: names "
                             "separated by commas (gentle,slide)")
    parser.add_argument("--steps", type=int, default=200,
                        help="steps per run (default 200)")


def main(args: argparse.Namespace) -> int:
    from herdphys.run.conformance import check_controller

    if args.steps < 1:
        raise UsageError(f"--steps {args.steps}: must be >= 1")
    layers = [x.strip() for x in args.layers.split(",") if x.strip()]
    check_layer_names(args.layers, layers)
    report = check_controller(args.name, args.world, args.steps, layers)
    print("\n".join(report.lines()))
    return 0 if report.conforms else 1


def check_layer_names(given: str, layers: list[str]) -> None:
    """Refuse ``--layers`` that names no registered layer: a usage error (exit 2), not a
    controller that fails to conform."""
    import difflib

    from herdphys.controllers import LAYERS
    from herdphys.io import plugins

    if any(name not in LAYERS for name in layers):
        plugins.load_entry_points()
    unknown = [name for name in layers if name not in LAYERS]
    if not unknown:
        return
    name = unknown[0]
    close = difflib.get_close_matches(name.strip("[]{}'\" "), sorted(LAYERS), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    raise UsageError(f"--layers {given}: '{name}' is not a layer{hint}; give layer names "
                     f"separated by commas, e.g. --layers gentle,slide (known: "
                     f"{', '.join(sorted(LAYERS))}; a plugin adds more: --plugin FILE)")
