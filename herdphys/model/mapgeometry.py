"""The map's built geometry: a world's path, danger regions, fences and goal, packed once.

:class:`~herdphys.engine.sim.Simulation` builds one :class:`MapGeometry` from its world and hands
the
same object to everything that needs it (the controllers, the metrics, the contact sensor and
the renderer), so nobody rebuilds the path from the waypoints and every part measures against
the same arrays.

Fences are packed as segments with their half thickness; :func:`nearest_fence` finds, for each
of a few bodies, the closest fence surface point in one compiled call (a robot's "how far am I
from the fence and which way is it").
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from herdphys.model.geometry import Path, Regions
from herdphys.model.goal import Goal
from herdphys.model.kernels import njit

if TYPE_CHECKING:
    from herdphys.schema.world import World


@njit(cache=True)
def nearest_fence(segments: np.ndarray, half: np.ndarray, owner: np.ndarray, xy: np.ndarray,
                  radius: float, points: np.ndarray, gaps: np.ndarray, normals: np.ndarray,
                  fence: np.ndarray) -> None:
    """For each point of ``xy`` (N, 2): the nearest point on any fence's centre line, the gap
    between a body of ``radius`` there and the fence's surface (negative: pressed into it), the
    unit normal from the fence toward the body and the fence's index. No fences: gap ``inf``.
    """
    for i in range(xy.shape[0]):
        x = xy[i, 0]
        y = xy[i, 1]
        best = np.inf
        bx = 0.0
        by = 0.0
        bk = -1
        for k in range(segments.shape[0]):
            ax = segments[k, 0]
            ay = segments[k, 1]
            dx = segments[k, 2] - ax
            dy = segments[k, 3] - ay
            length2 = dx * dx + dy * dy
            u = ((x - ax) * dx + (y - ay) * dy) / length2 if length2 > 0.0 else 0.0
            u = min(max(u, 0.0), 1.0)
            px = ax + u * dx
            py = ay + u * dy
            d = math.sqrt((x - px) * (x - px) + (y - py) * (y - py)) - half[k]
            if d < best:
                best = d
                bx = px
                by = py
                bk = k
        if bk < 0:
            points[i, 0] = np.nan
            points[i, 1] = np.nan
            gaps[i] = np.inf
            normals[i, 0] = 0.0
            normals[i, 1] = 0.0
            fence[i] = -1
            continue
        points[i, 0] = bx
        points[i, 1] = by
        gaps[i] = best - radius
        nx = x - bx
        ny = y - by
        norm = math.sqrt(nx * nx + ny * ny)
        if norm > 0.0:
            normals[i, 0] = nx / norm
            normals[i, 1] = ny / norm
        else:
            normals[i, 0] = 0.0
            normals[i, 1] = 0.0
        fence[i] = owner[bk]


@njit(cache=True)
def point_segment2(px: float, py: float, ax: float, ay: float, bx: float, by: float
                   ) -> float:
    """The squared distance from (px, py) to the segment a-b."""
    dx = bx - ax
    dy = by - ay
    length2 = dx * dx + dy * dy
    u = ((px - ax) * dx + (py - ay) * dy) / length2 if length2 > 0.0 else 0.0
    u = min(max(u, 0.0), 1.0)
    ex = ax + u * dx - px
    ey = ay + u * dy - py
    return ex * ex + ey * ey


@njit(cache=True)
def side(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Which side of the line a-b the point p is on: the cross product ``(b - a) x (p - a)``,
    > 0 to the left, < 0 to the right, 0 on the line."""
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@njit(cache=True)
def segments_cross(px: float, py: float, qx: float, qy: float, ax: float, ay: float,
                   bx: float, by: float) -> bool:
    """Whether the segments p-q and a-b cross: each one's ends strictly on either side of the
    other's line (segments that only touch, or lie on one line, do not). The one crossing test
    of the fences, the herd's split and the geodesic goal."""
    return (side(ax, ay, px, py, qx, qy) * side(bx, by, px, py, qx, qy) < 0.0
            and side(px, py, ax, ay, bx, by) * side(qx, qy, ax, ay, bx, by) < 0.0)


@njit(cache=True)
def line_hits_fence(segments: np.ndarray, half: np.ndarray, px: float, py: float, qx: float,
                    qy: float, radius: float) -> bool:
    """Whether a body of ``radius`` moving straight from p to q would touch a fence."""
    for k in range(segments.shape[0]):
        ax = segments[k, 0]
        ay = segments[k, 1]
        bx = segments[k, 2]
        by = segments[k, 3]
        reach = half[k] + radius
        if segments_cross(px, py, qx, qy, ax, ay, bx, by):
            return True
        near = min(point_segment2(px, py, ax, ay, bx, by),
                   point_segment2(qx, qy, ax, ay, bx, by),
                   point_segment2(ax, ay, px, py, qx, qy),
                   point_segment2(bx, by, px, py, qx, qy))
        if near < reach * reach:
            return True
    return False


@dataclass(frozen=True)
class Fences:
    """Every fence as straight segments: ``segments[k] = (ax, ay, bx, by)``, ``half[k]`` its half
    thickness and ``owner[k]`` the index of the fence (in ``world.all_fences``) it belongs to."""

    segments: np.ndarray
    half: np.ndarray
    owner: np.ndarray

    @classmethod
    def from_world(cls, world: World) -> Fences:
        segments: list[tuple[float, float, float, float]] = []
        half: list[float] = []
        owner: list[int] = []
        for i, fence in enumerate(world.all_fences):
            pts = fence.points
            for (ax, ay), (bx, by) in itertools.pairwise(pts):
                segments.append((ax, ay, bx, by))
                half.append(fence.thickness / 2.0)
                owner.append(i)
        return cls(np.array(segments, dtype=np.float64).reshape(-1, 4),
                   np.array(half, dtype=np.float64), np.array(owner, dtype=np.int64))

    def __len__(self) -> int:
        return int(self.owner[-1]) + 1 if len(self.owner) else 0

    def blocks(self, p: np.ndarray, q: np.ndarray, radius: float = 0.0) -> bool:
        """Whether a body of ``radius`` going straight from p to q would touch a fence."""
        return bool(line_hits_fence(self.segments, self.half, float(p[0]), float(p[1]),
                                    float(q[0]), float(q[1]), float(radius)))

    def nearest(self, xy: np.ndarray, radius: float = 0.0) -> FenceProximity:
        """The nearest fence surface of each point (N, 2), for a body of ``radius``."""
        xy = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
        out = FenceProximity.empty(len(xy))
        out.update(self, xy, radius)
        return out


@dataclass
class FenceProximity:
    """Where the nearest fence is, for each of N bodies (arrays updated in place each step)."""

    points: np.ndarray
    """(N, 2) nearest point on a fence's centre line (NaN without fences)."""
    gaps: np.ndarray
    """(N,) gap between the body's surface and the fence's surface, m (< 0: pressed in)."""
    normals: np.ndarray
    """(N, 2) unit vector from the fence toward the body."""
    fence: np.ndarray
    """(N,) index of that fence in ``world.all_fences`` (-1 without fences)."""

    @classmethod
    def empty(cls, count: int) -> FenceProximity:
        return cls(np.full((count, 2), np.nan), np.full(count, np.inf), np.zeros((count, 2)),
                   np.full(count, -1, dtype=np.int64))

    def update(self, fences: Fences, xy: np.ndarray, radius: float) -> None:
        nearest_fence(fences.segments, fences.half, fences.owner, xy, radius, self.points,
                      self.gaps, self.normals, self.fence)


@dataclass(frozen=True)
class MapGeometry:
    """What a world's map is made of, built once: see the module's docs."""

    width: float
    height: float
    path: Path | None
    regions: Regions
    fences: Fences
    goal: Goal | None

    @classmethod
    def from_world(cls, world: World) -> MapGeometry:
        path = (Path.from_waypoints(world.path.waypoints, world.path.bound)
                if world.path is not None else None)
        regions = Regions.of_danger(world.danger)
        goal = Goal.of(world.goal) if world.goal is not None else None
        return cls(world.map.width, world.map.height, path, regions, Fences.from_world(world),
                   goal)
