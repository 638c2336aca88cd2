"""Path planning: ``path: {plan: {...}, bound: d}`` becomes waypoints that keep out of danger.

The path runs from the herd's start centre to the goal centre and keeps at least a clearance
from every danger region and from the map's edge and, in contact mode, a fence clearance from
every fence (through a fence's gaps, its thickness counted). The default clearance is the bound
plus the herd's clearance, 1.5 times its expected radius
(:func:`herdphys.model.spread.herd_clearance`): a herd whose centre stays within ``d`` of the
path, and whose cows stray no farther than that from its centre, keeps every cow out of danger
and on the map (the edge is drawn, not a wall: nothing else keeps a cow on it). A start or
goal within a clearance leaves its band the shortest way, and the clearance is kept from there
on (:func:`herdphys.planning.obstacles.route`).

Steps: inflate the obstacles and take the free space (:mod:`.obstacles`), find a path in it
(:mod:`.visibility`, the default, or :mod:`.sampling`'s RRT*), round its corners
(:mod:`.smoothing`), round the waypoints to the millimetre and measure the clearance they
keep. When no path exists, bisection finds the largest clearance that would have worked.

The loader (:mod:`herdphys.io.loading`) calls :func:`plan_path` once, right after validation, and
writes the waypoints and a record of how they were made (``path.planned``) into the world, so a
run folder's ``world.yaml`` shows the path and reruns without planning. No matplotlib here.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import shapely

from herdphys.model.spread import expected_herd_radius, herd_clearance
from herdphys.planning import obstacles as obs
from herdphys.planning.sampling import PlannerMissing
from herdphys.planning.smoothing import rounded, tightest_turn
from herdphys.planning.visibility import shortest_path
from herdphys.schema.renames import old_names
from herdphys.schema.world import PathSpec, PlannedSpec, PlanSpec, World

RRT_ITERATIONS = 5000
"""Default RRT* iterations: on the shipped maps its paths are then within a few per cent of
the visibility graph's shortest path (docs/planning.md)."""

__all__ = ["NoPath", "PathPlan", "PlannerMissing", "herd_start_centre", "plan_path",
           "planned_world", "resolved_path_plan"]

__getattr__ = old_names(__name__, {"PlanResult": "PathPlan",
                                   "resolved_plan": "resolved_path_plan"}, globals())


class NoPath(Exception):
    """No path keeps the clearance; ``str()`` is the one-line reason."""


@dataclass(frozen=True)
class PathPlan:
    """A planned path and how it was made."""

    waypoints: list[tuple[float, float]]
    plan: PlanSpec
    herd_radius: float
    clearance: float | None
    """Measured least distance to a danger region (None without regions)."""
    fence_clearance: float | None
    edge_clearance: float
    """Measured least distance to the map's edge."""
    length: float
    tightest_turn: float | None
    seconds: float

    @property
    def record(self) -> PlannedSpec:
        return PlannedSpec(plan=self.plan, herd_radius=_mm(self.herd_radius),
                           clearance=None if self.clearance is None else _mm(self.clearance),
                           fence_clearance=(None if self.fence_clearance is None
                                            else _mm(self.fence_clearance)),
                           edge_clearance=_mm(self.edge_clearance),
                           length=_mm(self.length),
                           tightest_turn=(None if self.tightest_turn is None
                                          else _mm(self.tightest_turn)))


def herd_start_centre(world: World) -> tuple[float, float]:
    herd = world.herd
    if herd.start is not None:
        return (float(herd.start.center[0]), float(herd.start.center[1]))
    points = herd.positions or []
    return (sum(p[0] for p in points) / len(points), sum(p[1] for p in points) / len(points))


def resolved_path_plan(world: World) -> tuple[PlanSpec, float]:
    """The world's plan with every default filled in, and the herd radius behind them."""
    assert world.path is not None and world.path.plan is not None
    spec = world.path.plan
    radius = expected_herd_radius(world)
    clearance = (spec.clearance if spec.clearance is not None
                 else world.path.bound + herd_clearance(world))
    return spec.model_copy(update={
        "clearance": _mm(clearance),
        "fence_clearance": _mm(spec.fence_clearance if spec.fence_clearance is not None
                               else clearance),
        "turn_radius": spec.turn_radius if spec.turn_radius is not None else world.path.bound,
        "iterations": (spec.iterations or RRT_ITERATIONS) if spec.samples else None,
    }), radius


def plan_path(world: World) -> PathPlan:
    """Plan the world's path; raises :class:`NoPath` or :class:`PlannerMissing`."""
    began = time.perf_counter()
    if world.goal is None:
        raise NoPath("needs a goal section: the planned path ends at the goal centre")
    spec, radius = resolved_path_plan(world)
    assert spec.clearance is not None and spec.fence_clearance is not None
    assert spec.turn_radius is not None
    start = herd_start_centre(world)
    goal = (float(world.goal.center[0]), float(world.goal.center[1]))
    if math.dist(start, goal) < 1e-3:
        raise NoPath("the herd starts at the goal centre; there is no path to plan")
    field = obs.Obstacles.from_world(world)
    clearance, fence_clearance = spec.clearance, spec.fence_clearance
    route = obs.route(field, start, goal, clearance, fence_clearance)
    if route is None:
        raise NoPath(_no_path_message(field, start, goal, clearance, fence_clearance))
    piece = route.piece
    inner_start, inner_goal = route.start, route.goal

    if spec.samples:
        from herdphys.planning.sampling import rrt_star_path

        assert spec.iterations is not None
        raw = rrt_star_path(piece, inner_start, inner_goal, spec.iterations, world.seed)
        if raw is None:
            raise NoPath(f"rrt_star found no path in {spec.iterations} iterations, though one "
                         "exists; raise path.plan.iterations or use method visibility")
    else:
        raw = shortest_path(piece, inner_start, inner_goal)
        if raw is None:     # the free space is connected, so this is a degenerate geometry
            raise NoPath("the visibility graph found no path though start and goal are "
                         "connected; try method rrt_star")

    shapely.prepare(piece)

    def clear(points: list[tuple[float, float]]) -> bool:
        return bool(piece.covers(obs.LineString(points)))

    smooth = rounded(raw, spec.turn_radius, clear)
    inner = _distinct([(_mm(x), _mm(y)) for x, y in smooth])
    inner[0], inner[-1] = ((_mm(inner_start[0]), _mm(inner_start[1])),
                           (_mm(inner_goal[0]), _mm(inner_goal[1])))
    # The legs out of the bands the ends lie in, if they do; the clearance is measured (and
    # kept) from where the path leaves them.
    waypoints = _distinct([(_mm(start[0]), _mm(start[1])), *inner,
                           (_mm(goal[0]), _mm(goal[1]))])
    kept = inner if len(inner) >= 2 else waypoints
    danger, fence = obs.measured_clearance(field, kept)
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(waypoints))
    return PathPlan(
        waypoints=waypoints, plan=spec, herd_radius=radius,
        clearance=danger if math.isfinite(danger) else None,
        fence_clearance=fence, edge_clearance=obs.edge_clearance(field, kept),
        length=length, tightest_turn=tightest_turn(waypoints),
        seconds=time.perf_counter() - began)


def planned_world(world: World, result: PathPlan) -> World:
    """The world with its path's waypoints filled in and the plan recorded."""
    assert world.path is not None
    path = PathSpec(waypoints=result.waypoints, bound=world.path.bound, planned=result.record)
    return world.model_copy(update={"path": path})


def _no_path_message(field: obs.Obstacles, start: tuple[float, float],
                     goal: tuple[float, float], clearance: float, fence_clearance: float) -> str:
    """Why there is no path, and the largest clearance that would have worked.

    The danger clearance is always in play (the map's edge keeps it, regions or not). With
    one number in play (no fences, or the fence clearance equal to the danger clearance, as by
    default) that number is searched. With two different ones, the one that blocks is searched
    with the other kept; if both block, both shrink together. A start or goal within a
    clearance is no reason: the path leaves the band it lies in (:func:`obs.route`)."""
    ends = f"from the herd start {_xy(start)} to the goal {_xy(goal)}"
    kept = [f"{clearance:g} m from {'danger and ' if field.regions else ''}{obs.EDGE}"]
    if field.fences:
        kept.append(f"{fence_clearance:g} m from fences")
    keeps = f"keeps {' and '.join(kept)}"
    if not obs.connected(field, start, goal, 0.0, 0.0):
        for name, point in (("herd start", start), ("goal", goal)):
            what = field.blocking(point, 0.0, 0.0)
            if what is not None:
                where = f"on or beyond {what}" if what == obs.EDGE else f"inside {what}"
                return f"no path {ends}: the {name} is {where}"
        return f"no path {ends} even touching the obstacles: fences or regions close it off"
    if not field.fences or fence_clearance == clearance:
        scale = obs.largest_workable(field, start, goal, clearance, fence_clearance)
        assert scale is not None
        workable = _floor(scale * clearance)
        return (f"no path {ends} {keeps}; the largest clearance that works is "
                f"{workable:g} m (set path.plan.clearance: {workable:g})")
    fences_only = obs.connected(field, start, goal, clearance, 0.0)
    danger_only = obs.connected(field, start, goal, 0.0, fence_clearance)
    scale = obs.largest_workable(field, start, goal, clearance, fence_clearance,
                                 scale_danger=not fences_only, scale_fences=not danger_only)
    assert scale is not None
    danger = clearance if fences_only else _floor(scale * clearance)
    fence = fence_clearance if danger_only else _floor(scale * fence_clearance)
    changes = []
    if not fences_only:
        changes.append(f"path.plan.clearance: {danger:g}")
    if not danger_only:
        changes.append(f"path.plan.fence_clearance: {fence:g}")
    return (f"no path {ends} {keeps}; it works with clearance {danger:g} m and fence "
            f"clearance {fence:g} m (set {' and '.join(changes)})")


def _floor(x: float) -> float:
    """Rounded down to 0.1 m: a clearance that still works."""
    return math.floor(x * 10.0 + 1e-9) / 10.0


def _distinct(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = [points[0]]
    for p in points[1:]:
        if p != out[-1]:
            out.append(p)
    return out


def _mm(x: float) -> float:
    return round(float(x), 3)


def _xy(p: tuple[float, float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"
