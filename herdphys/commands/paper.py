"""``herdphys paper --out DIR [--quick]``: the paper's figures regenerated from simulation.

Figs. 1, 4, 5-7, 10, 12 and 13 in paper mode (the controller figures also in contact mode),
the numbers behind each beside the paper's claim in ``DIR/report.md`` (and ``report.json``),
and the collision-aware study: every method over the seeds in both modes, with the gain sweeps
of Methods 1 and 2. ``--quick`` is a reduced run (3 seeds, fewer gains) of about a minute on
two cores; the full run (20 seeds) takes several. See ``docs/paper.md`` and
:mod:`herdphys.experiments.paper.run`.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from herdphys.commands.common import add_executor_arguments, check_executor_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder: report.md, report.json, figures/, calibration/, "
                             "runs/, sweeps/")
    parser.add_argument("--quick", action="store_true",
                        help="a reduced run: 3 seeds, k_L 3 5 8 10, alpha 3 10 20, 5 "
                             "calibration runs per n (about a minute on two cores)")
    parser.add_argument("--seeds", type=int, default=None, metavar="N",
                        help="seeds per combination (default 20; 3 with --quick)")
    parser.add_argument("--seed", type=int, default=None, metavar="BASE",
                        help="base seed the runs' seeds derive from (default the worlds' own)")
    parser.add_argument("--worlds", type=Path, default=None, metavar="DIR",
                        help="folder of the paper's world files (default the ones that ship "
                             "with herdphys: the repository's worlds/)")
    add_executor_arguments(parser)
    parser.add_argument("--force", action="store_true",
                        help="write into a non-empty --out (what an earlier run wrote there "
                             "is replaced)")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress and no summary (warnings and errors still show)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.batch.runner import executor_for
    from herdphys.experiments.paper.methods import worlds_folder
    from herdphys.experiments.paper.run import (
        PaperSettings,
        clear_report,
        plan_paper,
        run_paper,
        write_report,
    )
    from herdphys.io.out_folder import check_out_folder, make_out_folder

    check_executor_arguments(args)
    out: Path = args.out
    check_out_folder(out, args.force)
    settings = PaperSettings.choose(args.quick, args.seeds, args.seed)
    plan = plan_paper(settings, worlds_folder(args.worlds))
    # The workers start before the folder changes: a cluster out of reach changes nothing.
    with executor_for(args.executor, args.workers) as executor:
        make_out_folder(out)
        clear_report(out)
        say = (lambda text: None) if args.quiet else (lambda text: print(text, flush=True))
        say(f"paper: {plan.size} runs ({'quick' if settings.quick else 'full'}, "
            f"{settings.seeds} seeds) on {executor.description} -> {out}")
        progress = sys.stdout.isatty() and not args.quiet
        report = run_paper(plan, out, executor, progress=progress, log=say)
    write_report(out, report, command_line(args))
    if not args.quiet:
        print(summary(report, out))
    return 0


def command_line(args: argparse.Namespace) -> str:
    """The command that repeats this run (the options that change its numbers)."""
    parts = ["python", "-m", "herdphys", "paper", "--out", str(args.out)]
    if args.quick:
        parts.append("--quick")
    if args.seeds is not None:
        parts += ["--seeds", str(args.seeds)]
    if args.seed is not None:
        parts += ["--seed", str(args.seed)]
    if args.worlds is not None:
        parts += ["--worlds", str(args.worlds)]
    return shlex.join(parts)


def summary(report: dict, out: Path) -> str:
    """One line per figure: its verdict and number."""
    lines = [f"paper: {report['elapsed_s']:.0f} s, {report['seeds']} seeds"]
    for key, item in report["findings"].items():
        lines.append(f"  {key:<12} {item['verdict']:<8} {item['measured']}")
    lines.append(f"report: {out / 'report.md'} (numbers: {out / 'report.json'})")
    return "\n".join(lines)
