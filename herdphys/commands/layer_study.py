"""``herdphys layer-study --out DIR``: every method with and without each collision-aware layer.

On ``crossing.yaml``, ``gate.yaml`` and ``paper-fenced-lane.yaml``, in contact mode, paired by
seed; ``DIR/report.md`` and ``report.json``, and each world's sweep in ``DIR/sweeps/``. See
:mod:`herdphys.experiments.layer_study` and docs/collision-aware.md.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

from herdphys.commands.common import add_study_arguments, check_executor_arguments
from herdphys.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(
        parser, quick="3 seeds, runs cut at 1500 s, Method 1 only: a minute or two",
        worlds="folder of the study's world files (default the shipped ones)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.executors import make_executor
    from herdphys.experiments.layer_study import (
        WORLDS,
        StudySettings,
        analyse,
        plan_layer_study,
        render,
        run_layer_study,
    )
    from herdphys.experiments.methods import worlds_folder
    from herdphys.record import atomic_write_text, write_json

    check_executor_arguments(args)
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be >= 1")
    if args.quick:
        settings = StudySettings(seeds=3, base_seed=args.seed, methods=("Method 1",),
                                 duration=1500.0)
    else:
        settings = StudySettings(seeds=args.seeds, base_seed=args.seed)
    folder = worlds_folder(args.worlds, WORLDS)
    plans = plan_layer_study(folder, settings)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    executor = make_executor(args.executor, args.workers)
    try:
        results = run_layer_study(plans, executor=executor, out=out, force=args.force,
                                  progress=not args.quiet and sys.stdout.isatty(),
                                  log=None if args.quiet else print)
    finally:
        executor.close()
    report = analyse(results, settings)
    command = shlex.join(["python", "-m", "herdphys", "layer-study", *sys.argv[2:]])
    report["command"] = command
    write_json(out / "report.json", json.loads(json.dumps(report)))
    atomic_write_text(out / "report.md", render(report, command))
    if not args.quiet:
        print(f"report: {out / 'report.md'}")
    return 0
