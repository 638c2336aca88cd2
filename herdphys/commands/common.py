"""Arguments and helpers shared by the commands that take a world file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from herdphys.io.loading import load_world
from herdphys.schema.errors import UsageError
from herdphys.schema.paths import find_world
from herdphys.schema.world import World


def add_world_arguments(parser: argparse.ArgumentParser, many: bool = False) -> None:
    parser.add_argument("world", nargs="+" if many else None, metavar="WORLD", type=find_world,
                        help="world file (YAML); worlds/NAME.yaml is a shipped world when "
                             "there is no such file here")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        dest="overrides",
                        help="override a world key; the value is read as YAML (repeatable)")
    parser.add_argument("--seed", type=int, default=None, help="override the world's seed")


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """--workers and --executor, for the commands that run many worlds (sweep, paper)."""
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: all cores; 1 runs in this "
                             "process); with dask-local, the LocalCluster's workers")
    parser.add_argument("--executor", default="processes", metavar="WHERE",
                        help="processes (default), serial, dask-local (a Dask LocalCluster) "
                             "or dask://HOST:PORT (an existing Dask scheduler)")


def add_study_arguments(parser: argparse.ArgumentParser, *, quick: str, worlds: str) -> None:
    """What the study aliases (``layer-study``, ``robot-study``) take: compare's output
    folder, seeds, ``--quick``, executor, ``--force``, ``--quiet`` and ``--dry-run``, and the
    old ``--worlds`` (refused with what to run instead)."""
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder: report.md, runs.csv, paired.csv, figures/, "
                             "sweeps/ (as compare's)")
    parser.add_argument("--seeds", type=int, default=None, metavar="N",
                        help="seeds per combination (default the file's, 20)")
    parser.add_argument("--seed", type=int, default=None, metavar="BASE",
                        help="base seed the runs' seeds derive from (default the worlds' own)")
    parser.add_argument("--quick", action="store_true", help=quick)
    parser.add_argument("--worlds", type=Path, default=None, metavar="DIR", help=worlds)
    add_executor_arguments(parser)
    parser.add_argument("--force", action="store_true",
                        help="discard what DIR holds and start over")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--dry-run", action="store_true",
                        help="check everything, list the runs and the first run's command, "
                             "run nothing")


def check_executor_arguments(args: argparse.Namespace) -> None:
    """Refuse a bad --executor or --workers before anything starts."""
    from herdphys.experiments.batch.executors import check_executor_spec

    check_executor_spec(args.executor)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be >= 1")
    if args.workers is not None and args.executor.startswith("dask://"):
        print("warning: --workers is ignored with dask://: the cluster's workers run the runs",
              file=sys.stderr)


def load_from_args(path: str, args: argparse.Namespace) -> World:
    return load_world(path, args.overrides, args.seed)
