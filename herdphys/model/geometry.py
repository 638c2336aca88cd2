"""Paths and regions as packed arrays, with compiled queries the step loop can afford.

A :class:`Path` is a polyline with cumulative arc length. The bounds of the paper (``b+`` and
``b-`` at distance ``d`` either side) are read as the tube of points within ``d`` of the path, so
a point is outside the bounds exactly when its distance to the path exceeds ``d``; at the outside
of a corner the tube is rounded, which is where the paper's offset curves leave a gap.

:class:`Regions` packs circles and polygons (danger regions) so that one compiled call can test
every cow against every region.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from herdphys.model.kernels import njit

CIRCLE = 0
POLYGON = 1


@njit(cache=True)
def _segment_nearest(ax: float, ay: float, bx: float, by: float, x: float, y: float,
                     lo: float, hi: float) -> tuple[float, float]:
    """Nearest point of segment a->b to (x, y), with the segment parameter clamped to [lo, hi].

    Returns (squared distance, parameter in [0, 1]).
    """
    dx = bx - ax
    dy = by - ay
    length2 = dx * dx + dy * dy
    u = ((x - ax) * dx + (y - ay) * dy) / length2
    u = min(max(u, lo), hi)
    px = ax + u * dx - x
    py = ay + u * dy - y
    return px * px + py * py, u


@njit(cache=True)
def project(points: np.ndarray, cum: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """Distance from (x, y) to the polyline and the arc length of its nearest point."""
    best = np.inf
    best_s = 0.0
    for k in range(points.shape[0] - 1):
        d2, u = _segment_nearest(points[k, 0], points[k, 1], points[k + 1, 0], points[k + 1, 1],
                                 x, y, 0.0, 1.0)
        if d2 < best:
            best = d2
            best_s = cum[k] + u * (cum[k + 1] - cum[k])
    return math.sqrt(best), best_s


@njit(cache=True)
def project_window(points: np.ndarray, cum: np.ndarray, x: float, y: float,
                   s_lo: float, s_hi: float) -> tuple[float, float]:
    """Like :func:`project`, but only over the part of the path with arc length in [s_lo, s_hi]."""
    best = np.inf
    best_s = s_lo
    for k in range(points.shape[0] - 1):
        seg = cum[k + 1] - cum[k]
        if cum[k + 1] < s_lo or cum[k] > s_hi:
            continue
        lo = max(0.0, (s_lo - cum[k]) / seg)
        hi = min(1.0, (s_hi - cum[k]) / seg)
        d2, u = _segment_nearest(points[k, 0], points[k, 1], points[k + 1, 0], points[k + 1, 1],
                                 x, y, lo, hi)
        if d2 < best:
            best = d2
            best_s = cum[k] + u * seg
    return math.sqrt(best), best_s


@njit(cache=True)
def _segment_at(cum: np.ndarray, s: float) -> int:
    """Index of the segment that carries arc length s (a vertex belongs to the segment after it)."""
    last = cum.shape[0] - 2
    k = int(np.searchsorted(cum, s, side="right")) - 1
    return min(max(k, 0), last)


@njit(cache=True)
def point_at(points: np.ndarray, cum: np.ndarray, s: float) -> tuple[float, float]:
    """The path point at arc length s (clamped to the path's ends)."""
    s = min(max(s, 0.0), cum[-1])
    k = _segment_at(cum, s)
    u = (s - cum[k]) / (cum[k + 1] - cum[k])
    return (points[k, 0] + u * (points[k + 1, 0] - points[k, 0]),
            points[k, 1] + u * (points[k + 1, 1] - points[k, 1]))


@njit(cache=True)
def tangent_at(points: np.ndarray, cum: np.ndarray, s: float) -> tuple[float, float]:
    """The unit tangent T of the path at arc length s."""
    k = _segment_at(cum, min(max(s, 0.0), cum[-1]))
    dx = points[k + 1, 0] - points[k, 0]
    dy = points[k + 1, 1] - points[k, 1]
    n = math.sqrt(dx * dx + dy * dy)
    return dx / n, dy / n


@dataclass(frozen=True)
class Path:
    """A polyline path with cumulative arc length ``cum`` (``cum[0] == 0``)."""

    points: np.ndarray
    cum: np.ndarray
    bound: float

    @classmethod
    def from_waypoints(cls, waypoints: Sequence[Sequence[float]], bound: float) -> Path:
        points = np.ascontiguousarray(waypoints, dtype=np.float64)
        seg = np.sqrt(np.sum(np.diff(points, axis=0) ** 2, axis=1))
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        return cls(points, cum, float(bound))

    @property
    def length(self) -> float:
        return float(self.cum[-1])

    def project(self, xy: Sequence[float]) -> tuple[float, float]:
        """(distance to the path, arc length of the nearest point)."""
        return project(self.points, self.cum, float(xy[0]), float(xy[1]))

    def point_at(self, s: float) -> np.ndarray:
        return np.array(point_at(self.points, self.cum, float(s)))

    def tangent_at(self, s: float) -> np.ndarray:
        return np.array(tangent_at(self.points, self.cum, float(s)))

    def distances(self, xy: np.ndarray) -> np.ndarray:
        """Distance to the path of each point of an (N, 2) array (for plots and tests)."""
        return np.array([self.project(p)[0] for p in np.asarray(xy, dtype=float)])


@njit(cache=True)
def _inside_polygon(verts: np.ndarray, start: int, stop: int, x: float, y: float) -> bool:
    """Even-odd rule: is (x, y) inside the polygon verts[start:stop]?"""
    inside = False
    j = stop - 1
    for i in range(start, stop):
        xi, yi = verts[i, 0], verts[i, 1]
        xj, yj = verts[j, 0], verts[j, 1]
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


@njit(cache=True)
def _polygon_edge_distance(verts: np.ndarray, start: int, stop: int, x: float, y: float) -> float:
    best = np.inf
    j = stop - 1
    for i in range(start, stop):
        d2, _ = _segment_nearest(verts[j, 0], verts[j, 1], verts[i, 0], verts[i, 1], x, y,
                                 0.0, 1.0)
        best = min(best, d2)
        j = i
    return math.sqrt(best)


@njit(cache=True)
def region_contains(kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray,
                    offsets: np.ndarray, k: int, x: float, y: float) -> bool:
    if kinds[k] == CIRCLE:
        dx = x - circles[k, 0]
        dy = y - circles[k, 1]
        return dx * dx + dy * dy < circles[k, 2] * circles[k, 2]
    return _inside_polygon(verts, offsets[k], offsets[k + 1], x, y)


@njit(cache=True)
def region_distance(kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray,
                    offsets: np.ndarray, k: int, x: float, y: float) -> float:
    """Distance from (x, y) to region k: 0 inside, else the distance to its edge."""
    if region_contains(kinds, circles, verts, offsets, k, x, y):
        return 0.0
    if kinds[k] == CIRCLE:
        return math.hypot(x - circles[k, 0], y - circles[k, 1]) - circles[k, 2]
    return _polygon_edge_distance(verts, offsets[k], offsets[k + 1], x, y)


@dataclass(frozen=True)
class Regions:
    """Circles and polygons packed for compiled queries.

    ``circles[k] = (cx, cy, r)`` for a circle; for a polygon it holds the vertex centroid and the
    largest centre-to-vertex distance (its size). Polygon k's vertices are
    ``verts[offsets[k]:offsets[k + 1]]``.
    """

    names: tuple[str, ...]
    kinds: np.ndarray
    circles: np.ndarray
    verts: np.ndarray
    offsets: np.ndarray

    @classmethod
    def build(cls, shapes: Sequence[tuple[str, tuple[float, float, float] | None,
                                          Sequence[Sequence[float]] | None]]) -> Regions:
        """From (name, circle (cx, cy, r) or None, polygon vertices or None) triples."""
        kinds = np.zeros(len(shapes), dtype=np.int64)
        circles = np.zeros((len(shapes), 3))
        verts: list[Sequence[float]] = []
        offsets = [0]
        for k, (_, circle, polygon) in enumerate(shapes):
            if circle is not None:
                kinds[k] = CIRCLE
                circles[k] = circle
            else:
                assert polygon is not None
                kinds[k] = POLYGON
                poly = np.asarray(polygon, dtype=float)
                centre = poly.mean(axis=0)
                circles[k] = (*centre, float(np.max(np.hypot(*(poly - centre).T))))
                verts.extend(poly.tolist())
            offsets.append(len(verts))
        return cls(
            names=tuple(name for name, _, _ in shapes),
            kinds=kinds,
            circles=circles,
            verts=np.array(verts, dtype=float).reshape(-1, 2),
            offsets=np.array(offsets, dtype=np.int64),
        )

    @classmethod
    def of_danger(cls, danger: Sequence[Any]) -> Regions:
        """From a world's ``danger`` entries (each a circle or a polygon)."""
        return cls.build([
            (d.name, (*d.circle.center, d.circle.radius) if d.circle else None, d.polygon)
            for d in danger
        ])

    def __len__(self) -> int:
        return len(self.names)

    def contains(self, k: int, xy: Sequence[float]) -> bool:
        return bool(region_contains(self.kinds, self.circles, self.verts, self.offsets, k,
                                    float(xy[0]), float(xy[1])))

    def distance(self, k: int, xy: Sequence[float]) -> float:
        return float(region_distance(self.kinds, self.circles, self.verts, self.offsets, k,
                                     float(xy[0]), float(xy[1])))

    @property
    def centers(self) -> np.ndarray:
        return self.circles[:, :2]
