"""The far-field kernel against pyfmmlib's 2-D Laplace FMM, on the logarithmic term alone.

    pip install pyfmmlib    # not a herdphys dependency; only this comparison needs it
    python tools/benchmarks/bench_fmm_library.py [--cows 1000 3000 10000 100000] [--repeats 3]

pyfmmlib (Greengard and Gimbutas' FMMLIB2D) computes the gradient of the logarithmic potential
``sum_j log|x - x_j|``, the ``theta2 / r`` part of the herd force, to a chosen precision
(``iprec`` 0 to 2: about 3 to 9 digits). herdphys.model.farfield computes both parts, the
logarithmic one and the sum of unit vectors (which pyfmmlib has no kernel for), in one pass.
Both run here on the same herds (a uniform disc at the paper's density), best of ``--repeats``;
the relative RMS error of the logarithmic field against the direct sum is shown for both.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from herdphys.model.farfield import FarFieldForces


def direct_log_field(cows: np.ndarray, sample: np.ndarray) -> np.ndarray:
    """sum_j (x_j - x_i) / |x_j - x_i|^2 for the sampled cows i (what theta2 multiplies)."""
    out = np.zeros((len(sample), 2))
    for k, i in enumerate(sample):
        d = cows - cows[i]
        r2 = np.sum(d * d, axis=1)
        r2[i] = np.inf
        out[k] = np.sum(d / r2[:, None], axis=0)
    return out


def relative_rms(got: np.ndarray, want: np.ndarray) -> float:
    return math.sqrt(float(np.mean(np.sum((got - want) ** 2, axis=1))
                           / np.mean(np.sum(want * want, axis=1))))


def herdphys_log_field(cows: np.ndarray) -> tuple[float, np.ndarray]:
    """Seconds and the field, from the far-field kernel with theta1 = 0 and theta2 = -m."""
    m = len(cows)
    kernel = FarFieldForces(m, 0.6)
    out = np.zeros_like(cows)
    kernel(cows, np.zeros((0, 2)), 0.0, -1.0, np.zeros_like(cows), 0.0, float(m), out)
    start = time.perf_counter()
    kernel(cows, np.zeros((0, 2)), 0.0, -1.0, np.zeros_like(cows), 0.0, float(m), out)
    return time.perf_counter() - start, out


def pyfmmlib_log_field(pyfmmlib: object, cows: np.ndarray, iprec: int
                       ) -> tuple[float, np.ndarray]:
    m = len(cows)
    source = np.asfortranarray(cows.T)
    start = time.perf_counter()
    result = pyfmmlib.lfmm2dparttarg(  # type: ignore[attr-defined]
        iprec=iprec, source=source, ifcharge=1, charge=np.ones(m, complex), ifdipole=0,
        dipstr=np.zeros(m, complex), dipvec=np.zeros((2, m), order="F"), ifpot=0, iffld=1,
        ifhess=0, ntarget=1, target=np.zeros((2, 1), order="F"), ifpottarg=0,
        pottarg=np.zeros(1, complex), iffldtarg=0, fldtarg=np.zeros((2, 1), complex, order="F"),
        ifhesstarg=0, hesstarg=np.zeros((3, 1), complex, order="F"))
    seconds = time.perf_counter() - start
    # pyfmmlib's field is -grad of sum log|x - x_j|: sum_j (x - x_j) / r^2, the opposite sign.
    return seconds, -np.asarray(result[2]).real.T


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, nargs="+", default=[1000, 3000, 10_000, 100_000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    try:
        import pyfmmlib  # type: ignore[import-not-found]
    except ImportError:
        print("pyfmmlib is not installed (pip install pyfmmlib)", file=sys.stderr)
        return 2

    rng = np.random.default_rng(0)
    print(f"{'cows':>7} {'herdphys ms':>12} {'rms error':>10} " + " ".join(
        f"{'pyfmmlib iprec ' + str(p) + ' ms':>22} {'rms error':>10}" for p in (0, 1, 2)))
    for m in args.cows:
        radius = 25.0 * math.sqrt(m / 30.0)
        r = radius * np.sqrt(rng.random(m))
        a = 2.0 * math.pi * rng.random(m)
        cows = np.c_[r * np.cos(a), r * np.sin(a)]
        sample = rng.choice(m, size=min(m, 200), replace=False)
        want = direct_log_field(cows, sample)
        runs = [herdphys_log_field(cows) for _ in range(args.repeats)]
        ours = min(t for t, _ in runs)
        cells = [f"{1e3 * ours:12.2f} {relative_rms(runs[0][1][sample], want):10.1e}"]
        for iprec in (0, 1, 2):
            theirs = [pyfmmlib_log_field(pyfmmlib, cows, iprec) for _ in range(args.repeats)]
            best = min(t for t, _ in theirs)
            cells.append(f"{1e3 * best:22.2f} "
                         f"{relative_rms(theirs[0][1][sample], want):10.1e}")
        print(f"{m:>7} " + " ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
