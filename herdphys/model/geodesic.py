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

**Fences.** Where fences hold (contact mode; :func:`herdphys.model.split.holding_fences`), ``L``
goes
round them too: a fence segment is an occluder, and about every fence corner and end stands a
ring of :data:`FENCE_SIDES` graph nodes, radius ``r`` (over ``cos(pi / FENCE_SIDES)``, so the
ring's sides keep ``r`` from the corner). ``r`` is the clearance, by default the field's (1.5
times the herd's expected radius, the room it keeps from a region's edge), but no more than
:data:`PASSAGE_SHARE` of the way from that corner to the nearest other fence (one that neither
touches nor crosses a segment of the corner's own), so a lane
narrower than the herd still has nodes down its middle. Nodes nearer a fence than their ``r``,
in a disc, or off the map are dropped (a fence that runs to the map's edge is not walked
round outside it). A leg of the way (between two nodes, or from ``p`` or a node to the goal)
is blocked if it crosses a fence segment or comes nearer one than the smaller clearance of its
two ends; a node's is its ring's ``r``, that of ``p``, the goal or a disc corner is the
clearance or its own distance to the nearest fence if that is less (a herd pressed against a
fence still sees the way along it). In paper mode, or without fences, nothing of this applies
and ``L`` is the one round the discs alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from herdphys.model.kernels import njit
from herdphys.model.mapgeometry import point_segment2, segments_cross

SIDES = 36
"""Sides of the polygon that stands for a balance disc (10 degrees each)."""
_OUT = 1.0 / math.cos(math.pi / SIDES)
FENCE_SIDES = 16
"""Corners of the ring about each fence corner or end the way goes round it by."""
PASSAGE_SHARE = 0.45
"""A fence corner's ring is no wider than this share of the way to the nearest other fence
(the passage past it stays open down its middle). Fences that touch or cross one of the
corner's own segments are not other fences: no passage runs between them."""
_TOUCH = 1e-6
"""Fence segments nearer each other than this (m) are joined."""
_GRAZE = 1.0 - 1e-9
"""Segments that only touch a disc (a polygon's own sides) do not count as crossing it."""


@njit(cache=True)
def _blocked(ax: float, ay: float, bx: float, by: float, centers: np.ndarray,
             radii: np.ndarray) -> bool:
    """Whether the segment a-b passes through any disc."""
    for k in range(centers.shape[0]):
        r = radii[k] * _GRAZE
        if point_segment2(centers[k, 0], centers[k, 1], ax, ay, bx, by) < r * r:
            return True
    return False


@njit(cache=True)
def _near_fence(ax: float, ay: float, bx: float, by: float, fences: np.ndarray,
                clear: float) -> bool:
    """Whether the segment a-b crosses a fence segment or comes nearer one than ``clear``."""
    r2 = (clear * _GRAZE) * (clear * _GRAZE)
    for k in range(fences.shape[0]):
        f0x = fences[k, 0]
        f0y = fences[k, 1]
        f1x = fences[k, 2]
        f1y = fences[k, 3]
        if segments_cross(ax, ay, bx, by, f0x, f0y, f1x, f1y):
            return True
        if r2 > 0.0 and (point_segment2(ax, ay, f0x, f0y, f1x, f1y) < r2
                         or point_segment2(bx, by, f0x, f0y, f1x, f1y) < r2
                         or point_segment2(f0x, f0y, ax, ay, bx, by) < r2
                         or point_segment2(f1x, f1y, ax, ay, bx, by) < r2):
            return True
    return False


@njit(cache=True)
def _fence_gap(x: float, y: float, fences: np.ndarray, clear: float) -> float:
    """``min(clear, distance from (x, y) to the nearest fence)``."""
    best = clear * clear
    for k in range(fences.shape[0]):
        best = min(best, point_segment2(x, y, fences[k, 0], fences[k, 1], fences[k, 2],
                                         fences[k, 3]))
    return math.sqrt(best)


@njit(cache=True)
def carrot(x: float, y: float, gx: float, gy: float, centers: np.ndarray, radii: np.ndarray,
           verts: np.ndarray, to_goal: np.ndarray, fences: np.ndarray, clear: float,
           goal_clear: float, vert_clear: np.ndarray) -> tuple[float, float, float]:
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
    fenced = fences.shape[0] > 0
    own = _fence_gap(x, y, fences, clear) if fenced else 0.0
    if not _blocked(x, y, gx, gy, centers, radii) and not (
            fenced and _near_fence(x, y, gx, gy, fences, min(own, goal_clear))):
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
        if fenced and _near_fence(x, y, vx, vy, fences, min(own, vert_clear[v])):
            continue
        best = d + rest
        bx = vx
        by = vy
    if not math.isfinite(best):
        return gx, gy, 0.0                   # boxed in: the plain conical pull
    return bx, by, best - math.sqrt((bx - x) * (bx - x) + (by - y) * (by - y))


@njit(cache=True)
def _visible_pairs(verts: np.ndarray, centers: np.ndarray, radii: np.ndarray,
                   fences: np.ndarray, vert_clear: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    n = verts.shape[0]
    fenced = fences.shape[0] > 0
    a = []
    b = []
    for i in range(n):
        for j in range(i + 1, n):
            if _blocked(verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1], centers, radii):
                continue
            if fenced and _near_fence(verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1],
                                      fences, min(vert_clear[i], vert_clear[j])):
                continue
            a.append(i)
            b.append(j)
    return np.array(a, dtype=np.int64), np.array(b, dtype=np.int64)


def _room(end: np.ndarray, unit: np.ndarray, fences: np.ndarray) -> float:
    """How far (m) from ``end`` the nearest of ``fences`` lies on the side ``unit`` faces."""
    best = math.inf
    for ax, ay, bx, by in fences:
        da = (ax - end[0]) * unit[0] + (ay - end[1]) * unit[1]
        db = (bx - end[0]) * unit[0] + (by - end[1]) * unit[1]
        if da <= 0.0 and db <= 0.0:
            continue
        if da < 0.0:
            t = da / (da - db)
            ax, ay = ax + t * (bx - ax), ay + t * (by - ay)
        elif db < 0.0:
            t = db / (db - da)
            bx, by = bx + t * (ax - bx), by + t * (ay - by)
        best = min(best, point_segment2(end[0], end[1], ax, ay, bx, by))
    return math.sqrt(best)


def _fence_nodes(fences: np.ndarray, clear: float, centers: np.ndarray, radii: np.ndarray,
                 bounds: tuple[float, float, float, float] | None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The nodes the way goes round the fences by, with each one's clearance: about every
    fence corner and end a ring of :data:`FENCE_SIDES` corners, those that keep the corner's
    clearance from every fence, lie in no disc and (with ``bounds``) on the map."""
    if not len(fences) or clear <= 0.0:
        return np.zeros((0, 2)), np.zeros(0)
    ends = np.unique(np.concatenate([fences[:, :2], fences[:, 2:]]), axis=0)
    angles = 2.0 * math.pi * np.arange(FENCE_SIDES) / FENCE_SIDES
    ring = np.stack([np.cos(angles), np.sin(angles)], 1) / math.cos(math.pi / FENCE_SIDES)
    nodes: list[np.ndarray] = []
    gaps: list[np.ndarray] = []
    touch = np.array([[_near_fence(a[0], a[1], a[2], a[3], fences[j:j + 1], _TOUCH)
                       for j in range(len(fences))] for a in fences])
    for end in ends:
        own = [k for k in range(len(fences))
               if point_segment2(end[0], end[1], *fences[k]) <= _TOUCH * _TOUCH]
        others = [k for k in range(len(fences)) if not touch[own, k].any()]
        r = np.array([min(clear, PASSAGE_SHARE * _room(end, unit, fences[others]))
                      for unit in ring * math.cos(math.pi / FENCE_SIDES)])
        corners = end + r[:, None] * ring
        keep = np.array([rc > 0.0 and _fence_gap(cx, cy, fences, rc) >= rc * _GRAZE
                         for (cx, cy), rc in zip(corners, r, strict=True)], dtype=bool)
        if len(radii):
            keep &= (np.hypot(corners[:, None, 0] - centers[None, :, 0],
                              corners[:, None, 1] - centers[None, :, 1])
                     >= radii[None, :] * _GRAZE).all(axis=1)
        if bounds is not None:
            x0, x1, y0, y1 = bounds
            keep &= ((corners[:, 0] >= x0) & (corners[:, 0] <= x1)
                     & (corners[:, 1] >= y0) & (corners[:, 1] <= y1))
        nodes.append(corners[keep])
        gaps.append(r[keep])
    return np.concatenate(nodes), np.concatenate(gaps)


@dataclass(frozen=True)
class GeodesicGoal:
    """The goal and the discs and fences the way to it goes round, with the graph's distances."""

    goal: tuple[float, float]
    centers: np.ndarray
    """(k, 2) the discs' centres."""
    radii: np.ndarray
    """(k,) their radii (m)."""
    verts: np.ndarray
    """(v, 2) the polygons' corners that lie in no disc, then the fence nodes."""
    to_goal: np.ndarray
    """(v,) the shortest way from each corner to the goal (m; inf if none)."""
    fences: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    """(f, 4) the fence segments ``(ax, ay, bx, by)`` the way may not cross."""
    clearance: float = 0.0
    """How far (m) the way keeps from a fence where there is room."""
    goal_clear: float = 0.0
    """The clearance of a leg that ends at the goal: ``min(clearance, its distance to a
    fence)``."""
    vert_clear: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """(v,) the clearance of a leg that ends at each corner."""

    @classmethod
    def build(cls, goal: tuple[float, float], centers: np.ndarray, radii: np.ndarray,
              keep_out: tuple[tuple[float, float], ...] = (),
              fences: np.ndarray | None = None, clearance: float = 0.0,
              bounds: tuple[float, float, float, float] | None = None) -> GeodesicGoal:
        """The discs (centres, radii) round which the way to ``goal`` goes; a disc holding the
        goal or a point of ``keep_out`` (the herd's start) is left out. ``fences`` (f, 4): the
        segments the way goes round too, ``clearance`` (m) off them where there is room;
        ``bounds`` ``(x0, x1, y0, y1)``: the map, which the fence nodes must lie on."""
        import networkx as nx

        centers = np.ascontiguousarray(centers, dtype=np.float64).reshape(-1, 2)
        radii = np.ascontiguousarray(radii, dtype=np.float64).reshape(-1)
        fences = np.ascontiguousarray(fences if fences is not None else np.zeros((0, 4)),
                                      dtype=np.float64).reshape(-1, 4)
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
        vert_clear = np.array([_fence_gap(vx, vy, fences, clearance) for vx, vy in verts])
        nodes, node_clear = _fence_nodes(fences, clearance, centers, radii, bounds)
        if len(nodes):
            verts = np.ascontiguousarray(np.concatenate([verts, nodes]))
            vert_clear = np.concatenate([vert_clear, node_clear])
        vert_clear = np.ascontiguousarray(vert_clear, dtype=np.float64).reshape(-1)
        goal_clear = _fence_gap(goal[0], goal[1], fences, clearance)
        fenced = len(fences) > 0
        to_goal = np.full(len(verts), np.inf)
        if len(verts):
            graph: nx.Graph[int] = nx.Graph()
            a, b = _visible_pairs(verts, centers, radii, fences, vert_clear)
            lengths = np.hypot(*(verts[a] - verts[b]).T)
            graph.add_weighted_edges_from(zip(a.tolist(), b.tolist(), lengths.tolist(),
                                              strict=True))
            g = len(verts)
            for v in range(len(verts)):
                if _blocked(verts[v, 0], verts[v, 1], goal[0], goal[1], centers, radii):
                    continue
                if fenced and _near_fence(verts[v, 0], verts[v, 1], goal[0], goal[1], fences,
                                          min(goal_clear, float(vert_clear[v]))):
                    continue
                graph.add_edge(v, g, weight=float(math.dist(verts[v], goal)))
            if graph.has_node(g):
                for v, dist in nx.single_source_dijkstra_path_length(graph, g).items():
                    if v != g:
                        to_goal[v] = dist
        return cls(goal, centers, radii, verts, to_goal, fences, float(clearance), goal_clear,
                   vert_clear)

    def distance(self, x: float, y: float) -> float:
        """``L(p)``: the shortest way from (x, y) to the goal round the discs and fences (m)."""
        cx, cy, rest = carrot(float(x), float(y), self.goal[0], self.goal[1], self.centers,
                              self.radii, self.verts, self.to_goal, self.fences, self.clearance,
                              self.goal_clear, self.vert_clear)
        return math.hypot(cx - x, cy - y) + rest
