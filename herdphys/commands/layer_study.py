"""``herdphys layer-study --out DIR``: an alias of ``herdphys compare layers``.

The study is the shipped variants file ``layers.yaml``; this command says so, then runs the
comparison with the same seeds, executor and folder (its report is ``DIR/report.md``, with
``runs.csv``, ``paired.csv`` and ``figures/``). What the comparison cannot take (``--worlds``,
a plugin's layers) is refused with the command that does it. See docs/collision-aware.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments

COPY = ("copy herdphys/experiments/compare/studies/layers.yaml (python -m herdphys compare "
        "layers --dry-run names it)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(
        parser, quick="3 seeds, runs cut at 1500 s, Method 1 only: a minute or two",
        worlds="(no longer taken: give the worlds in a copy of the variants file)")


def main(args: argparse.Namespace) -> int:
    from herdphys.commands.compare import run_alias

    return run_alias("layer-study", "layers", args, {
        "--worlds": f"{COPY} beside your worlds, name them under worlds:, and run python -m "
                    "herdphys compare THAT.yaml --out DIR",
        "--plugin": f"{COPY}, add NAME: {{controller: {{collision_aware: [NAME]}}}} under "
                    "variants for each of your layers, and run python -m herdphys compare "
                    "THAT.yaml --plugin FILE --out DIR",
    })
