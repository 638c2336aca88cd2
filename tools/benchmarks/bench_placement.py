"""How dense a herd random placement can start, and how long it takes: the basis of the limit.

    python tools/benchmarks/bench_placement.py failures [--coverages 0.45 0.5 0.52 0.54 0.56]
                                               [--seeds 100]
    python tools/benchmarks/bench_placement.py time [--coverages 0.45 0.5]
                                               [--cows 3000 30000 300000]

Coverage is ``count * (spacing / 2)^2 / radius^2``: the share of the start disc that the cows'
spacing discs cover. ``failures`` places herds of 2 to 39 cows and of 50, 80, 120, 200 and 500
at each coverage, ``--seeds`` times each (a tenth as many at 3 000), and counts the placements
that ran out of darts (``herdphys.model.placement``: 2 000 darts a cow). ``time`` is the best of
three
placements of large herds. The limit in :mod:`herdphys.schema.limits` is set from these.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from herdphys.model import kernels
from herdphys.model.placement import scatter_in_disc

SPACING = 1.5


def radius_at(count: int, coverage: float) -> float:
    return 0.5 * SPACING * math.sqrt(count / coverage)


def failures(args: argparse.Namespace) -> None:
    counts = [*range(2, 40), 50, 80, 120, 200, 500, 3000]
    for coverage in args.coverages:
        failed: dict[int, int] = {}
        tried = 0
        for count in counts:
            for seed in range(args.seeds if count < 1000 else max(1, args.seeds // 10)):
                tried += 1
                try:
                    scatter_in_disc(np.random.default_rng(seed), count, (0.0, 0.0),
                                    radius_at(count, coverage), SPACING)
                except ValueError:
                    failed[count] = failed.get(count, 0) + 1
        detail = ", ".join(f"{n} cows: {k}" for n, k in failed.items()) or "none"
        print(f"coverage {coverage:.0%}: {sum(failed.values())} of {tried} placements failed "
              f"({detail})", flush=True)


def timing(args: argparse.Namespace) -> None:
    for count in args.cows:
        cells = []
        for coverage in args.coverages:
            best = math.inf
            for seed in range(3):
                start = time.perf_counter()
                scatter_in_disc(np.random.default_rng(seed), count, (0.0, 0.0),
                                radius_at(count, coverage), SPACING)
                best = min(best, time.perf_counter() - start)
            cells.append(f"{coverage:.0%}: {best:.2f} s")
        print(f"{count:>8} cows  " + "  ".join(cells), flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    f = sub.add_parser("failures")
    f.add_argument("--coverages", type=float, nargs="+", default=[0.45, 0.5, 0.52, 0.54, 0.56])
    f.add_argument("--seeds", type=int, default=100)
    t = sub.add_parser("time")
    t.add_argument("--coverages", type=float, nargs="+", default=[0.45, 0.5])
    t.add_argument("--cows", type=int, nargs="+", default=[3000, 30_000, 300_000])
    args = parser.parse_args()
    kernels.compile_kernels()
    {"failures": failures, "time": timing}[args.command](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
