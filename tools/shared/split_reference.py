"""The herd split's old pair loop, kept as it was: the O(m^2) reference that
``tests/test_split.py`` compares the grid against and ``tools/benchmarks/bench_scale.py
--pair-loop`` times."""

from __future__ import annotations

import numpy as np


def _crosses_reference(ax, ay, bx, by, segments):
    for k in range(segments.shape[0]):
        cx, cy, dx, dy = segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3]
        d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
        d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
        d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
        if d1 * d2 < 0.0 and d3 * d4 < 0.0:
            return True
    return False


def main_group_reference(cows, link, segments, member):
    """The O(m^2) pair loop main_group was until it moved to a grid, kept as it was."""
    m = cows.shape[0]
    parent = np.arange(m)
    link2 = link * link
    for i in range(m):
        xi = cows[i, 0]
        yi = cows[i, 1]
        for j in range(i + 1, m):
            dx = cows[j, 0] - xi
            dy = cows[j, 1] - yi
            if dx * dx + dy * dy >= link2:
                continue
            ri = i
            while parent[ri] != ri:
                parent[ri] = parent[parent[ri]]
                ri = parent[ri]
            rj = j
            while parent[rj] != rj:
                parent[rj] = parent[parent[rj]]
                rj = parent[rj]
            if ri == rj:
                continue
            if segments.shape[0] and _crosses_reference(xi, yi, cows[j, 0], cows[j, 1],
                                                        segments):
                continue
            parent[max(ri, rj)] = min(ri, rj)
    sizes = np.zeros(m, dtype=np.int64)
    for i in range(m):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
        sizes[r] += 1
    if m == 0:
        return 0
    biggest = int(np.argmax(sizes))
    for i in range(m):
        member[i] = parent[i] == biggest
    return m - int(sizes[biggest])


def compiled_reference():
    """The pair loop, compiled and cached like a kernel."""
    import numba

    from herdphys.model import kernels

    kernels.compile_kernels()
    crosses = globals()["_crosses_reference"]
    if not isinstance(crosses, numba.core.dispatcher.Dispatcher):
        globals()["_crosses_reference"] = numba.njit(cache=True)(crosses)
    return numba.njit(cache=True)(main_group_reference)
