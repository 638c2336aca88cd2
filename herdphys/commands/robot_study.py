"""``herdphys robot-study --out DIR``: an alias of ``herdphys compare robots``.

The study is the shipped variants file ``robots.yaml`` (its unicycle-against-holonomic
contrasts included); this command says so, then runs the comparison with the same seeds,
executor and folder (its report is ``DIR/report.md``, with ``runs.csv``, ``paired.csv``,
``contrasts.csv`` and ``figures/``). What the comparison cannot take (``--worlds``,
``--methods``) is refused with the command that does it. See docs/robots.md.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_study_arguments

COPY = ("copy herdphys/experiments/compare/studies/robots.yaml (python -m herdphys compare "
        "robots --dry-run names it)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(parser, quick="3 seeds: a few minutes on 2 cores",
                        worlds="(no longer taken: give the worlds in a copy of the variants "
                               "file)")
    parser.add_argument("--methods", nargs="+", default=None, metavar="M",
                        help="(no longer taken: keep the methods' worlds you want in a copy "
                             "of the variants file)")


def main(args: argparse.Namespace) -> int:
    from herdphys.commands.compare import run_alias

    return run_alias("robot-study", "robots", args, {
        "--worlds": f"{COPY} beside your worlds, name them under worlds:, and run python -m "
                    "herdphys compare THAT.yaml --out DIR",
        "--methods": f"{COPY}, keep the worlds of the methods you want (method1-paper, ...), "
                     "and run python -m herdphys compare THAT.yaml --out DIR",
    })
