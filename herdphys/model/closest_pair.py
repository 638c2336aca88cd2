"""The distance between the two closest cows, exactly, in O(m log m).

The Schwager kernels measure it as they sum the pair forces, at no extra cost; a herd model
that visits no pairs (a plugin's) leaves it to :func:`closest_distance`, so the
``min_cow_distance`` metric means the same under every model. Every squared distance is
``dx * dx + dy * dy`` of the two positions, as in the kernels, so the result is the same to
the last bit whichever measures it.

The method is the classic divide and conquer, bottom up: cows sorted by x are merged in runs
of 1, 2, 4, ... by y; where two runs meet, only cows within the best distance so far of the
line between them are compared, each with the few above it that are closer in y (at most
seven, by the packing argument), so every level costs O(m).
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit


@njit(cache=True)
def closest_distance(points: np.ndarray) -> float:
    """The smallest distance between two rows of ``points`` (m, 2); ``inf`` for fewer than
    two."""
    m = points.shape[0]
    if m < 2:
        return math.inf
    order = np.argsort(points[:, 0], kind="mergesort")
    xs = np.empty(m)
    ys = np.empty(m)
    for k in range(m):
        xs[k] = points[order[k], 0]
        ys[k] = points[order[k], 1]
    ids = np.arange(m)   # positions in x order, each run of the current width sorted by y
    merged = np.empty(m, np.int64)
    strip = np.empty(m, np.int64)
    best = math.inf
    width = 1
    while width < m and best > 0.0:
        for lo in range(0, m - width, 2 * width):
            mid = lo + width
            hi = min(lo + 2 * width, m)
            a = lo
            b = mid
            for k in range(lo, hi):
                if b >= hi or (a < mid and ys[ids[a]] <= ys[ids[b]]):
                    merged[k] = ids[a]
                    a += 1
                else:
                    merged[k] = ids[b]
                    b += 1
            line = xs[mid]
            reach = math.sqrt(best)
            count = 0
            for k in range(lo, hi):
                ids[k] = merged[k]
                if abs(xs[merged[k]] - line) < reach:
                    strip[count] = merged[k]
                    count += 1
            for s in range(count):
                p = strip[s]
                for t in range(s + 1, count):
                    q = strip[t]
                    dy = ys[q] - ys[p]
                    if dy * dy >= best:
                        break
                    dx = xs[q] - xs[p]
                    d2 = dx * dx + dy * dy
                    if d2 < best:
                        best = d2
        width *= 2
    return math.sqrt(best)
