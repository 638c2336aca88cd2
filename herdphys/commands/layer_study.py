"""``herdphys layer-study --out DIR``: every method with and without each collision-aware layer.

An alias of ``herdphys compare layers`` (the shipped variants file) that also writes the
study's own ``DIR/report.md`` and ``report.json`` (a table per world and method); the
comparison's report is ``DIR/compare.md``. On ``crossing.yaml``, ``gate.yaml``,
``paper-fenced-lane.yaml`` and the two yards, in contact mode, paired by seed.
``--plugin my_layer.py`` adds each layer the plugin defines to the study. See
:mod:`herdphys.experiments.layer_study` and docs/collision-aware.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments, check_study_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(
        parser, quick="3 seeds, runs cut at 1500 s, Method 1 only: a minute or two",
        worlds="folder of the study's world files (default the shipped ones)")


def main(args: argparse.Namespace) -> int:
    from herdphys.commands.compare import run_study
    from herdphys.experiments.layer_study import (
        StudySettings,
        analyse,
        plan_layer_study,
        plugin_layers,
        render,
    )

    check_study_arguments(args)
    settings = StudySettings(seeds=args.seeds, base_seed=args.seed, quick=args.quick)
    plan = plan_layer_study(settings, args.worlds, plugin_layers(), out=args.out)
    return run_study(plan, args, "layer-study", analyse, render)
