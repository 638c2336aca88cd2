"""Arguments and helpers shared by the commands that take a world file."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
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
    """What every study command takes: its output folder, seeds, ``--quick``, where its
    worlds are, an executor, ``--force`` and ``--quiet``."""
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder: report.md, report.json, the comparison's "
                             "compare.md, runs.csv, paired.csv, figures/, sweeps/")
    parser.add_argument("--seeds", type=int, default=20, metavar="N",
                        help="seeds per combination (default 20)")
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


def check_study_arguments(args: argparse.Namespace) -> None:
    """:func:`add_study_arguments`' values that argparse cannot check (exit 2)."""
    check_executor_arguments(args)
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be >= 1")


def check_executor_arguments(args: argparse.Namespace) -> None:
    """Refuse a bad --executor or --workers before anything starts."""
    from herdphys.experiments.executors import check_executor_spec

    check_executor_spec(args.executor)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be >= 1")
    if args.workers is not None and args.executor.startswith("dask://"):
        print("warning: --workers is ignored with dask://: the cluster's workers run the runs",
              file=sys.stderr)


def load_from_args(path: str, args: argparse.Namespace) -> World:
    return load_world(path, args.overrides, args.seed)


def world_warnings(world: World, source: str) -> Iterator[str]:
    if world.all_fences and not world.enforces_fences:
        which = "fences" if world.fences else "the map's edge fence (map.edge: fence)"
        yield (f"{source}: {which} {'are' if world.fences else 'is'} not enforced in paper "
               "mode (physics.collisions: false); cows and robots pass through "
               f"{'them' if world.fences else 'it'}")
    planned = world.path.planned if world.path is not None else None
    if planned is not None and planned.tightest_turn is not None and \
            planned.plan.turn_radius is not None and \
            not _turns_as_asked(planned.tightest_turn, planned.plan.turn_radius):
        turn = ("a sharp corner" if planned.tightest_turn == 0.0
                else f"a turn of radius {planned.tightest_turn:g} m")
        yield (f"{source}: the planned path has {turn}, tighter than path.plan.turn_radius "
               f"{planned.plan.turn_radius:g} m, where a rounder turn would cut the clearance; "
               "a herd may stray there (see herdphys plan)")
    if world.has_contacts and world.time.substeps != "auto":
        from herdphys.engine.substeps import SAFE_TRAVEL, safe_substeps, substeps

        need = safe_substeps(world)
        if substeps(world) < need.substeps:
            travel = need.speed * world.time.dt / substeps(world)
            yield (f"{source}: time.substeps: {substeps(world)} lets {need.body} at "
                   f"{need.speed:g} m/s travel {travel:.2g} m in a substep, more than "
                   f"{SAFE_TRAVEL:g} of the thinnest obstacle they can meet ({need.obstacle:g} "
                   f"m), so they can pass through it; use {need.substeps} or more (or auto)")
    for text in world.controller.world_warnings(world):
        yield f"{source}: {text}"
    m = world.herd.size
    if world.herd.interaction == "exact" and m >= EXACT_WARNING_COWS:
        yield (f"{source}: herd.interaction: exact takes at least "
               f"{EXACT_SECONDS_PER_COW_SQUARED * m * m:.2g} s a step at {m} cows (every pair); "
               "herd.interaction: approximate keeps the herd force within about 0.1 % and is "
               "far faster (docs/scale.md)")
    if world.physics.broadphase == "hash" and not world.has_contacts:
        yield (f"{source}: physics.broadphase: hash has no effect in paper mode "
               "(nothing collides)")


EXACT_WARNING_COWS = 5000
EXACT_SECONDS_PER_COW_SQUARED = 3.5e-9
"""The exact kernel's cost per step over m^2 on a quiet 2-core machine (tools/bench_scale.py)."""


def _turns_as_asked(tightest: float, turn_radius: float) -> bool:
    from herdphys.planning.smoothing import turns_as_asked  # shapely, only for planned paths

    return turns_as_asked(tightest, turn_radius)
