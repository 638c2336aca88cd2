"""``herdphys calibrate``: refit the herd prediction model ``v_n = slope * n + intercept``.

Section V.A of the paper: n leaders held still, 30 cows in a 25 m disc, the separation tracked
until it falls to ~20 m, the approach speed fitted per run, averaged per n over seeds, and a
line fitted over n. See :mod:`herdphys.experiments.paper.calibration` for the details.

The output folder gets ``separation.csv`` (every curve), ``fig5_separation.png``,
``fig6_mean_separation.png``, ``fig7_speed_vs_leaders.png`` and, last, ``calibration.json``: a
folder with ``calibration.json`` holds a finished calibration. Method 2 reads the fit with
``controller.prediction: DIR/calibration.json``. The runs go through the batch runner
(``--executor``, as sweep's); an interrupted calibration keeps its finished curves in
``unfinished.jsonl`` and the same command again goes on, to the same ``calibration.json``.
"""

from __future__ import annotations

import argparse
import os
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from herdphys.commands.common import add_executor_arguments, check_executor_arguments
from herdphys.experiments.paper.methods import collisions_override
from herdphys.schema.errors import UsageError
from herdphys.schema.paths import find_world

DEFAULT_WORLD = "worlds/calibration.yaml"
OUTPUT_FILES = ("calibration.json", "separation.csv", "fig5_separation.png",
                "fig6_mean_separation.png", "fig7_speed_vs_leaders.png")
UNFINISHED = "unfinished.jsonl"
"""The curves finished so far, one JSON line each: while it is there the calibration is not
done, and the same command again runs only what it lacks (removed once calibration.json is
written)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from herdphys.experiments.paper.calibration import DEFAULT_LEADERS, DEFAULT_RUNS, STOP_DISTANCE

    parser.add_argument("--world", default=DEFAULT_WORLD, metavar="WORLD", type=find_world,
                        help=f"calibration world (default {DEFAULT_WORLD}, shipped with "
                             "herdphys); its robots are "
                             "given by count and start, and are held still whatever its "
                             "controller")
    parser.add_argument("--leaders", type=int, nargs="+", default=list(DEFAULT_LEADERS),
                        metavar="N", help="numbers of leaders to calibrate (default 1 2 ... 8)")
    parser.add_argument("--runs", type=int, default=DEFAULT_RUNS, metavar="K",
                        help=f"runs (seeds) per number of leaders (default {DEFAULT_RUNS})")
    parser.add_argument("--mode", choices=("paper", "contact"), default=None,
                        help="paper: point masses (the paper's model); contact: colliding "
                             "bodies (default: the world's own mode)")
    parser.add_argument("--stop-distance", type=float, default=STOP_DISTANCE, metavar="M",
                        help=f"separation (m) that ends a run (default {STOP_DISTANCE:g})")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="output folder (default runs/calibration-<mode>-<UTC time>/)")
    parser.add_argument("--force", action="store_true", help="write into a non-empty --out")
    add_executor_arguments(parser)
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        dest="overrides", help="override a world key (repeatable)")
    parser.add_argument("--seed", type=int, default=None, metavar="BASE",
                        help="base seed the runs' seeds derive from (default the world's)")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar and no summary (warnings and errors still show)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.paper.calibration import calibrate, curves_csv, kept_curves
    from herdphys.experiments.paper.calibration_plots import write_figures
    from herdphys.io.record import atomic_write_text, write_json
    from herdphys.io.world_warnings import world_warnings

    check_executor_arguments(args)
    worlds = load_worlds(args)
    first = next(iter(worlds.values()))
    for warning in world_warnings(first, args.world):
        print(f"warning: {warning}", file=sys.stderr)
    out = args.out if args.out is not None else default_folder(first.mode)
    check_folder(out, args.force)
    kept = kept_curves(out / UNFINISHED, worlds, args.runs, args.stop_distance)
    if args.force:
        for name in (*OUTPUT_FILES, UNFINISHED):   # an interrupted one must not look finished
            (out / name).unlink(missing_ok=True)
    else:
        kept.load("a calibration")

    total = len(worlds) * args.runs
    bar = _progress(total, len(kept.values), enabled=sys.stderr.isatty() and not args.quiet)
    try:
        result = calibrate(worlds, args.runs, args.stop_distance, args.workers,
                           progress=lambda curve: bar.update(1) if bar is not None else None,
                           executor=args.executor, kept=kept)
    except KeyboardInterrupt:
        print(f"interrupted: {len(kept.values)} of {total} runs are kept in {out}; run the "
              "same command again to go on", file=sys.stderr)
        return 130
    finally:
        if bar is not None:
            bar.close()
    prepare_folder(out)
    atomic_write_text(out / "separation.csv", curves_csv(result))
    write_figures(result, out)
    data = result.to_json()
    data["command"] = command_line(args)
    write_json(out / "calibration.json", data)
    (out / UNFINISHED).unlink(missing_ok=True)
    for curve in result.unfinished():
        print(f"warning: n = {curve.n}, seed {curve.seed}: the separation was still "
              f"{curve.separation[-1]:.1f} m at the world's duration; its speed is fitted to "
              "what it ran", file=sys.stderr)
    if not args.quiet:
        print(summary(data, out))
    return 0


def load_worlds(args: argparse.Namespace) -> dict[int, Any]:
    """One validated world per number of leaders, leaders held, in the chosen mode."""
    from herdphys.io.loading import load_world, read_world_file

    if args.runs < 1:
        raise UsageError(f"--runs {args.runs}: must be >= 1")
    if not args.stop_distance > 0:
        raise UsageError(f"--stop-distance {args.stop_distance:g}: must be > 0")
    leaders = list(dict.fromkeys(args.leaders))
    if any(n < 1 for n in leaders):
        raise UsageError(f"--leaders: every number must be >= 1, got {min(leaders)}")
    if len(leaders) < 2:
        raise UsageError("--leaders: give at least two numbers of leaders to fit a line")
    raw = read_world_file(args.world)
    robots = raw.get("robots")
    if isinstance(robots, dict) and robots.get("positions") is not None:
        raise UsageError(f"--world {args.world}: calibrate varies the number of robots, so "
                         "give them by robots.count and robots.start, not robots.positions")
    fixed = ["controller={method: hold}"]
    if args.mode is not None:
        fixed.append(collisions_override(args.mode))
    return {n: load_world(args.world, [*args.overrides, *fixed, f"robots.count={n}"],
                          args.seed)
            for n in sorted(leaders)}


def default_folder(mode: str) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    base = Path("runs") / f"calibration-{mode}-{stamp}"
    candidate, k = base, 1
    while candidate.exists():
        k += 1
        candidate = base.with_name(f"{base.name}-{k}")
    return candidate


def check_folder(path: Path, force: bool) -> None:
    """Refuse a file, or a non-empty folder unless ``force`` or it holds an interrupted
    calibration (:data:`UNFINISHED`: it goes on), before any run starts."""
    from herdphys.io.out_folder import check_out_folder

    if not (path / UNFINISHED).is_file() or (path / OUTPUT_FILES[0]).exists():
        check_out_folder(path, force)


def prepare_folder(path: Path) -> None:
    """Create the folder once the runs are done, clearing what an earlier calibration wrote
    (but not the curves of :data:`UNFINISHED`, removed once ``calibration.json`` is in)."""
    from herdphys.io.out_folder import make_out_folder

    make_out_folder(path)
    for name in OUTPUT_FILES:   # calibration.json first: it marks a finished calibration
        (path / name).unlink(missing_ok=True)


def command_line(args: argparse.Namespace) -> str:
    parts = ["python -m herdphys calibrate", f"--world {args.world}",
             "--leaders " + " ".join(str(n) for n in sorted(set(args.leaders))),
             f"--runs {args.runs}"]
    if args.mode:
        parts.append(f"--mode {args.mode}")
    if args.stop_distance != 20.0:
        parts.append(f"--stop-distance {args.stop_distance:g}")
    parts += [f"--set {s}" for s in args.overrides]
    if args.seed is not None:
        parts.append(f"--seed {args.seed}")
    return " ".join(parts)


def _progress(total: int, done: int, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="run", desc="calibrate", dynamic_ncols=True,
                leave=False, file=sys.stderr)


def summary(data: dict[str, Any], out: Path) -> str:
    """A table of speeds per n and the fit, for a person reading the terminal."""
    lines = [f"calibration of {data['world']} ({data['mode']} mode, {data['cows']} cows, "
             f"{data['runs_per_n']} runs per n, stop at {data['stop_distance']:g} m)",
             "   n   speed (m/s)   sd (m/s)   runs at stop"]
    for row in data["per_n"]:
        done = sum(row["reached_stop"])
        lines.append(f"{row['n']:4d}   {row['speed']:.5f}       {row['speed_std']:.5f}    "
                     f"{done}/{len(row['reached_stop'])}")
    paper = data["paper"]
    lines += [
        f"fit:   v_n = {data['slope']:.5f} n {data['intercept']:+.5f}   (r2 = {data['r2']:.4f})",
        f"paper: v_n = {paper['slope']:.5f} n {paper['intercept']:+.5f}   "
        f"(slope {100 * data['slope_vs_paper']:+.1f}% vs the paper)",
        _against_paper(data),
        f"far-field theory: slope {data['far_field_slope']:.5f} (theta1 / (m (1 - a)))",
        f"written: {out}{os.sep}calibration.json, separation.csv, fig5-7 PNGs",
    ]
    return "\n".join(lines)


def _against_paper(data: dict[str, Any]) -> str:
    """Whether the runs can tell the fitted slope from the paper's: its 95% interval (see
    :meth:`~herdphys.experiments.paper.calibration.Calibration.slope_interval`)."""
    from herdphys.experiments.paper.calibration import DEFAULT_LEADERS as PAPER_LEADERS  # Fig. 7's

    runs = sum(len(row["speeds"]) for row in data["per_n"])
    interval, paper = data["slope_interval"], data["paper"]["slope"]
    if interval is None:
        return (f"       {runs} runs are too few to compare with the paper: a line through "
                "two points leaves no scatter to judge it by (give more --runs or --leaders)")
    lo, hi = interval
    if lo <= paper <= hi:
        verdict = f"it holds the paper's {paper:.5f}: these runs cannot tell the two apart"
    else:
        verdict = f"the paper's {paper:.5f} is outside it"
    leaders = [row["n"] for row in data["per_n"]]
    if leaders != list(PAPER_LEADERS):
        shown = ", ".join(map(str, leaders))
        verdict += (f" (the paper fitted n = {PAPER_LEADERS[0]} to {PAPER_LEADERS[-1]}; this "
                    f"fit has n = {shown} only)")
    return f"       slope 95% interval [{lo:.5f}, {hi:.5f}] from {runs} runs: {verdict}"
