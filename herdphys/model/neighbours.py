"""Neighbours of every cow on a grid of cells: those within a distance, and the n nearest.

A discrete-time herd model (Strömbom's) asks, each step, which cows are within ``r_a`` of each
cow and where the centre of its ``n`` nearest lies. The close ones are found on a grid of square
cells whose keys are sorted once per step (O(m log m)); a cell's cows are found by binary search
among the keys, so a grid as large as the herd's spread costs no memory. The n nearest are found
on a grid of their own, sized to the herd (about n / :data:`PER_CELL` cows a cell at its mean
density, so never more cells than cows) and filled by a counting sort: each cow gathers the cows
within a reach that the previous cow's n-th nearest sets, and selects the n nearest among them
(:func:`nearest_centres`). With ``n = m - 1`` (every other cow, the papers' global case) the
centre is the herd's sum less the cow's own: O(m).
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit


@njit(cache=True)
def _bounds(points: np.ndarray) -> tuple[float, float, float, float]:
    """The points' bounding box, ``(x0, y0, x1, y1)``."""
    x0 = np.inf
    y0 = np.inf
    x1 = -np.inf
    y1 = -np.inf
    for i in range(points.shape[0]):
        x0 = min(x0, points[i, 0])
        y0 = min(y0, points[i, 1])
        x1 = max(x1, points[i, 0])
        y1 = max(y1, points[i, 1])
    return x0, y0, x1, y1


@njit(cache=True)
def _grid(points: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray, float, float, int,
                                                     int]:
    """``(order, keys, x0, y0, nx, ny)``: the points' indices sorted by cell key and the
    sorted keys (``cx * ny + cy``), the grid's origin and size in cells."""
    m = points.shape[0]
    x0, y0, x1, y1 = _bounds(points)
    nx = int((x1 - x0) / cell) + 1
    ny = int((y1 - y0) / cell) + 1
    keys = np.empty(m, np.int64)
    for i in range(m):
        cx = min(int((points[i, 0] - x0) / cell), nx - 1)
        cy = min(int((points[i, 1] - y0) / cell), ny - 1)
        keys[i] = cx * ny + cy
    order = np.argsort(keys, kind="mergesort")
    return order, keys[order], x0, y0, nx, ny


@njit(cache=True)
def _cell_range(keys: np.ndarray, key: int) -> tuple[int, int]:
    lo = np.searchsorted(keys, key, side="left")
    hi = np.searchsorted(keys, key, side="right")
    return int(lo), int(hi)


@njit(cache=True)
def repulsion(points: np.ndarray, radius: float, out: np.ndarray) -> None:
    """``out[i]``: the unit vector of the sum of unit vectors from every other point closer
    than ``radius`` to point i (zero if there is none, or the sum vanishes); coincident
    points push nowhere."""
    m = points.shape[0]
    for i in range(m):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
    if m < 2 or radius <= 0.0:
        return
    order, keys, x0, y0, nx, ny = _grid(points, radius)
    r2 = radius * radius
    for i in range(m):
        xi = points[i, 0]
        yi = points[i, 1]
        cx = min(int((xi - x0) / radius), nx - 1)
        cy = min(int((yi - y0) / radius), ny - 1)
        sx = 0.0
        sy = 0.0
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                lo, hi = _cell_range(keys, gx * ny + gy)
                for k in range(lo, hi):
                    j = order[k]
                    if j == i:
                        continue
                    dx = xi - points[j, 0]
                    dy = yi - points[j, 1]
                    d2 = dx * dx + dy * dy
                    if d2 < r2 and d2 > 0.0:
                        d = math.sqrt(d2)
                        sx += dx / d
                        sy += dy / d
        norm = math.sqrt(sx * sx + sy * sy)
        if norm > 0.0:
            out[i, 0] = sx / norm
            out[i, 1] = sy / norm


PER_CELL = 4.0
"""The n-nearest grid's cells hold about n / PER_CELL cows at the herd's mean density: a cow's
n nearest then span a few cells, and the cells its reach only grazes hold few cows (4 was the
fastest of 1 to 32, tools/benchmarks/bench_neighbours.py)."""


@njit(cache=True)
def _cells(points: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, float, float, float,
                                                 int, int]:
    """``(start, order, x0, y0, cell, nx, ny)``: a grid of square cells over the points'
    bounding box, sized for the n nearest, as a counting sort: cell ``c = cx * ny + cy`` holds
    ``order[start[c]:start[c + 1]]`` (ascending ids). There are at most ``3 PER_CELL m / n +
    1`` cells, whatever the herd's spread: the memory is O(m)."""
    m = points.shape[0]
    x0, y0, x1, y1 = _bounds(points)
    w = x1 - x0
    h = y1 - y0
    share = n / (PER_CELL * m)
    cell = max(math.sqrt(w * h * share), max(w, h) * share, 1e-9)
    nx = int(w / cell) + 1
    ny = int(h / cell) + 1
    keys = np.empty(m, np.int64)
    start = np.zeros(nx * ny + 1, np.int64)
    for i in range(m):
        cx = min(int((points[i, 0] - x0) / cell), nx - 1)
        cy = min(int((points[i, 1] - y0) / cell), ny - 1)
        keys[i] = cx * ny + cy
        start[keys[i] + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(m, np.int64)
    for i in range(m):
        order[fill[keys[i]]] = i
        fill[keys[i]] += 1
    return start, order, x0, y0, cell, nx, ny


@njit(cache=True)
def _before(d: float, j: int, e: float, k: int) -> bool:
    """Whether neighbour (distance d, id j) comes before (e, k): nearer, or as near and a
    smaller id."""
    return d < e or (d == e and j < k)


@njit(cache=True)
def _select(dist: np.ndarray, ids: np.ndarray, count: int, n: int) -> None:
    """Reorder the first ``count`` neighbours so that the ``n`` first in :func:`_before`'s
    order come first (in no order): Hoare's quickselect, O(count) on average."""
    lo = 0
    hi = count - 1
    while lo < hi:
        mid = (lo + hi) // 2
        pd = dist[mid]
        pj = ids[mid]
        a = lo
        b = hi
        while a <= b:
            while _before(dist[a], ids[a], pd, pj):
                a += 1
            while _before(pd, pj, dist[b], ids[b]):
                b -= 1
            if a <= b:
                dist[a], dist[b] = dist[b], dist[a]
                ids[a], ids[b] = ids[b], ids[a]
                a += 1
                b -= 1
        # [lo, b] before the pivot or equal, [a, hi] after or equal, between them the pivot.
        if n - 1 <= b:
            hi = b
        elif n - 1 >= a:
            lo = a
        else:
            return


GROW = 1.3
"""How much a cow's search reaches beyond the previous cow's n-th nearest (squared distance):
cows are visited cell by cell, so the previous is a neighbour with about the same spread."""


@njit(cache=True)
def nearest_centres(points: np.ndarray, n: int, out: np.ndarray) -> None:
    """``out[i]``: the centre of the ``n`` points nearest point i (itself left out; ties in
    distance by index); every other point when ``n >= m - 1``.

    Each point gathers the points within a reach of it, from the cells that reach touches:
    the previous point's n-th nearest distance (times :data:`GROW`), twice as far again while
    fewer than n are found. The n nearest are then selected from those (they are the n
    nearest of all: every point not gathered lies beyond the reach) and summed in the order
    the selection leaves: the same centre as a sort by distance gives, to rounding. O(m n)
    a step at the herd's density."""
    m = points.shape[0]
    if m < 2:
        for i in range(m):
            out[i, 0] = points[i, 0]
            out[i, 1] = points[i, 1]
        return
    if n >= m - 1:
        sx = 0.0
        sy = 0.0
        for i in range(m):
            sx += points[i, 0]
            sy += points[i, 1]
        for i in range(m):
            out[i, 0] = (sx - points[i, 0]) / (m - 1)
            out[i, 1] = (sy - points[i, 1]) / (m - 1)
        return
    start, order, gx0, gy0, cell, nx, ny = _cells(points, n)
    xs = np.empty(m)
    ys = np.empty(m)
    for k in range(m):
        xs[k] = points[order[k], 0]
        ys[k] = points[order[k], 1]
    dist = np.empty(m)
    ids = np.empty(m, np.int64)
    # A first reach: the n nearest at the box's mean density, in cells of about n / PER_CELL.
    reach2 = cell * cell * PER_CELL / math.pi
    for c in range(nx * ny):
        for slot in range(start[c], start[c + 1]):
            i = order[slot]
            xi = xs[slot]
            yi = ys[slot]
            while True:
                r = math.sqrt(reach2)
                ax = max(int((xi - r - gx0) / cell), 0)
                bx = min(int((xi + r - gx0) / cell), nx - 1)
                ay = max(int((yi - r - gy0) / cell), 0)
                by = min(int((yi + r - gy0) / cell), ny - 1)
                count = 0
                for gx in range(ax, bx + 1):
                    lx = gx0 + gx * cell
                    ddx = max(lx - xi, xi - (lx + cell), 0.0)
                    for gy in range(ay, by + 1):
                        ly = gy0 + gy * cell
                        ddy = max(ly - yi, yi - (ly + cell), 0.0)
                        if ddx * ddx + ddy * ddy > reach2:
                            continue
                        g = gx * ny + gy
                        for k in range(start[g], start[g + 1]):
                            dx = xs[k] - xi
                            dy = ys[k] - yi
                            d2 = dx * dx + dy * dy
                            # Written always, kept if near (no branch to mispredict).
                            dist[count] = d2
                            ids[count] = order[k]
                            count += (d2 <= reach2) & (k != slot)
                if count >= n:
                    break
                reach2 *= 4.0
            _select(dist, ids, count, n)
            sx = 0.0
            sy = 0.0
            kth = 0.0
            for k in range(n):
                j = ids[k]
                sx += points[j, 0]
                sy += points[j, 1]
                kth = max(kth, dist[k])
            out[i, 0] = sx / n
            out[i, 1] = sy / n
            reach2 = max(kth * GROW, cell * cell / 64.0)
