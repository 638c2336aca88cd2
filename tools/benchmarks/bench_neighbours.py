"""How long Strömbom's neighbour searches take a step, at 30, 3000 and 30000 cows.

    nice -n 10 python tools/benchmarks/bench_neighbours.py [--cows 30 3000 30000] [--n 10 45]

The herd is a uniform disc at four square metres a cow (sheep kept ``r_a = 2`` m apart), in a
fixed seed. Each line is the best of five calls after one that loads the compiled kernels:
``nearest_centres`` for each ``n`` (the centre of the n nearest), and ``repulsion`` at
``r_a = 2`` m, for comparison (docs/herd-models.md, "Speed").
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from collections.abc import Callable

import numpy as np

from herdphys.model import kernels, neighbours


def herd(m: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    radius = math.sqrt(4.0 * m / math.pi)
    r = radius * np.sqrt(rng.random(m))
    a = rng.uniform(0.0, 2.0 * math.pi, m)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def best_ms(call: Callable[[], None], repeats: int = 15) -> float:
    call()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, nargs="+", default=[30, 3000, 30000])
    parser.add_argument("--n", type=int, nargs="+", default=[10, 20, 45])
    args = parser.parse_args()
    kernels.compile_kernels()
    print(f"{'cows':>7} {'what':>14} {'ms':>9}")
    for m in args.cows:
        points = herd(m)
        out = np.zeros((m, 2))
        for n in args.n:
            ms = best_ms(functools.partial(neighbours.nearest_centres, points, min(n, m - 2), out))
            print(f"{m:>7} {f'nearest n={n}':>14} {ms:>9.3f}")
        ms = best_ms(functools.partial(neighbours.repulsion, points, 2.0, out))
        print(f"{m:>7} {'repulsion':>14} {ms:>9.3f}")


if __name__ == "__main__":
    main()
