"""The world's obstacles as shapely shapes: inflated by a clearance, the free space, and the
clearance a finished path really keeps.

Inflating is shapely's ``buffer`` with round joins, so an inflated corner is an arc about the
corner (the shortest path around it turns along that arc, never sharper than the clearance).
shapely puts an arc's vertices on the true circle, so its chords cut inside it; every buffer
here is enlarged by ``1 / cos(5 degrees)`` (its steps are at most 10 degrees) so that the
chords lie on or outside the circle and a path in the free space really keeps the clearance.
What a path keeps is then measured exactly (:func:`measured_clearance`: circles by their
centre and radius, polygons and fence centre lines by shapely's distance), not from the
inflated polygons.

Fences are obstacles only in contact mode (in paper mode cows pass through them); a fence is
its centre line widened by half its thickness, so the thickness counts.

The map's edge keeps the danger clearance too: the free space is the map's rectangle shrunk by
the clearance, minus the inflated obstacles. The edge is drawn, not a wall, so a herd led
beside it walks off the map as readily as into a region; the danger clearance is the room a
herd within its bounds needs either side of the path, whatever lies beyond. A start or goal
within the clearance of the edge is then outside the free space, as one within the clearance
of a region is, and the planner answers with the largest clearance that works (the shrunk
rectangle grows back as the clearance shrinks, so bisection still finds the edge of
feasibility).

A start or goal within a clearance, but on the open map (not inside a region, a fence or
beyond the edge), is allowed: a yard in a corner, a gate, a herd grazing by the border. The
path leaves the band the shortest way, a straight leg to the nearest point of the free space
that crosses no obstacle (:func:`route`), and keeps the clearance from there on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import shapely
import shapely.ops
from shapely.geometry import LineString, Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from herdphys.schema.world import World

CIRCLE_SEGS = 9
"""Chords per quarter circle of an inflated circle: 36 equal steps of 10 degrees, so a path
wrapping it turns 10 degrees at each vertex."""

BUFFER_SEGS = 14
"""shapely's ``quad_segs`` for inflated polygons and fences. GEOS splits a corner's arc into
``round(angle / quantum)`` equal steps (quantum ``90 / quad_segs`` degrees), so a step can be
1.5 quanta; 14 keeps every step under 10 degrees (at most 9.6)."""

MAX_STEP = math.radians(10.0)
_CHORD = 1.0 / math.cos(MAX_STEP / 2.0)
"""Radius factor that puts the chords of arcs with steps up to :data:`MAX_STEP` on or outside
the true circle."""

EDGE = "the map's edge"
"""What :meth:`Obstacles.blocking` names when the map's edge is what a point is too near."""

MARGIN = 0.01
"""Metres added to every clearance while planning, so that rounding the waypoints to the
millimetre and floating-point error never leave a path short of the clearance asked for."""


@dataclass(frozen=True)
class Region:
    """A danger region: a circle (centre, radius) or a polygon."""

    name: str
    shape: BaseGeometry
    center: tuple[float, float] | None = None
    radius: float = 0.0

    def inflated(self, clearance: float) -> BaseGeometry:
        if self.center is not None:
            disc = Point(self.center).buffer(self.radius + clearance, quad_segs=CIRCLE_SEGS)
            return shapely.affinity.scale(disc, _CHORD, _CHORD, origin=self.center)
        return self.shape.buffer(clearance * _CHORD, quad_segs=BUFFER_SEGS)

    def distance(self, geometry: BaseGeometry) -> float:
        if self.center is not None:
            return max(0.0, float(shapely.distance(Point(self.center), geometry)) - self.radius)
        return float(shapely.distance(self.shape, geometry))


@dataclass(frozen=True)
class Fence:
    """A fence's centre line and half its thickness."""

    line: LineString
    half_thickness: float

    def inflated(self, clearance: float) -> BaseGeometry:
        return self.line.buffer((self.half_thickness + clearance) * _CHORD,
                                quad_segs=BUFFER_SEGS)

    def distance(self, geometry: BaseGeometry) -> float:
        return max(0.0, float(shapely.distance(self.line, geometry)) - self.half_thickness)


@dataclass(frozen=True)
class Obstacles:
    """What a path must keep clear of, and the map it must stay on."""

    regions: tuple[Region, ...]
    fences: tuple[Fence, ...]
    area: Polygon

    @classmethod
    def from_world(cls, world: World) -> Obstacles:
        regions = []
        for d in world.danger:
            if d.circle is not None:
                centre = (float(d.circle.center[0]), float(d.circle.center[1]))
                regions.append(Region(d.name, Point(centre).buffer(d.circle.radius), centre,
                                      float(d.circle.radius)))
            else:
                assert d.polygon is not None
                regions.append(Region(d.name, Polygon(d.polygon)))
        fences = []
        if world.enforces_fences:
            fences = [Fence(LineString(f.points), f.thickness / 2.0) for f in world.fences]
        return cls(tuple(regions), tuple(fences), box(0.0, 0.0, world.map.width,
                                                      world.map.height))

    def inflated(self, clearance: float, fence_clearance: float) -> BaseGeometry:
        """Every obstacle grown by its clearance (plus :data:`MARGIN`), as one shape."""
        parts = [r.inflated(clearance + MARGIN) for r in self.regions]
        parts += [f.inflated(fence_clearance + MARGIN) for f in self.fences]
        return shapely.unary_union(parts) if parts else Polygon()

    def inside(self, clearance: float) -> Polygon:
        """The map shrunk by ``clearance`` (plus :data:`MARGIN`): where a path keeps that much
        from the edge (empty when the map is narrower than twice that)."""
        x0, y0, x1, y1 = self.area.bounds
        room = clearance + MARGIN
        if x1 - x0 <= 2.0 * room or y1 - y0 <= 2.0 * room:
            return Polygon()
        return box(x0 + room, y0 + room, x1 - room, y1 - room)

    def free_space(self, clearance: float, fence_clearance: float) -> BaseGeometry:
        """The part of the map a path keeping these clearances may use: ``clearance`` from
        danger regions and the map's edge, ``fence_clearance`` from fences."""
        return self.inside(clearance).difference(self.inflated(clearance, fence_clearance))

    def blocking(self, point: Sequence[float], clearance: float, fence_clearance: float
                 ) -> str | None:
        """What keeps ``point`` out of the free space: a region's name, "a fence",
        :data:`EDGE`, or None."""
        near = self.closer_than(point, clearance, fence_clearance)
        return None if near is None else near[0]

    def closer_than(self, point: Sequence[float], clearance: float, fence_clearance: float
                    ) -> tuple[str, float] | None:
        """The first obstacle whose clearance holds ``point`` ("danger region 'D1'", "a fence"
        or :data:`EDGE`) and the point's distance from it; None if the point is free."""
        p = Point(point)
        if not self.inside(clearance).contains(p):
            return EDGE, float(self.area.exterior.distance(p)) if self.area.contains(p) else 0.0
        for r in self.regions:
            if r.inflated(clearance + MARGIN).contains(p):
                return f"danger region '{r.name}'", r.distance(p)
        for f in self.fences:
            if f.inflated(fence_clearance + MARGIN).contains(p):
                return "a fence", f.distance(p)
        return None


@dataclass(frozen=True)
class Route:
    """Where a path keeping the clearances can run: the piece of the free space, and the points
    at which the start and the goal join it (themselves, when they lie in it)."""

    piece: Polygon
    start: tuple[float, float]
    goal: tuple[float, float]

    given_start: tuple[float, float]
    given_goal: tuple[float, float]

    @property
    def leaves_a_band(self) -> bool:
        """Whether the start or the goal lies within a clearance (the path joins the piece by
        a leg of its own there)."""
        return self.start != self.given_start or self.goal != self.given_goal


ENTRY_DEPTH = 2.0 * MARGIN
"""Metres a leg out of a clearance band goes past the band's boundary, so that the point where
it joins the free space is inside it, not on its rounded outline."""


def route(obstacles: Obstacles, start: Sequence[float], goal: Sequence[float],
          clearance: float, fence_clearance: float) -> Route | None:
    """The piece of the free space a path from ``start`` to ``goal`` uses, and where each end
    joins it; None when there is no such path.

    An end inside the free space joins it where it is. An end within a clearance (the edge's
    band, a region's or a fence's) but on the open map leaves the band the shortest way: a
    straight leg to the nearest point of a piece of the free space, crossing no obstacle
    itself. The pieces are tried nearest the start first; the first that both ends can join
    is the route."""
    s = (float(start[0]), float(start[1]))
    g = (float(goal[0]), float(goal[1]))
    free = obstacles.free_space(clearance, fence_clearance)
    parts = [p for p in getattr(free, "geoms", [free])
             if isinstance(p, Polygon) and not p.is_empty]
    if not parts:
        return None
    s_free = any(p.covers(Point(s)) for p in parts)
    g_free = any(p.covers(Point(g)) for p in parts)
    open_map: BaseGeometry | None = None
    if not (s_free and g_free):
        open_map = obstacles.free_space(0.0, 0.0)
        shapely.prepare(open_map)
    for piece in sorted(parts, key=lambda p: float(p.distance(Point(s)))):
        s_in = _way_in(piece, s, s_free, open_map)
        if s_in is None:
            continue
        g_in = _way_in(piece, g, g_free, open_map)
        if g_in is not None:
            return Route(piece, s_in, g_in, s, g)
    return None


def _way_in(piece: Polygon, point: tuple[float, float], free: bool,
            open_map: BaseGeometry | None) -> tuple[float, float] | None:
    """``point`` if the piece holds it; else, for a point in no piece of the free space
    (``free`` false), the end of the shortest straight leg from it into the piece (ending
    :data:`ENTRY_DEPTH` inside it) that crosses no obstacle; else None."""
    p = Point(point)
    if piece.covers(p):
        return point
    if free or open_map is None or not open_map.covers(p):
        return None     # in another piece; or inside an obstacle, off the map: no way out
    near = shapely.ops.nearest_points(piece, p)[0]
    dx, dy = near.x - point[0], near.y - point[1]
    length = math.hypot(dx, dy)
    if length == 0.0:
        return None
    depth = 1.0 + ENTRY_DEPTH / length
    entry = (point[0] + dx * depth, point[1] + dy * depth)
    if not piece.covers(Point(entry)):
        # The nearest point is a corner of the piece (a pocket's tip between two grown
        # obstacles), so the leg carried on past it misses the piece: end the leg instead at
        # the nearest point of the piece shrunk by the entry depth, which lies inside it.
        inner = piece.buffer(-ENTRY_DEPTH)
        if inner.is_empty:
            return None
        near = shapely.ops.nearest_points(inner, p)[0]
        entry = (float(near.x), float(near.y))
    if not open_map.covers(LineString([point, entry])):
        return None
    return entry


def component_with(free: BaseGeometry, point: Sequence[float]) -> Polygon | None:
    """The connected piece of the free space that holds ``point`` (None if it is outside)."""
    p = Point(point)
    for part in getattr(free, "geoms", [free]):
        if isinstance(part, Polygon) and not part.is_empty and part.covers(p):
            return part
    return None


def connected(obstacles: Obstacles, start: Sequence[float], goal: Sequence[float],
              clearance: float, fence_clearance: float) -> bool:
    """Whether a path from start to goal keeps these clearances once it has left the bands its
    ends lie in (:func:`route`)."""
    return route(obstacles, start, goal, clearance, fence_clearance) is not None


def largest_workable(obstacles: Obstacles, start: Sequence[float], goal: Sequence[float],
                     clearance: float, fence_clearance: float, scale_danger: bool = True,
                     scale_fences: bool = True, tolerance: float = 0.01) -> float | None:
    """The largest fraction ``s`` of the clearances (each scaled only if asked, else kept as
    given) for which a path exists, by bisection; None if there is none even at ``s = 0``.
    Feasibility only shrinks as a clearance grows, so bisection finds the edge."""

    def works(s: float) -> bool:
        return connected(obstacles, start, goal, s * clearance if scale_danger else clearance,
                         s * fence_clearance if scale_fences else fence_clearance)

    if not works(0.0):
        return None
    lo, hi = 0.0, 1.0
    top = max(clearance if scale_danger else 0.0, fence_clearance if scale_fences else 0.0,
              tolerance)
    while (hi - lo) * top > tolerance:
        mid = 0.5 * (lo + hi)
        if works(mid):
            lo = mid
        else:
            hi = mid
    return lo


def measured_clearance(obstacles: Obstacles, points: Sequence[Sequence[float]]
                       ) -> tuple[float, float | None]:
    """The least distance from the polyline to a danger region (inf without regions) and to a
    fence's side (None without fences), measured on the regions themselves."""
    line = LineString(points)
    danger = min((r.distance(line) for r in obstacles.regions), default=math.inf)
    fence = min((f.distance(line) for f in obstacles.fences), default=None)
    return danger, fence


def edge_clearance(obstacles: Obstacles, points: Sequence[Sequence[float]]) -> float:
    """The least distance from the polyline to the map's edge; 0 where it leaves the map."""
    line = LineString(points)
    if not obstacles.area.covers(line):
        return 0.0
    return float(obstacles.area.exterior.distance(line))
