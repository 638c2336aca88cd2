"""``herdphys robot-study --out DIR``: the paper's methods with unicycles and mud, paired by seed.

An alias of ``herdphys compare robots`` (the shipped variants file) that also writes the
study's own ``DIR/report.md`` and ``report.json``; the comparison's report is
``DIR/compare.md``. Holonomic against unicycle robots, with and without a strip of mud across
the path, for the three methods on the paper map, in both modes. See
:mod:`herdphys.experiments.robot_study` and docs/robots.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments, check_study_arguments
from herdphys.schema.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(parser, quick="3 seeds: a few minutes on 2 cores",
                        worlds="folder of the paper's world files (default the shipped ones)")
    parser.add_argument("--methods", nargs="+", default=None, metavar="M",
                        help="which methods: 1 2 3 (default all three)")


def main(args: argparse.Namespace) -> int:
    from herdphys.commands.compare import run_study
    from herdphys.experiments.robot_study import (
        METHODS,
        StudySettings,
        analyse,
        methods_from,
        plan_robot_study,
        render,
    )

    check_study_arguments(args)
    try:
        methods = methods_from(args.methods) if args.methods else METHODS
    except ValueError as exc:
        raise UsageError(f"--methods {exc}") from None
    settings = StudySettings(seeds=args.seeds, base_seed=args.seed, methods=methods,
                             quick=args.quick)
    plan = plan_robot_study(settings, args.worlds, out=args.out)
    return run_study(plan, args, "robot-study", analyse, render)
