"""Method 2's herd prediction (section V of the paper) and the safety margin ``s_min`` of its ray.

The model: a herd of 30 following ``n`` leaders heads straight for them at the speed
``v_n = slope * n + intercept`` (the paper fits ``v_n = 0.0102 n - 0.0013``), and a moving
leader drags the herd along, so the herd centre's predicted velocity is

    p_fL' = v_n (p_L - p_f) / |p_L - p_f|,        p_f' = p_fL' + p_L'

and its predicted trajectory the ray ``p_f + p_f' t`` for ``t`` in ``[0, horizon]``.

``s_min`` is how close that ray comes to the bounds ``b+``/``b-``. The bounds are the edge of the
tube of points within ``d`` of the path (see :mod:`herdphys.model.geometry`), so a point inside the
tube is ``d - dist(point, path)`` from them, and

    s_min = clip(min over t of (d - dist(p_f + p_f' t, path)), 0, d)

which is 0 as soon as the ray leaves the tube (or starts outside it).

The largest distance of the ray from the path is found by branch and bound, exact to
``tolerance`` (1 mm): on a piece of the ray, the distance to any one path segment is convex, so
its largest value on the piece is at an end, and the smallest of those end values over the
segments bounds the distance to the path on the whole piece. Pieces whose bound cannot beat the
best distance found are dropped; the rest are halved.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit

PAPER_SLOPE = 0.0102
"""The paper's fit of the herd's approach speed: ``v_n = 0.0102 n - 0.0013`` (m/s)."""
PAPER_INTERCEPT = -0.0013

_STACK = 256


def approach_speed(slope: float, intercept: float, n: int) -> float:
    """``v_n``: how fast the herd centre approaches ``n`` stationary leaders (m/s)."""
    return slope * n + intercept


@njit(cache=True)
def _segment_distance(points: np.ndarray, k: int, x: float, y: float) -> float:
    ax = points[k, 0]
    ay = points[k, 1]
    dx = points[k + 1, 0] - ax
    dy = points[k + 1, 1] - ay
    u = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
    u = min(max(u, 0.0), 1.0)
    px = ax + u * dx - x
    py = ay + u * dy - y
    return math.sqrt(px * px + py * py)


@njit(cache=True)
def _path_distance(points: np.ndarray, x: float, y: float) -> float:
    best = np.inf
    for k in range(points.shape[0] - 1):
        best = min(best, _segment_distance(points, k, x, y))
    return best


@njit(cache=True)
def _bound(points: np.ndarray, ax: float, ay: float, bx: float, by: float) -> float:
    """An upper bound of the distance to the path over the segment a->b (see module doc)."""
    best = np.inf
    for k in range(points.shape[0] - 1):
        best = min(best, max(_segment_distance(points, k, ax, ay),
                             _segment_distance(points, k, bx, by)))
    return best


@njit(cache=True)
def ray_max_distance(points: np.ndarray, x: float, y: float, vx: float, vy: float,
                     horizon: float, stop_above: float, tolerance: float) -> float:
    """The largest distance from the path of the ray (x, y) + (vx, vy) t, t in [0, horizon].

    Exact to ``tolerance``; returns as soon as a point farther than ``stop_above`` is found
    (the caller only needs to know that the ray left the tube).
    """
    ex = x + vx * horizon
    ey = y + vy * horizon
    fa = _path_distance(points, x, y)
    fb = _path_distance(points, ex, ey)
    best = max(fa, fb)
    if best > stop_above or horizon <= 0.0:
        return best
    lo = np.empty(_STACK)
    hi = np.empty(_STACK)
    top = 0
    lo[0] = 0.0
    hi[0] = horizon
    top = 1
    while top > 0:
        top -= 1
        t0 = lo[top]
        t1 = hi[top]
        ub = _bound(points, x + vx * t0, y + vy * t0, x + vx * t1, y + vy * t1)
        if ub <= best + tolerance:
            continue
        tm = 0.5 * (t0 + t1)
        fm = _path_distance(points, x + vx * tm, y + vy * tm)
        if fm > best:
            best = fm
            if best > stop_above:
                return best
        if top + 2 > _STACK:
            # Out of room (never seen in practice): keep the bound, which errs on the safe side.
            best = max(best, ub)
            continue
        lo[top] = t0
        hi[top] = tm
        lo[top + 1] = tm
        hi[top + 1] = t1
        top += 2
    return best


@njit(cache=True)
def s_min_of_ray(points: np.ndarray, bound: float, x: float, y: float, vx: float, vy: float,
                 horizon: float) -> float:
    """``s_min`` of the ray (x, y) + (vx, vy) t, t in [0, horizon], for bounds at ``bound``."""
    far = ray_max_distance(points, x, y, vx, vy, horizon, bound, 1e-3)
    return min(max(bound - far, 0.0), bound)


@njit(cache=True)
def predicted_velocity(leader: np.ndarray, leader_velocity: np.ndarray, center: np.ndarray,
                       speed: float) -> tuple[float, float]:
    """``p_f' = v_n (p_L - p_f) / |p_L - p_f| + p_L'`` (just ``p_L'`` when p_L == p_f)."""
    dx = leader[0] - center[0]
    dy = leader[1] - center[1]
    dist = math.sqrt(dx * dx + dy * dy)
    vx = leader_velocity[0]
    vy = leader_velocity[1]
    if dist > 0.0:
        vx += speed * dx / dist
        vy += speed * dy / dist
    return vx, vy


@njit(cache=True)
def adaptive_gain(points: np.ndarray, bound: float, alpha: float, horizon: float,
                  v_n: float, leader: np.ndarray, center: np.ndarray, tx: float, ty: float,
                  min_distance: float, tolerance: float) -> tuple[float, float]:
    """Method 2's gain: the ``k`` in [0, alpha] with ``k = alpha * s_min(k) / d``.

    ``s_min(k)`` is the margin of the herd ray when the leader moves at ``k / |p_L - p_f|``
    along the unit tangent (tx, ty): the gain sets the leader's velocity, which enters the
    prediction that sets the gain. ``g(k) = alpha s_min(k) / d - k`` is continuous, ``>= 0`` at
    0 and ``<= 0`` at alpha, so bisection finds a root to within ``tolerance``.
    Returns (gain, s_min at that gain).
    """
    dx = leader[0] - center[0]
    dy = leader[1] - center[1]
    dist = math.sqrt(dx * dx + dy * dy)
    ax = 0.0
    ay = 0.0
    if dist > 0.0:
        ax = v_n * dx / dist
        ay = v_n * dy / dist
    per_gain = 1.0 / max(dist, min_distance)
    x = center[0]
    y = center[1]
    s_lo = s_min_of_ray(points, bound, x, y, ax, ay, horizon)
    if s_lo <= 0.0:
        return 0.0, 0.0
    s = s_min_of_ray(points, bound, x, y, ax + alpha * per_gain * tx,
                     ay + alpha * per_gain * ty, horizon)
    if alpha * s / bound >= alpha:
        return alpha, s
    lo = 0.0
    hi = alpha
    while hi - lo > tolerance:
        k = 0.5 * (lo + hi)
        s = s_min_of_ray(points, bound, x, y, ax + k * per_gain * tx, ay + k * per_gain * ty,
                         horizon)
        if alpha * s / bound >= k:
            lo = k
            s_lo = s
        else:
            hi = k
    return lo, s_lo


def s_min(path_points: np.ndarray, bound: float, start: tuple[float, float] | np.ndarray,
          velocity: tuple[float, float] | np.ndarray, horizon: float) -> float:
    """``s_min`` of the predicted herd ray, from Python (for tests and analysis)."""
    points = np.ascontiguousarray(path_points, dtype=np.float64)
    return float(s_min_of_ray(points, float(bound), float(start[0]), float(start[1]),
                              float(velocity[0]), float(velocity[1]), float(horizon)))
