"""``herdphys sweep WORLD --grid KEY=V1,V2 --seeds N --out DIR``: many runs, one table.

Every combination of the grid values times every seed is one run; ``DIR/results.csv`` gets a
row per run as it finishes and ``DIR/summary.csv`` the statistics per combination at the end.
The same command again resumes an interrupted sweep. See ``docs/sweeps.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from herdphys.commands.common import add_executor_arguments, check_executor_arguments
from herdphys.schema.paths import find_world


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("world", metavar="WORLD", type=find_world,
                        help="world file (YAML); worlds/NAME.yaml is a shipped world when "
                             "there is no such file here")
    parser.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                        help="a world key and its values (read as YAML, as --set does); "
                             "repeat for more keys: every combination is run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        dest="overrides", help="override a world key in every run (repeatable)")
    parser.add_argument("--seeds", type=int, default=1, metavar="N",
                        help="runs per combination, each with its own seed (default 1)")
    parser.add_argument("--seed", type=int, default=None, metavar="BASE",
                        help="base seed the runs' seeds derive from (default the world's)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="sweep folder: results.csv, summary.csv, sweep.json")
    add_executor_arguments(parser)
    parser.add_argument("--keep-runs", action="store_true",
                        help="also write each run's folder (trajectory too) to DIR/runs/")
    parser.add_argument("--retry-failed", action="store_true",
                        help="when resuming, run the failed runs again too")
    parser.add_argument("--force", action="store_true",
                        help="discard what DIR holds and start the sweep over")
    parser.add_argument("--dry-run", action="store_true",
                        help="validate and list the combinations, run nothing")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar and no report (warnings and errors still show)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.batch.plan import parse_grid_option, plan_sweep
    from herdphys.experiments.batch.sweep import SweepInterrupted, run_sweep
    from herdphys.io.world_warnings import world_warnings

    check_executor_arguments(args)
    axes = [parse_grid_option(text) for text in args.grid]
    plan = plan_sweep(args.world, axes, args.seeds, args.overrides, args.seed)
    seen: set[str] = set()
    for combo in plan.combos:
        for warning in world_warnings(combo.world, args.world):
            if warning not in seen:
                seen.add(warning)
                print(f"warning: {warning}", file=sys.stderr)
    report = not args.quiet
    if report or args.dry_run:
        print(f"sweep: {len(plan.combos)} combination{'s' if len(plan.combos) != 1 else ''} "
              f"x {len(plan.seeds)} seed{'s' if len(plan.seeds) != 1 else ''} = {plan.size} "
              f"runs (base seed {plan.base_seed}) -> {args.out}")
    if args.dry_run:
        for combo in plan.combos:
            print(f"  {combo.label}  {' '.join(combo.assignments) or '(the world as it is)'}")
        print(f"first run alone: {plan.command(plan.runs()[0])}")
        return 0
    try:
        result = run_sweep(
            args.world, plan=plan, out=args.out, executor=args.executor, workers=args.workers,
            keep_runs=args.keep_runs, force=args.force, retry_failed=args.retry_failed,
            progress=report and sys.stdout.isatty(),
            log=lambda text: print(f"warning: {text}", file=sys.stderr))
    except SweepInterrupted as stop:
        print(f"interrupted: {stop.done} of {stop.total} runs are in {args.out / 'results.csv'}; "
              "run the same command again to go on", file=sys.stderr)
        return 130
    if result.failed:
        failed = next(r for r in result.rows if r["status"] == "failed")
        print(f"warning: {result.failed} run(s) failed (see the error column of results.csv); "
              f"first: {plan.combos[failed['combo']].label} seed {failed['seed_index']}: "
              f"{failed['error']}", file=sys.stderr)
    if report:
        if result.ran:
            rate = result.runs_per_second or 0.0
            print(f"ran {result.ran} runs in {_duration(result.elapsed_s)} on "
                  f"{result.executor}: {rate:.2f} runs/s")
        else:
            print(f"nothing to run: all {plan.size} runs are in {args.out / 'results.csv'}")
        print(f"results: {args.out / 'results.csv'} ({len(result.rows)} runs, "
              f"{result.failed} failed)")
        print(f"summary: {args.out / 'summary.csv'}")
    return 0


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}h{minutes:02d}m{secs:02d}s" if hours else f"{minutes}m{secs:02d}s"
