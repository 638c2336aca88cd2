"""``herdphys plot RUN_DIR``: the paper's kinds of figure for a run (or a world file), PNG and SVG.

Writes ``trajectory``, ``timeseries``, ``pair_force`` and ``field`` into ``RUN_DIR/plots/``
(or ``--out``); for a world file (no run yet) the map, the pair force and the field go to
``plots/<world name>/``. A figure that does not apply (the field of a world without a goal) is
skipped with a one-line note.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from herdphys.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", type=Path, metavar="RUN_DIR",
                        help="a run folder (or a world file, for the figures without a run)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="where the figures go (default RUN_DIR/plots/)")
    parser.add_argument("--format", nargs="+", choices=["png", "svg"], default=["png", "svg"],
                        dest="formats", help="file formats (default: png svg)")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")


def main(args: argparse.Namespace) -> int:
    from herdphys.loading import load_world

    source: Path = args.source
    traj: dict[str, Any] | None = None
    metrics: dict[str, Any] | None = None
    if source.is_dir():
        if not (source / "world.yaml").is_file():
            raise UsageError(f"{source}: not a run folder (no world.yaml)")
        world = load_world(source / "world.yaml")
        if (source / "trajectory.npz").is_file():
            from herdphys.record import load_trajectory

            try:
                traj = load_trajectory(source)
            except (OSError, ValueError) as exc:
                raise UsageError(f"{source / 'trajectory.npz'}: cannot read: {exc}") from None
        if (source / "metrics.json").is_file():
            try:
                metrics = json.loads((source / "metrics.json").read_text())
            except (OSError, ValueError):
                metrics = None
        out = args.out if args.out is not None else source / "plots"
    else:
        world = load_world(source)
        out = args.out if args.out is not None else Path("plots") / world.name
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")

    from herdphys.render.plots import plot_all

    for written in plot_all(world, traj, out, args.formats, metrics):
        if args.quiet:
            continue
        if written.skipped:
            print(f"{written.name:<11} skipped: {written.skipped}")
        else:
            print(f"{written.name:<11} " + "  ".join(str(p) for p in written.paths))
    return 0
