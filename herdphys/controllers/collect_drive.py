"""``collect_drive``: Strömbom et al.'s shepherding heuristic (J. R. Soc. Interface 11:
20140719, 2014), a robot that drives the herd from behind.

Each step, with ``G`` the herd centre (the paper's GCM), ``N`` the herd's size and ``r_a`` the
cows' interaction distance:

* if a robot is within ``3 r_a`` of any cow it stops (``near_speed``, 0 as in the paper), so it
  does not run into the herd it is pushing; it also stops within ``f(N)`` of ``G``, as the
  2026 code's shepherd (``ISLShepherd2020.m``) does (``stop_near_center``; ``false``: only near
  a cow, as the 2014 paper writes);
* else, if some cow is farther than ``f(N) = r_a N^(2/3)`` from ``G`` the herd is too spread,
  and the robot **collects**: it heads for the point ``r_a`` behind the farthest cow, on the
  line from ``G`` through that cow, so the cow is pushed back toward the herd;
* else it **drives**: it heads for the point ``r_a sqrt(N)`` behind the herd, on the line from
  the target through ``G``, so the herd is pushed toward the target;
* it moves at ``speed`` (the paper's ``delta_s = 1.5``, one and a half times a sheep's step)
  along its heading toward that point plus angular noise of relative strength ``e = 0.3``
  (a random unit vector times ``e``, the sum normalised).

The target is the goal's centre, or, on a world with a path (drawn or planned), the path point
``lookahead`` beyond where the herd centre projects onto it, so the herd is driven round the
path's corners waypoint by waypoint instead of straight at the goal.

**Several robots** share the work by sectors. The ``n`` sectors of directions seen from ``G``
are ``360/n`` degrees wide, centred ``k 360/n`` degrees from "behind the herd" (the direction
away from the target); the robots, ranked by their own bearing from ``G``, take the sectors
in the same angular order, and each collects the farthest cow beyond ``f(N)`` in its sector.
A robot whose sector has no stray drives, from its own slot on an arc behind the herd:
the slots lie at distance ``r_a sqrt(N)`` from ``G``, spread evenly over ``flank`` degrees
centred behind the herd, so together the robots close the herd's back like a line of dogs.
With one robot it is exactly the paper's rule. The rigid formation is not used: every robot
is commanded.

**Scale.** ``r_a`` and the sheep's speed are the herd model's own where it has them (a
``r_a`` and a ``delta``, metres per step, as Strömbom's agents); for the Schwager model
``r_a`` is its pair equilibrium distance ``theta2 / theta1`` and the speed half the drive's
top speed. Every length can be given instead.

**The map's edge** (``edge``, on by default; :mod:`herdphys.controllers.herding_edge`): where
the herd centre is within ``2 f(N)`` of a side, the driving points lie behind the herd
opposite the target's pull plus a push off the side, a robot whose push on the herd runs
toward that side goes round the herd instead of at it, and every aim is on the map, where the
simulation keeps the robot. A herd that never comes that near a side is herded to the bit as
without it.

What the paper leaves open or the engine changes: the robot heads straight for a point it is
nearer than one step's travel to (it does not overshoot); in contact mode the drive's
acceleration limit applies to the commanded velocity; collision-aware layers (``gentle``)
adjust these commands as any method's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, Strict

from herdphys.controllers.base import Context, Controller, register
from herdphys.controllers.herding_edge import HerdingEdge
from herdphys.model.geometry import point_at, project_window
from herdphys.model.herd import equilibrium_distance
from herdphys.schema.world import (
    ControllerSpec,
    Fraction,
    Interval,
    NonNegative,
    Positive,
    World,
)

if TYPE_CHECKING:
    from herdphys.model.state import SimState

Auto = Literal["auto"]

COLLECT, DRIVE = 0, 1
"""What a robot is after this step: a stray cow, or the herd (telemetry ``collecting``)."""


class CollectDriveSpec(ControllerSpec):
    method: Literal["collect_drive"] = "collect_drive"
    interaction_distance: Positive | Auto = "auto"
    """``r_a`` (m), the cows' interaction distance every other length scales with; ``auto``:
    the herd model's ``r_a`` if it has one (Strömbom's 2), else the Schwager pair equilibrium
    distance ``theta2 / theta1`` (3.25 m)."""
    speed: Positive | Auto = "auto"
    """The robot's speed (m/s), the paper's ``delta_s``; ``auto``: 1.5 times the sheep's
    ``delta`` per step if the herd model has one (the paper's ratio), else half the drive's
    top speed."""
    spread_limit: Positive | Auto = "auto"
    """``f(N)`` (m): the herd is collected while a cow is farther than this from its centre;
    ``auto``: ``r_a N^(2/3)``."""
    collect_offset: NonNegative | Auto = "auto"
    """How far (m) behind the farthest cow the collecting point lies; ``auto``: ``r_a``."""
    drive_offset: Positive | Auto = "auto"
    """How far (m) behind the herd centre the driving point lies; ``auto``: ``r_a sqrt(N)``."""
    stop_distance: NonNegative | Auto = "auto"
    """Within this distance (m) of any cow the robot slows to ``near_speed``; ``auto``:
    ``3 r_a``, plus the robot's and a cow's radius in contact mode (the paper's agents are
    points)."""
    near_speed: Fraction = 0.0
    """The robot's speed near a cow, as a share of ``speed``: 0, it stops, as in the paper."""
    stop_near_center: bool = True
    """Whether the robot also slows to ``near_speed`` within ``spread_limit`` (``f(N)``) of the
    herd centre, as the authors' own shepherd does (Strömbom, Hoitt and Cloud 2026's
    ``ISLShepherd2020.m``); ``false``: only near a cow, as the 2014 paper's text has it."""
    noise: NonNegative = 0.3
    """``e``: relative strength of the angular noise on the robot's heading."""
    lookahead: Positive | Auto = "auto"
    """On a world with a path: how far along it (m) beyond the herd centre's place the target
    lies; ``auto``: the driving offset plus the path's bound."""
    flank: Annotated[float, Strict(), AfterValidator(Interval(0, 360, False, False))] = 120.0
    """Several robots: the arc (degrees) their driving slots span behind the herd."""
    edge: Annotated[bool, Strict()] = True
    """Whether the robots keep the herd, and themselves, on the map: a band ``2 f(N)`` wide
    along each side turns the driving point, a robot whose push runs toward a side the herd
    is near goes round the herd, and no robot is sent beyond the edge
    (:mod:`herdphys.controllers.herding_edge`); false: Strömbom's rules on an open plane,
    whatever the map."""

    needs_goal: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "collect and drive (Strömbom 2014)"


def interaction_distance(world: World) -> float:
    """The herd's interaction distance ``r_a`` (m): the model's own, or the Schwager pair
    equilibrium distance, or a cow's diameter for a model with neither."""
    model = world.herd.model
    own = getattr(model, "r_a", None)
    if isinstance(own, float | int) and own > 0:
        return float(own)
    if model.theta1 > 0.0 and model.theta2 > 0.0:
        return equilibrium_distance(model.theta1, model.theta2)
    return 2.0 * world.herd.radius


def sheep_speed(world: World) -> float | None:
    """The herd model's own walking speed (m/s), ``delta`` per step, if it has one."""
    delta = getattr(world.herd.model, "delta", None)
    if isinstance(delta, float | int) and delta > 0:
        return float(delta) / world.time.dt
    return None


def robot_speed(world: World, speed: float | str, factor: float) -> float:
    """A speed given, or ``factor`` times the sheep's, or half the drive's top speed."""
    if not isinstance(speed, str):
        return float(speed)
    sheep = sheep_speed(world)
    if sheep is not None:
        return factor * sheep
    return 0.5 * world.robots.drive.max_speed


@dataclass(frozen=True)
class Lengths:
    """The heuristic's lengths for one world (see the module's docs)."""

    r_a: float
    speed: float
    spread_limit: float
    collect_offset: float
    drive_offset: float
    stop_distance: float
    lookahead: float

    @classmethod
    def of(cls, spec: CollectDriveSpec, world: World, count: int | None = None) -> Lengths:
        """The lengths for ``world``'s herd, or for ``count`` of its cows."""
        r_a = (interaction_distance(world) if spec.interaction_distance == "auto"
               else float(spec.interaction_distance))
        n = world.herd.size if count is None else count

        def given(value: float | str, auto: float) -> float:
            return auto if isinstance(value, str) else float(value)

        bodies = world.herd.radius + world.robots.radius if world.has_contacts else 0.0
        drive = given(spec.drive_offset, r_a * math.sqrt(n))
        bound = world.path.bound if world.path is not None else 0.0
        return cls(r_a=r_a, speed=robot_speed(world, spec.speed, 1.5),
                   spread_limit=given(spec.spread_limit, r_a * n ** (2.0 / 3.0)),
                   collect_offset=given(spec.collect_offset, r_a),
                   drive_offset=drive,
                   stop_distance=given(spec.stop_distance, 3.0 * r_a + bodies),
                   lookahead=given(spec.lookahead, drive + bound))


class Target:
    """Where the herd is driven: the goal's centre, or a point ahead on the path."""

    def __init__(self, context: Context, lookahead: float) -> None:
        geometry = context.geometry
        assert geometry.goal is not None, "needs_goal: the world is checked to have one"
        self.goal = (float(geometry.goal.center[0]), float(geometry.goal.center[1]))
        self.path = geometry.path
        self.lookahead = lookahead
        self.s = 0.0

    def reset(self, center: np.ndarray) -> None:
        if self.path is not None:
            _, self.s = project_window(self.path.points, self.path.cum, float(center[0]),
                                       float(center[1]), 0.0, float(self.path.cum[-1]))

    def at(self, center: np.ndarray) -> tuple[float, float]:
        """The target for a herd centred at ``center``: the herd's place on the path only
        moves forward (a herd pushed back does not send the robot back round a corner)."""
        path = self.path
        if path is None:
            return self.goal
        cx, cy = float(center[0]), float(center[1])
        _, s = project_window(path.points, path.cum, cx, cy, self.s, self.s + 2.0 * self.lookahead)
        self.s = max(self.s, s)
        end = float(path.cum[-1])
        if self.s + self.lookahead >= end:
            return self.goal
        return point_at(path.points, path.cum, self.s + self.lookahead)


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles into [-pi, pi)."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def unit(dx: float, dy: float) -> tuple[float, float]:
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        return 0.0, 0.0
    return dx / norm, dy / norm


class CollectDrive(Controller):
    """See the module's docs. Telemetry: how many robots collect, and how many are stopped
    near a cow or the herd centre, this step."""

    telemetry_names: tuple[str, ...] = ("collecting", "stopped")

    def __init__(self, spec: CollectDriveSpec, context: Context) -> None:
        super().__init__(spec, context)
        self.lengths = Lengths.of(spec, context.world)
        self.target = Target(context, self.lengths.lookahead)
        self.noise = float(spec.noise)
        self.near_speed = float(spec.near_speed) * self.lengths.speed
        self.stop_near_center = bool(spec.stop_near_center)
        self.rng = context.rng
        n = context.world.robots.size
        self.n = n
        # Driving slots: angles from "behind the herd", spread over the flank.
        spread = math.radians(float(spec.flank))
        self.slot_angles = (np.zeros(1) if n == 1
                            else np.linspace(-0.5 * spread, 0.5 * spread, n))
        self.modes = np.full(n, DRIVE, dtype=np.int64)
        self.aims = np.zeros((n, 2))
        """Each robot's point this step (for tests and drawings)."""
        self.strays = np.zeros((n, 2))
        """The cow each collecting robot is after this step (a driving robot's row is stale)."""
        goal = context.geometry.goal
        self.edge = (HerdingEdge(context.world, self.target.goal) if spec.edge and goal
                     is not None else None)
        self.keeps_robots_on_map = self.edge is not None
        self.push = (0.0, 0.0)
        """The band's push on the herd centre this step ((0, 0) away from every side)."""
        self.center = (0.0, 0.0)

    def reset(self, state: SimState) -> None:
        self.target.reset(state.herd_center)

    # --- the decision: where each robot goes -------------------------------------------
    def aim(self, state: SimState) -> None:
        """Set ``modes`` and ``aims`` for every robot from the state."""
        self.aim_at(state.cows, state.herd_center, state.robots)

    def aim_at(self, cows: np.ndarray, center: np.ndarray, robots: np.ndarray) -> None:
        """Set ``modes`` and ``aims`` for every robot herding ``cows`` centred at ``center``."""
        L = self.lengths
        gx, gy = float(center[0]), float(center[1])
        tx, ty = self.target.at(center)
        bx, by = unit(gx - tx, gy - ty)           # "behind the herd": away from the target
        if bx == 0.0 and by == 0.0:
            bx, by = 1.0, 0.0
        self.center = (gx, gy)
        self.push = (0.0, 0.0)
        edge = self.edge
        if edge is not None:
            self.push = fx, fy = edge.push(gx, gy, L.spread_limit)
            if fx != 0.0 or fy != 0.0:
                # Behind the herd opposite the target's unit pull plus the side's push.
                mx, my = fx - bx, fy - by
                if mx != 0.0 or my != 0.0:
                    bx, by = unit(-mx, -my)
        behind = math.atan2(by, bx)
        rel = cows - center
        dist = np.hypot(rel[:, 0], rel[:, 1])
        stray = dist > L.spread_limit
        n = self.n
        # Robots ranked by their bearing from the herd centre, measured from "behind": the
        # j-th takes the j-th slot and sector in the same order, so no two cross paths.
        rank = np.zeros(n, dtype=np.int64)
        if n > 1:
            bearing = _wrap(np.arctan2(robots[:, 1] - gy, robots[:, 0] - gx) - behind)
            rank[np.argsort(bearing, kind="stable")] = np.arange(n)
            centres = _wrap(2.0 * np.pi * np.arange(n) / n)
            sector_of_rank = np.argsort(centres, kind="stable")
            if stray.any():
                # Each stray's sector: its bearing from "behind", in n sectors centred on
                # k 360/n degrees.
                angle = np.arctan2(rel[:, 1], rel[:, 0]) - behind
                sector = np.floor(angle / (2.0 * math.pi) * n + 0.5).astype(np.int64) % n
        for k in range(n):
            far = -1
            if stray.any():
                if n == 1:
                    far = int(np.argmax(dist))
                else:
                    mine = stray & (sector == sector_of_rank[rank[k]])
                    if mine.any():
                        far = int(np.flatnonzero(mine)[np.argmax(dist[mine])])
            if far >= 0:
                ux, uy = unit(float(rel[far, 0]), float(rel[far, 1]))
                self.aims[k] = (cows[far, 0] + L.collect_offset * ux,
                                cows[far, 1] + L.collect_offset * uy)
                self.modes[k] = COLLECT
                self.strays[k] = cows[far]
            else:
                a = float(self.slot_angles[rank[k]])
                ca, sa = math.cos(a), math.sin(a)
                dx, dy = bx * ca - by * sa, bx * sa + by * ca
                self.aims[k] = (gx + L.drive_offset * dx, gy + L.drive_offset * dy)
                self.modes[k] = DRIVE
            if edge is not None:
                self.aims[k] = edge.onto_map(float(self.aims[k, 0]), float(self.aims[k, 1]))

    def near_center(self, robots: np.ndarray, center: np.ndarray) -> np.ndarray:
        """Which robots are within ``f(N)`` of the herd centre ``center`` (none unless
        ``stop_near_center``): the authors' shepherd stops there too, so a driving robot
        waits at ``f(N)`` behind the herd rather than at ``r_a sqrt(N)``."""
        if not self.stop_near_center:
            return np.zeros(self.n, dtype=bool)
        limit = self.lengths.spread_limit
        dx, dy = robots[:, 0] - center[0], robots[:, 1] - center[1]
        return np.asarray(dx * dx + dy * dy < limit * limit)

    def near_cows(self, state: SimState, cows: np.ndarray | None = None) -> np.ndarray:
        """Which robots are within the stop distance of some cow (of ``cows``, default all)."""
        limit = self.lengths.stop_distance
        near = np.zeros(self.n, dtype=bool)
        if cows is None:
            cows = state.cows
        if len(cows) == 0:
            return near
        for k in range(self.n):
            r = state.robots[k]
            d2 = (cows[:, 0] - r[0]) ** 2 + (cows[:, 1] - r[1]) ** 2
            near[k] = bool(d2.min() < limit * limit)
        return near

    # --- the command -----------------------------------------------------------------
    def command(self, state: SimState, out: np.ndarray) -> None:
        self.aim(state)
        near = self.near_cows(state) | self.near_center(state.robots, state.herd_center)
        self.heads(state, near, np.ones(self.n, dtype=bool), out, around=True)
        self.telemetry[0] = float(np.count_nonzero(self.modes == COLLECT))
        self.telemetry[1] = float(np.count_nonzero(near))

    def heads(self, state: SimState, near: np.ndarray, mine: np.ndarray,
              out: np.ndarray, around: bool | np.ndarray = False) -> None:
        """Commands for the robots in ``mine``: toward their aim at ``speed`` with noise,
        slowed to ``near_speed`` near a cow; with ``around`` (every robot, or those of a mask),
        round the herd (at ``speed``) while a robot's push on it runs toward a side it is near
        (the map's edge)."""
        L, dt = self.lengths, self.dt
        pushed = self.push[0] != 0.0 or self.push[1] != 0.0
        rounds = np.broadcast_to(np.asarray(around, dtype=bool), (self.n,)) & pushed
        radius = (self.edge.round_radius(L.spread_limit, L.stop_distance)
                  if self.edge is not None else 0.0)
        for k in np.flatnonzero(mine):
            rx, ry = float(state.robots[k, 0]), float(state.robots[k, 1])
            ax, ay = float(self.aims[k, 0]), float(self.aims[k, 1])
            dx, dy = ax - rx, ay - ry
            gap = math.hypot(dx, dy)
            way = (HerdingEdge.round_heading((rx, ry), self.center, (ax, ay), self.push, radius)
                   if rounds[k] else None)
            if way is not None:
                hx, hy = way
                gap, speed = math.inf, L.speed
            else:
                speed = self.near_speed if near[k] else L.speed
                if gap == 0.0 or speed == 0.0:
                    out[k] = 0.0
                    continue
                hx, hy = dx / gap, dy / gap
            if self.noise > 0.0:
                phi = self.rng.uniform(-math.pi, math.pi)
                hx, hy = unit(hx + self.noise * math.cos(phi), hy + self.noise * math.sin(phi))
            step = min(speed, gap / dt)
            out[k] = (hx * step, hy * step)


register(CollectDriveSpec, CollectDrive)
