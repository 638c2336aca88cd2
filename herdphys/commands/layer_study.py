"""``herdphys layer-study --out DIR``: every method with and without each collision-aware layer.

On ``crossing.yaml``, ``gate.yaml`` and ``paper-fenced-lane.yaml``, in contact mode, paired by
seed; ``DIR/report.md`` and ``report.json``, and each world's sweep in ``DIR/sweeps/``. See
:mod:`herdphys.experiments.layer_study` and docs/collision-aware.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments, check_study_arguments, run_study


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(
        parser, quick="3 seeds, runs cut at 1500 s, Method 1 only: a minute or two",
        worlds="folder of the study's world files (default the shipped ones)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.layer_study import (
        WORLDS,
        StudySettings,
        analyse,
        plan_layer_study,
        render,
        run_layer_study,
    )
    from herdphys.experiments.methods import worlds_folder

    check_study_arguments(args)
    if args.quick:
        settings = StudySettings(seeds=3, base_seed=args.seed, methods=("Method 1",),
                                 duration=1500.0)
    else:
        settings = StudySettings(seeds=args.seeds, base_seed=args.seed)
    plans = plan_layer_study(worlds_folder(args.worlds, WORLDS), settings)
    return run_study(args, "layer-study", plans, settings, run_layer_study, analyse, render)
