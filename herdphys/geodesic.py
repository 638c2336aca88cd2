"""The goal's distance measured around the danger regions: Method 3's ``geodesic`` attraction.

The paper's conical attraction ``U_att = k_goal |p - g|`` pulls the herd straight at the goal.
Where two regions stand close together across that line, their repulsions add up to a wall
with a hollow in front of it, a local minimum of ``U_tot`` in which the herd stops for good
(on generated maps, one in ten; docs/maps.md). The geodesic attraction is the same cone with the
distance measured the way the herd can walk: ``U_att = k_goal L(p)``, ``L`` the length of the
shortest way from ``p`` to the goal that keeps out of every region's **balance disc** (the
disc about its centre where its repulsion outweighs the goal's pull, which the herd centre
cannot enter anyway). ``L`` has no local minimum, and where the goal is in plain view it is
``|p - g|``: the attraction is then exactly the conical one.

How ``L`` is found: each balance disc is replaced by the regular :data:`SIDES`-gon whose sides
touch it (its corners lie a factor ``1 / cos(pi / SIDES)`` out), corners inside another disc are
dropped, and the corners that see each other (no disc crosses the segment between them) form a
visibility graph whose shortest distances to the goal networkx's Dijkstra gives once. At a
point ``p``, ``L(p) = min(|p - v| + L(v))`` over the corners ``v`` in view of ``p`` (or ``|p - g|``
if the goal is in view), one compiled loop; the pull points at that corner, the **carrot**. A
point inside a disc (the herd centre can be pushed a few metres in) is first moved radially
out to the polygon. A disc that holds the goal is left out (the herd must be let in to reach
it), and so is a disc that holds the herd's start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from herdphys.kernels import njit

SIDES = 36
"""Sides of the polygon that stands for a balance disc (10 degrees each)."""
_OUT = 1.0 / math.cos(math.pi / SIDES)
_GRAZE = 1.0 - 1e-9
"""Segments that only touch a disc (a polygon's own sides) do not count as crossing it."""


@njit(cache=True)
def _blocked(ax: float, ay: float, bx: float, by: float, centers: np.ndarray,
             radii: np.ndarray) -> bool:
    """Whether the segment a-b passes through any disc."""
    dx = bx - ax
    dy = by - ay
    length2 = dx * dx + dy * dy
    for k in range(centers.shape[0]):
        cx = centers[k, 0]
        cy = centers[k, 1]
        u = ((cx - ax) * dx + (cy - ay) * dy) / length2 if length2 > 0.0 else 0.0
        u = min(max(u, 0.0), 1.0)
        px = ax + u * dx - cx
        py = ay + u * dy - cy
        r = radii[k] * _GRAZE
        if px * px + py * py < r * r:
            return True
    return False


@njit(cache=True)
def carrot(x: float, y: float, gx: float, gy: float, centers: np.ndarray, radii: np.ndarray,
           verts: np.ndarray, to_goal: np.ndarray) -> tuple[float, float, float]:
    """(cx, cy, rest): the point the shortest way from (x, y) to the goal heads for first, and
    the length of the way on from there (0 when the carrot is the goal)."""
    for _ in range(4):                       # out of the discs it is in (overlaps: a few times)
        moved = False
        for k in range(centers.shape[0]):
            ox = x - centers[k, 0]
            oy = y - centers[k, 1]
            d = math.sqrt(ox * ox + oy * oy)
            if d < radii[k]:
                out = radii[k] * _OUT * (1.0 + 1e-6)
                if d > 0.0:
                    x = centers[k, 0] + ox / d * out
                    y = centers[k, 1] + oy / d * out
                else:
                    x = centers[k, 0] + out
                moved = True
        if not moved:
            break
    if not _blocked(x, y, gx, gy, centers, radii):
        return gx, gy, 0.0
    best = np.inf
    bx = gx
    by = gy
    for v in range(verts.shape[0]):
        rest = to_goal[v]
        if not math.isfinite(rest):
            continue
        vx = verts[v, 0]
        vy = verts[v, 1]
        d = math.sqrt((vx - x) * (vx - x) + (vy - y) * (vy - y))
        if d + rest >= best or _blocked(x, y, vx, vy, centers, radii):
            continue
        best = d + rest
        bx = vx
        by = vy
    if not math.isfinite(best):
        return gx, gy, 0.0                   # boxed in: the plain conical pull
    return bx, by, best - math.sqrt((bx - x) * (bx - x) + (by - y) * (by - y))


@njit(cache=True)
def _visible_pairs(verts: np.ndarray, centers: np.ndarray, radii: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    n = verts.shape[0]
    a = []
    b = []
    for i in range(n):
        for j in range(i + 1, n):
            if not _blocked(verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1], centers,
                            radii):
                a.append(i)
                b.append(j)
    return np.array(a, dtype=np.int64), np.array(b, dtype=np.int64)


@dataclass(frozen=True)
class GeodesicGoal:
    """The goal and the discs the way to it goes round, with the graph's distances."""

    goal: tuple[float, float]
    centers: np.ndarray
    """(k, 2) the discs' centres."""
    radii: np.ndarray
    """(k,) their radii (m)."""
    verts: np.ndarray
    """(v, 2) the polygons' corners that lie in no disc."""
    to_goal: np.ndarray
    """(v,) the shortest way from each corner to the goal (m; inf if none)."""

    @classmethod
    def build(cls, goal: tuple[float, float], centers: np.ndarray, radii: np.ndarray,
              keep_out: tuple[tuple[float, float], ...] = ()) -> GeodesicGoal:
        """The discs (centres, radii) round which the way to ``goal`` goes; a disc holding the
        goal or a point of ``keep_out`` (the herd's start) is left out."""
        import networkx as nx

        centers = np.ascontiguousarray(centers, dtype=np.float64).reshape(-1, 2)
        radii = np.ascontiguousarray(radii, dtype=np.float64).reshape(-1)
        keep = np.ones(len(radii), dtype=bool)
        for point in (goal, *keep_out):
            keep &= np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1]) >= radii
        centers, radii = centers[keep], radii[keep]
        angles = 2.0 * math.pi * np.arange(SIDES) / SIDES
        corners = [centers[k] + radii[k] * _OUT * np.stack([np.cos(angles), np.sin(angles)], 1)
                   for k in range(len(radii))]
        verts = np.concatenate(corners) if corners else np.zeros((0, 2))
        if len(verts):
            inside = (np.hypot(verts[:, None, 0] - centers[None, :, 0],
                               verts[:, None, 1] - centers[None, :, 1])
                      < radii[None, :] * _GRAZE).any(axis=1)
            verts = np.ascontiguousarray(verts[~inside])
        to_goal = np.full(len(verts), np.inf)
        if len(verts):
            graph: nx.Graph[int] = nx.Graph()
            a, b = _visible_pairs(verts, centers, radii)
            lengths = np.hypot(*(verts[a] - verts[b]).T)
            graph.add_weighted_edges_from(zip(a.tolist(), b.tolist(), lengths.tolist(),
                                              strict=True))
            g = len(verts)
            for v in range(len(verts)):
                if not _blocked(verts[v, 0], verts[v, 1], goal[0], goal[1], centers, radii):
                    graph.add_edge(v, g, weight=float(math.dist(verts[v], goal)))
            if graph.has_node(g):
                for v, dist in nx.single_source_dijkstra_path_length(graph, g).items():
                    if v != g:
                        to_goal[v] = dist
        return cls(goal, centers, radii, verts, to_goal)

    def distance(self, x: float, y: float) -> float:
        """``L(p)``: the shortest way from (x, y) to the goal round the discs (m)."""
        cx, cy, rest = carrot(float(x), float(y), self.goal[0], self.goal[1], self.centers,
                              self.radii, self.verts, self.to_goal)
        return math.hypot(cx - x, cy - y) + rest
