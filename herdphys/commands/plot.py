"""``herdphys plot RUN_DIR [RUN_DIR ...]``: the paper's kinds of figure, as PNG and SVG.

For one run: ``trajectory``, ``timeseries``, ``pair_force`` and ``field`` in ``RUN_DIR/plots/``
(or ``--out``). For a world file (no run yet): the map, the pair force and the field, in
``plots/<world name>/``. For several runs: each run's figures in its own ``plots/`` folder (or
``--out/<run folder name>/``), and ``comparison`` (one map per run, stacked, as the paper sets
low against high gains) and ``overlay`` (every herd path on one map, as its two starts) in
``--out`` (default ``plots/``). A figure that does not apply is skipped with a one-line note.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from herdphys.schema.errors import UsageError

if TYPE_CHECKING:
    from herdphys.render.plots import Run, Written
    from herdphys.schema.world import World


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sources", type=Path, nargs="+", metavar="RUN_DIR",
                        help="run folders (or one world file, for the figures without a run)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="where the figures go (default RUN_DIR/plots/)")
    parser.add_argument("--format", nargs="+", choices=["png", "svg"], default=["png", "svg"],
                        dest="formats", help="file formats (default: png svg)")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")


def load_run(folder: Path) -> tuple[World, dict[str, Any] | None, dict[str, Any] | None]:
    """A run folder's world, trajectory (None if it has none) and metrics (None likewise)."""
    from herdphys.io.loading import load_world
    from herdphys.io.record import load_trajectory

    if not folder.is_dir():
        raise UsageError(f"{folder}: no such run folder")
    if not (folder / "world.yaml").is_file():
        raise UsageError(f"{folder}: not a run folder (no world.yaml)")
    world = load_world(folder / "world.yaml")
    traj = None
    if (folder / "trajectory.npz").is_file():
        try:
            traj = load_trajectory(folder)
        except (OSError, ValueError) as exc:
            raise UsageError(f"{folder / 'trajectory.npz'}: cannot read: {exc}") from None
    metrics = None
    if (folder / "metrics.json").is_file():
        try:
            metrics = json.loads((folder / "metrics.json").read_text())
        except (OSError, ValueError):
            metrics = None
    return world, traj, metrics


def main(args: argparse.Namespace) -> int:
    from herdphys.io.loading import load_world

    sources: list[Path] = args.sources
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out}: exists and is not a folder")

    from herdphys.render.plots import Run, plot_all, plot_comparison

    if len(sources) == 1 and not sources[0].is_dir():
        world = load_world(sources[0])
        out = args.out if args.out is not None else Path("plots") / world.name
        report(plot_all(world, None, out, args.formats), args.quiet)
        return 0
    for source in sources:
        if not source.is_dir():
            raise UsageError(f"{source}: several sources must all be run folders")
    runs: list[Run] = []
    for source in sources:
        world, traj, metrics = load_run(source)
        if args.out is None:
            out = source / "plots"
        else:
            out = args.out if len(sources) == 1 else args.out / source.resolve().name
        report(plot_all(world, traj, out, args.formats, metrics), args.quiet)
        if traj is not None:
            runs.append(Run(source.resolve().name, world, traj, metrics))
    if len(sources) > 1:
        if len(runs) < 2:
            raise UsageError("a comparison needs at least two run folders with a trajectory")
        out = args.out if args.out is not None else Path("plots")
        report(plot_comparison(runs, out, args.formats), args.quiet)
    return 0


def report(written: list[Written], quiet: bool) -> None:
    if quiet:
        return
    for w in written:
        if w.skipped:
            print(f"{w.name:<11} skipped: {w.skipped}")
        else:
            print(f"{w.name:<11} " + "  ".join(str(p) for p in w.paths))
