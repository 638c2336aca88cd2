"""``herdphys robot-study --out DIR``: the paper's methods with unicycles and mud, paired by seed.

Holonomic against unicycle robots, with and without a strip of mud across the path, for the
three methods on the paper map, in both modes; ``DIR/report.md`` and ``report.json``, and each
method's sweep in ``DIR/sweeps/``. See :mod:`herdphys.experiments.robot_study` and
docs/robots.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments, check_study_arguments, run_study
from herdphys.schema.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(parser, quick="3 seeds: a few minutes on 2 cores",
                        worlds="folder of the paper's world files (default the shipped ones)")
    parser.add_argument("--methods", nargs="+", default=None, metavar="M",
                        help="which methods: 1 2 3 (default all three)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.methods import worlds_folder
    from herdphys.experiments.robot_study import (
        METHODS,
        StudySettings,
        analyse,
        methods_from,
        plan_robot_study,
        render,
        run_robot_study,
    )

    check_study_arguments(args)
    try:
        methods = methods_from(args.methods) if args.methods else tuple(METHODS)
    except ValueError as exc:
        raise UsageError(f"--methods {exc}") from None
    settings = StudySettings(seeds=3 if args.quick else args.seeds, base_seed=args.seed,
                             methods=methods)
    folder = worlds_folder(args.worlds, tuple(METHODS[m] for m in methods))
    plans = plan_robot_study(folder, settings)
    return run_study(args, "robot-study", plans, settings, run_robot_study, analyse, render)
