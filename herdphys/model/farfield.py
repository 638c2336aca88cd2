"""The herd force with a controlled far-field approximation (``herd.interaction: approximate``).

The pair force ``f_ij = (theta1 - theta2 / r) n_ij`` splits into two sums over the other cows,

    theta1 * sum_j n_ij            the gradient of sum_j |x - x_j|: unit vectors, no decay
    - theta2 * sum_j (x_j - x) / r^2   the gradient of the 2-D logarithmic potential

Cows are sorted along a Morton (Z-order) curve and cut into a quadtree whose nodes are runs of
that order. Every node keeps its count ``n``, centroid ``c``, second moments ``M`` about ``c`` and
``rmax``, the farthest of its cows from ``c``. Seen from a cow at ``x`` with ``u = c - x``,
``r = |u|``, ``û = u / r``, a node whose cows all lie within ``rmax < theta * r`` contributes

    sum_j n_ij      ~ n û + (3 (û·Mû) û - 2 Mû - tr(M) û) / (2 r^2)
    sum_j 1/conj(z_j - z) ~ conj(n / U + Q / U^3),  U = u as a complex number,
                                              Q = M_xx - M_yy + 2i M_xy

Both are second-order Taylor (multipole) expansions about the centroid: the first-order terms
vanish there, so the error of a node is about ``n (rmax / r)^3`` times the term's scale, and
``theta`` bounds ``rmax / r``. Nodes nearer than that are opened; leaves (at most
:data:`LEAF_SIZE` cows) that are near interact pair by pair with the exact formula. No cow is
ever dropped: every cow is in exactly one leaf or accepted node for every target. Robots are
few and always exact.

The returned closest cow distance is exact, not approximated: a node is only accepted as far
when every pair between it and the target leaf is farther apart than ``h``, the closest pair
found inside any one leaf (or twice the ``rmax`` of a node with two cows, an upper bound on its
closest pair), so the closest pair of the herd is always among the exact near pairs.

Targets are grouped by leaf: one walk of the tree serves a leaf's cows, with the acceptance
test made for the leaf's bounding circle, so every cow in it meets ``rmax < theta * r``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable

import numpy as np

from herdphys.model.herd import add_robots_pull, herd_forces, pair_force
from herdphys.model.kernels import njit, prange
from herdphys.schema.world import HerdSpec

HerdKernel = Callable[[np.ndarray, np.ndarray, float, float, np.ndarray, float, float,
                       np.ndarray], float]
"""``(cows, robots, theta1, theta2, noise, sigma, scale, out) -> closest cow distance``."""

LEAF_SIZE = 16
"""Cows a leaf holds at most (unless they share one cell of the finest grid)."""

_BITS = 30
"""Bits per axis of the Morton code: a 60-bit key, cells of 1e-9 of the herd's extent."""

PARALLEL_FROM = 2000
"""Herd size from which the kernel runs its walks on all of numba's threads."""

# OpenMP threads that wait for work by spinning take the cores from everyone else on a shared
# machine, and from each other when a sweep runs a kernel in every worker: on busy cores a
# force on spinning threads takes ten times as long as on sleeping ones (docs/scale.md, from
# tools/benchmarks/bench_farfield_threads.py). Set before numba starts its OpenMP threads; a
# user's choice stands.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


@njit(cache=True)
def _spread(v: int) -> int:
    """The low 30 bits of ``v`` moved to the even bit positions of a 60-bit integer."""
    v &= 0x3FFFFFFF
    v = (v | (v << 16)) & 0x0000FFFF0000FFFF
    v = (v | (v << 8)) & 0x00FF00FF00FF00FF
    v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0F
    v = (v | (v << 2)) & 0x3333333333333333
    v = (v | (v << 1)) & 0x5555555555555555
    return v


@njit(cache=True)
def _sort_cows(cows: np.ndarray, keys: np.ndarray, order: np.ndarray, xs: np.ndarray,
               ys: np.ndarray) -> None:
    """Morton keys of the cows, the order that sorts them, and the positions in that order."""
    m = cows.shape[0]
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(m):
        x = cows[i, 0]
        y = cows[i, 1]
        xmin = min(xmin, x)
        xmax = max(xmax, x)
        ymin = min(ymin, y)
        ymax = max(ymax, y)
    span = max(xmax - xmin, ymax - ymin)
    cells = float(1 << _BITS)
    step = (cells - 1.0) / span if span > 0.0 else 0.0
    for i in range(m):
        qx = int((cows[i, 0] - xmin) * step)
        qy = int((cows[i, 1] - ymin) * step)
        keys[i] = _spread(qx) | (_spread(qy) << 1)
    order[:] = np.argsort(keys, kind="mergesort")
    for k in range(m):
        i = order[k]
        xs[k] = cows[i, 0]
        ys[k] = cows[i, 1]


@njit(cache=True)
def _first_at_least(keys: np.ndarray, order: np.ndarray, lo: int, hi: int, key: int) -> int:
    """The first k in [lo, hi) with keys[order[k]] >= key (the keys are sorted by order)."""
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[order[mid]] < key:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _build_tree(keys: np.ndarray, order: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                leaf_size: int, start: np.ndarray, end: np.ndarray, skip: np.ndarray,
                parent: np.ndarray, moments: np.ndarray) -> int:
    """Cut the sorted cows into a quadtree in depth-first order; returns the node count.

    Node k holds the cows ``start[k]:end[k]`` of the order; its first child, if any, is node
    ``k + 1`` and ``skip[k]`` is the node after its subtree. A node splits at the highest bit
    pair where its keys differ, so every inner node has two to four children and a tree has
    fewer than ``2 m`` nodes. ``moments[k]`` is (n, cx, cy, Mxx, Mxy, Myy, rmax).
    """
    m = xs.shape[0]
    stack_lo = np.empty(4 * _BITS + 8, np.int64)
    stack_hi = np.empty(4 * _BITS + 8, np.int64)
    stack_parent = np.empty(4 * _BITS + 8, np.int64)
    top = 0
    stack_lo[0] = 0
    stack_hi[0] = m
    stack_parent[0] = -1
    top = 1
    count = 0
    while top > 0:
        top -= 1
        lo = stack_lo[top]
        hi = stack_hi[top]
        k = count
        count += 1
        start[k] = lo
        end[k] = hi
        parent[k] = stack_parent[top]
        first = keys[order[lo]]
        last = keys[order[hi - 1]]
        if hi - lo <= leaf_size or first == last:
            continue
        diff = first ^ last
        level = 0
        while (diff >> (2 * level + 2)) != 0:
            level += 1
        shift = 2 * level
        prefix = (first >> (shift + 2)) << (shift + 2)
        bounds = np.empty(5, np.int64)
        bounds[0] = lo
        for q in range(1, 4):
            bounds[q] = _first_at_least(keys, order, lo, hi, prefix + (q << shift))
        bounds[4] = hi
        # Pushed last-first so that the first child is the next node made (depth-first order).
        for q in range(3, -1, -1):
            if bounds[q + 1] > bounds[q]:
                stack_lo[top] = bounds[q]
                stack_hi[top] = bounds[q + 1]
                stack_parent[top] = k
                top += 1
    for k in range(count):
        skip[k] = 1
    for k in range(count - 1, 0, -1):
        skip[parent[k]] += skip[k]
    for k in range(count):
        skip[k] += k
        lo = start[k]
        hi = end[k]
        n = hi - lo
        sx = 0.0
        sy = 0.0
        for s in range(lo, hi):
            sx += xs[s]
            sy += ys[s]
        cx = sx / n
        cy = sy / n
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        r2 = 0.0
        for s in range(lo, hi):
            dx = xs[s] - cx
            dy = ys[s] - cy
            mxx += dx * dx
            mxy += dx * dy
            myy += dy * dy
            r2 = max(r2, dx * dx + dy * dy)
        moments[k, 0] = n
        moments[k, 1] = cx
        moments[k, 2] = cy
        moments[k, 3] = mxx
        moments[k, 4] = mxy
        moments[k, 5] = myy
        moments[k, 6] = math.sqrt(r2)
    return count


@njit(cache=True)
def _closest_bound(xs: np.ndarray, ys: np.ndarray, start: np.ndarray, end: np.ndarray,
                   skip: np.ndarray, moments: np.ndarray, count: int) -> float:
    """An upper bound on the herd's closest pair: the closest pair inside any leaf, or twice
    the ``rmax`` of a node with at least two cows."""
    best2 = np.inf
    for k in range(count):
        lo = start[k]
        hi = end[k]
        if hi - lo < 2:
            continue
        if skip[k] == k + 1:
            for a in range(lo, hi):
                for b in range(a + 1, hi):
                    dx = xs[b] - xs[a]
                    dy = ys[b] - ys[a]
                    best2 = min(best2, dx * dx + dy * dy)
        else:
            r = 2.0 * moments[k, 6]
            best2 = min(best2, r * r)
    return math.sqrt(best2)


@njit(cache=True)
def _walk(leaf: int, xs: np.ndarray, ys: np.ndarray, start: np.ndarray, end: np.ndarray,
          skip: np.ndarray, moments: np.ndarray, count: int, theta: float, h: float,
          theta1: float, theta2: float, ax: np.ndarray, ay: np.ndarray) -> float:
    """The cow-cow force on every cow of one leaf; returns its closest near pair, squared."""
    t_lo = start[leaf]
    t_hi = end[leaf]
    lx = moments[leaf, 1]
    ly = moments[leaf, 2]
    lr = moments[leaf, 6]
    for t in range(t_lo, t_hi):
        ax[t] = 0.0
        ay[t] = 0.0
    best = np.inf
    k = 0
    while k < count:
        cx = moments[k, 1]
        cy = moments[k, 2]
        rmax = moments[k, 6]
        ddx = cx - lx
        ddy = cy - ly
        reach = math.sqrt(ddx * ddx + ddy * ddy) - lr
        if rmax < theta * reach and reach - rmax > h:
            n = moments[k, 0]
            mxx = moments[k, 3]
            mxy = moments[k, 4]
            myy = moments[k, 5]
            trace = mxx + myy
            qx = mxx - myy
            qy = 2.0 * mxy
            for t in range(t_lo, t_hi):
                ux = cx - xs[t]
                uy = cy - ys[t]
                inv2 = 1.0 / (ux * ux + uy * uy)
                inv1 = math.sqrt(inv2)
                hx = ux * inv1
                hy = uy * inv1
                mux = mxx * hx + mxy * hy
                muy = mxy * hx + myy * hy
                umu = hx * mux + hy * muy
                c2 = 0.5 * inv2
                unit_x = n * hx + c2 * (3.0 * umu * hx - 2.0 * mux - trace * hx)
                unit_y = n * hy + c2 * (3.0 * umu * hy - 2.0 * muy - trace * hy)
                # 1 / U = (ux - i uy) / r^2; sum_j 1 / (z_j - z) ~ n / U + Q / U^3
                vx = ux * inv2
                vy = -uy * inv2
                v2x = vx * vx - vy * vy
                v2y = 2.0 * vx * vy
                v3x = v2x * vx - v2y * vy
                v3y = v2x * vy + v2y * vx
                sx = n * vx + qx * v3x - qy * v3y
                sy = n * vy + qx * v3y + qy * v3x
                ax[t] += theta1 * unit_x - theta2 * sx
                ay[t] += theta1 * unit_y + theta2 * sy
            k = skip[k]
        elif skip[k] == k + 1:
            s_lo = start[k]
            s_hi = end[k]
            for t in range(t_lo, t_hi):
                xi = xs[t]
                yi = ys[t]
                fx = 0.0
                fy = 0.0
                for s in range(s_lo, s_hi):
                    if s == t:
                        continue
                    dx = xs[s] - xi
                    dy = ys[s] - yi
                    d2 = dx * dx + dy * dy
                    if d2 < best:
                        best = d2
                    if d2 == 0.0:
                        continue
                    px, py = pair_force(dx, dy, d2, theta1, theta2)
                    fx += px
                    fy += py
                ax[t] += fx
                ay[t] += fy
            k += 1
        else:
            k += 1
    return best


@njit(cache=True)
def _finish(t: int, order: np.ndarray, xs: np.ndarray, ys: np.ndarray, robots: np.ndarray,
            theta1: float, theta2: float, noise: np.ndarray, sigma: float, scale: float,
            m: int, ax: np.ndarray, ay: np.ndarray, out: np.ndarray) -> None:
    """Add the robots (exactly) to cow t of the order and write its scaled force."""
    i = order[t]
    xi = xs[t]
    yi = ys[t]
    fx, fy = add_robots_pull(xi, yi, robots, theta1, theta2, ax[t], ay[t])
    out[i, 0] = (fx / m + sigma * noise[i, 0]) * scale
    out[i, 1] = (fy / m + sigma * noise[i, 1]) * scale


@njit(cache=True)
def _leaves(start: np.ndarray, skip: np.ndarray, count: int, leaves: np.ndarray) -> int:
    n = 0
    for k in range(count):
        if skip[k] == k + 1:
            leaves[n] = k
            n += 1
    return n


@njit(cache=True)
def _forces_serial(leaves: np.ndarray, nleaves: int, order: np.ndarray, xs: np.ndarray,
                   ys: np.ndarray, start: np.ndarray, end: np.ndarray, skip: np.ndarray,
                   moments: np.ndarray, count: int, theta: float, h: float,
                   robots: np.ndarray, theta1: float, theta2: float, noise: np.ndarray,
                   sigma: float, scale: float, ax: np.ndarray, ay: np.ndarray,
                   out: np.ndarray) -> float:
    m = xs.shape[0]
    best = np.inf
    for q in range(nleaves):
        leaf = leaves[q]
        best = min(best, _walk(leaf, xs, ys, start, end, skip, moments, count, theta, h,
                               theta1, theta2, ax, ay))
        for t in range(start[leaf], end[leaf]):
            _finish(t, order, xs, ys, robots, theta1, theta2, noise, sigma, scale, m, ax, ay,
                    out)
    return best


@njit(cache=True, parallel=True)
def _forces_parallel(leaves: np.ndarray, nleaves: int, order: np.ndarray, xs: np.ndarray,
                     ys: np.ndarray, start: np.ndarray, end: np.ndarray, skip: np.ndarray,
                     moments: np.ndarray, count: int, theta: float, h: float,
                     robots: np.ndarray, theta1: float, theta2: float, noise: np.ndarray,
                     sigma: float, scale: float, ax: np.ndarray, ay: np.ndarray,
                     out: np.ndarray) -> float:
    m = xs.shape[0]
    closest = np.empty(nleaves)
    for q in prange(nleaves):
        leaf = leaves[q]
        closest[q] = _walk(leaf, xs, ys, start, end, skip, moments, count, theta, h,
                           theta1, theta2, ax, ay)
        for t in range(start[leaf], end[leaf]):
            _finish(t, order, xs, ys, robots, theta1, theta2, noise, sigma, scale, m, ax, ay,
                    out)
    best = np.inf
    for q in range(nleaves):
        best = min(best, closest[q])
    return best


class FarFieldForces:
    """The approximate herd force for a herd of ``m`` cows, with its work arrays kept.

    Call it as :func:`herdphys.model.herd.herd_forces` is called (same arguments, same meaning, the
    closest cow distance returned); ``theta`` is the largest ``rmax / r`` of an accepted node.
    """

    def __init__(self, m: int, theta: float, leaf_size: int = LEAF_SIZE,
                 parallel: bool | None = None) -> None:
        if not 0.0 < theta < 1.0:
            raise ValueError("theta must be in (0, 1)")
        self.m = m
        self.theta = theta
        self.leaf_size = max(1, leaf_size)
        self.parallel = m >= PARALLEL_FROM if parallel is None else parallel
        capacity = 2 * max(m, 1) + 1
        self._keys = np.zeros(m, np.int64)
        self._order = np.zeros(m, np.int64)
        self._xs = np.zeros(m)
        self._ys = np.zeros(m)
        self._ax = np.zeros(m)
        self._ay = np.zeros(m)
        self._start = np.zeros(capacity, np.int64)
        self._end = np.zeros(capacity, np.int64)
        self._skip = np.zeros(capacity, np.int64)
        self._parent = np.zeros(capacity, np.int64)
        self._moments = np.zeros((capacity, 7))
        self._leaves = np.zeros(capacity, np.int64)

    def __call__(self, cows: np.ndarray, robots: np.ndarray, theta1: float, theta2: float,
                 noise: np.ndarray, sigma: float, scale: float, out: np.ndarray) -> float:
        m = cows.shape[0]
        if m != self.m:
            raise ValueError(f"built for {self.m} cows, given {m}")
        if m == 0:
            return math.inf
        _sort_cows(cows, self._keys, self._order, self._xs, self._ys)
        count = _build_tree(self._keys, self._order, self._xs, self._ys, self.leaf_size,
                            self._start, self._end, self._skip, self._parent, self._moments)
        h = _closest_bound(self._xs, self._ys, self._start, self._end, self._skip,
                           self._moments, count)
        nleaves = _leaves(self._start, self._skip, count, self._leaves)
        kernel = _forces_parallel if self.parallel else _forces_serial
        best = kernel(self._leaves, nleaves, self._order, self._xs, self._ys, self._start,
                      self._end, self._skip, self._moments, count, self.theta, h, robots,
                      theta1, theta2, noise, sigma, scale, self._ax, self._ay, out)
        return math.sqrt(best)


def herd_kernel(herd: HerdSpec) -> HerdKernel:
    """The herd force a world asks for: the exact all-pairs kernel or the far-field one."""
    if herd.interaction == "exact":
        return herd_forces
    return FarFieldForces(herd.size, herd.approximation.theta)
