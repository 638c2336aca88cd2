"""The far-field kernel on one thread and on all of numba's threads.

    python tools/benchmarks/bench_farfield_threads.py [--cows 1000 3000 10000 30000 100000]
                                           [--theta 0.6] [--repeats 15]

One call of :class:`herdphys.model.farfield.FarFieldForces` on a uniform disc at the paper's density
(25 m for 30 cows), no robots; the two settings interleaved three times, best of
``--repeats`` calls each. ``NUMBA_THREADING_LAYER`` and ``OMP_WAIT_POLICY`` in the environment
are honoured (herdphys sets ``OMP_WAIT_POLICY=PASSIVE`` unless it is set).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numba
import numpy as np

from herdphys.model.farfield import FarFieldForces


def best_call(kernel: FarFieldForces, cows: np.ndarray, repeats: int) -> float:
    out = np.zeros_like(cows)
    noise = np.zeros_like(cows)
    robots = np.zeros((0, 2))
    kernel(cows, robots, 0.0225, 0.0732, noise, 0.0, 1.0, out)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        kernel(cows, robots, 0.0225, 0.0732, noise, 0.0, 1.0, out)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, nargs="+",
                        default=[1000, 3000, 10_000, 30_000, 100_000])
    parser.add_argument("--theta", type=float, default=0.6)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'cows':>7} {'1 thread ms':>12} {f'{numba.get_num_threads()} threads ms':>12}")
    for m in args.cows:
        radius = 25.0 * math.sqrt(m / 30.0)
        r = radius * np.sqrt(rng.random(m))
        a = 2.0 * math.pi * rng.random(m)
        cows = np.c_[r * np.cos(a), r * np.sin(a)]
        best = {False: math.inf, True: math.inf}
        for _ in range(3):
            for parallel in (False, True):
                kernel = FarFieldForces(m, args.theta, parallel=parallel)
                best[parallel] = min(best[parallel], best_call(kernel, cows, args.repeats))
        print(f"{m:>7} {1e3 * best[False]:12.2f} {1e3 * best[True]:12.2f}", flush=True)
    print(f"threading layer: {numba.threading_layer()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
