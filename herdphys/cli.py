"""The command line: ``python -m herdphys WORLD`` runs a world; subcommands do the rest.

Each subcommand lives in its own module under :mod:`herdphys.commands` with
``add_arguments(parser)`` and ``main(args) -> int``, imported only when used, so ``check`` does
not pay for matplotlib. Errors a user can cause print one line on stderr (a world file with
several problems, one ``error:`` line per problem) and exit 2; a simulation fault exits 1;
Ctrl-C exits 130. ``herdphys --version`` prints the version.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from herdphys.schema.errors import HerdphysError, UsageError

COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("herdphys.commands.run", "run a world file (the default: herdphys WORLD ...)"),
    "check": ("herdphys.commands.check", "validate world files without running them"),
    "check-controller": ("herdphys.commands.check_controller",
                         "check that a controller or layer conforms to the interface"),
    "schema": ("herdphys.commands.schema", "print the world file schema (JSON Schema)"),
    "sweep": ("herdphys.commands.sweep", "run a grid of world values times seeds, one table"),
    "calibrate": ("herdphys.commands.calibrate", "refit the herd prediction model v_n (paper V.A)"),
    "render": ("herdphys.commands.render", "render a saved run folder to video or PNG frames"),
    "view": ("herdphys.commands.view",
             "a saved run in the Rerun viewer: scrub, zoom, plots on one clock (viewer extra)"),
    "plot": ("herdphys.commands.plot", "the paper's figures for a run folder (PNG and SVG)"),
    "paper": ("herdphys.commands.paper", "regenerate the paper's figures and the collision study"),
    "compare": ("herdphys.commands.compare",
                "every variant against a baseline on many worlds, paired by seed"),
    "layer-study": ("herdphys.commands.layer_study",
                    "compare layers under its old name: every method with and without each "
                    "collision-aware layer"),
    "robot-study": ("herdphys.commands.robot_study",
                    "compare robots under its old name: the paper's methods with unicycles "
                    "and mud"),
    "plan": ("herdphys.commands.plan", "plan a world's path and show it, without running"),
    "map": ("herdphys.commands.map", "write a generated, solvable world: map random --seed N ..."),
}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line and exit 2 (no usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message} (see --help)")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command, or of ``command`` alone: a run of one command reads no
    other's arguments, and each subparser argparse builds costs a few milliseconds of start."""
    parser = _Parser(
        prog="herdphys",
        description="Robots leading a herd of cows in a 2-D physics engine.",
        epilog="Run a world: herdphys WORLD.yaml --headless. Commands: "
        + ", ".join(COMMANDS),
    )
    parser.add_argument("--version", action="version", version=version_text(),
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        if command is not None and command != name:
            continue
        p = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).add_arguments(p)
        p.add_argument("--plugin", action="append", default=[], metavar="FILE_OR_MODULE",
                       dest="plugins",
                       help="a Python file or module that registers controllers or layers "
                            "(repeatable); named on screen before it is imported")
    return parser


def version_text() -> str:
    from herdphys.schema.version import __version__

    return f"herdphys {__version__}"


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    if args_list == ["--version"]:   # at once: no command module is imported for it
        print(version_text())
        return 0
    if args_list and args_list[0] not in COMMANDS and not args_list[0].startswith("-"):
        args_list.insert(0, "run")
    command = args_list[0] if args_list and args_list[0] in COMMANDS else None
    try:
        parser = build_parser(command)
        if not args_list:
            parser.print_help()
            return 2
        args = parser.parse_args(args_list)
        if args.plugins:
            from herdphys.io import plugins

            for ref in args.plugins:
                plugins.load(ref)
        module = importlib.import_module(COMMANDS[args.command][0])
        return int(module.main(args))
    except HerdphysError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (``herdphys plan W | head``): stop writing, quietly.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
