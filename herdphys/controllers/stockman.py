"""``stockman``: drive cattle by working their flight zones, as a stockman does (Grandin).

Temple Grandin's rules for low-stress handling ("Understanding Flight Zone and Point of
Balance"): work at the edge of the flight zone, behind the point of balance, apply pressure
when the animals should move and release it as soon as they do, turn them from the flank,
and never chase into the zone. Ranganathan et al.'s droving (sweeping behind the herd, arXiv
2211.04352) is the closest published relative. Each step, with ``G`` the herd centre, ``u``
the unit vector toward the target and ``R`` the herd's mean flight-zone radius
(:func:`herdphys.model.perception.mean_flight_radius`: the world's, never a cow's own):

* **Where to stand.** The robots' slots lie on an arc of ``flank`` degrees behind the herd,
  centred on the direction the herd must be pushed from: straight behind (``-u``), turned
  toward the outside of the bend by ``turn_gain`` times the angle between ``u`` and the herd's
  motion, so a herd that heads off its line is pressed back onto it from the flank. Each slot
  is ``R (1 - depth)`` beyond the herd's outermost cow in its direction (measured along it:
  a cow to the side of the ray is farther; never nearer than a metre from touching it), and
  never ahead of the leading cows' shoulder line (the line across ``u`` through the cow
  farthest along it) less ``R / 2``: the robots stay behind the point of balance of the
  leaders. Each robot sweeps its own share of the arc back and forth (droving; a lone robot
  the whole arc), a full sweep in ``sweep_period`` s, or slower, so that its place moves at
  no more than half ``work_speed``.
* **Choosing the place.** Where a robot's share of the arc, round a herd of ``r_a N^(2/3)``,
  is wider than a zone's diameter (one robot, or zones small against the herd), a sweep
  presses a cow or two at a time, mostly stragglers beyond the herd's rear. Such a robot
  instead weighs places along its share, each where the nearest cow is ``R (1 - depth)``
  away (and no deeper than half the zone), and takes the one whose pressure drives the herd
  hardest: the sum over the cows within ``R`` of ``1 - d / R`` times the cosine between the
  way the herd is pushed and the way away from the place, divided by ``1 + walk / 2R``.
  Not where half a zone is no wider than ``touch`` (a cow's and a robot's radii and a
  metre): there no place at half the zone keeps off the cows, and the robots sweep; nor for
  a herd with no zone, which is pushed by contact.
* **Pressure and release.** ``depth`` is ``pressure`` times how far the herd's speed toward
  the target (its centre's, averaged over ``settle`` s) falls short of ``herd_speed``: 0 (the
  zone's edge, released) when the herd moves as fast as wanted, ``pressure`` when it stands.
* **Strays.** A cow farther than ``spread_limit`` from ``G`` is collected by the robot whose
  slot is nearest to it (at most all robots but one; a lone robot only strays behind the
  herd): it goes to the point ``R (1 - depth)`` beyond the cow on the line from ``G``, never
  deeper than half the zone, so the cow is turned back toward the herd, not chased.
* **Getting there.** A robot whose place is on the other side of the herd (more than 90
  degrees round it) goes round, outside every zone (``R clearance`` beyond the outermost
  cow), and walks at ``work_speed`` within ``2 R`` of a cow, at ``travel_speed`` elsewhere;
  within a metre of touching a cow it does not walk toward it.

The target is the goal's centre, or a point ``lookahead`` along the path beyond the herd's
place on it (drawn or planned: its waypoints are the sub-goals), as ``collect_drive``'s. Every
robot is commanded, so the world's formation is not used; the collision-aware layers adjust
the commands as any method's. A herd that takes the robots as members has no flight zone: the
stockman then works at ``R = 2 r_a`` (the herd's interaction distance), pushing by contact.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, Strict

from herdphys.controllers.base import Context, Controller, register
from herdphys.controllers.collect_drive import Target, interaction_distance, unit
from herdphys.model.perception import mean_flight_radius
from herdphys.schema.world import ControllerSpec, Fraction, Interval, Positive, World

if TYPE_CHECKING:
    from herdphys.model.state import SimState

Auto = Literal["auto"]
Degrees = Annotated[float, Strict(), AfterValidator(Interval(0, 360, False, False))]

DRIVE, COLLECT, ROUND = 0, 1, 2
"""What a robot does this step: works its slot, collects a stray, or goes round the herd."""
PLACE_STEP = 10.0
"""Degrees between the places a robot that chooses its place weighs along its share of the
arc."""


class StockmanSpec(ControllerSpec):
    method: Literal["stockman"] = "stockman"
    herd_speed: Positive = 0.2
    """The herd centre's wanted speed toward the target (m/s): pressure is applied while the
    herd is slower, released when it is this fast."""
    pressure: Fraction = 0.7
    """How deep (a share of the mean flight-zone radius) the robots step into the zone when
    the herd stands."""
    settle: Positive = 30.0
    """Seconds over which the herd's speed is averaged before pressure is changed."""
    flank: Degrees = 120.0
    """The arc (degrees) the robots' slots span behind the herd."""
    turn_gain: Annotated[float, Strict(), AfterValidator(Interval(0, 2, False, False))] = 0.7
    """How far the arc turns toward the outside of a bend, per radian the herd's motion is off
    the way to the target (at most 60 degrees)."""
    sweep_period: Positive = 120.0
    """Seconds a robot takes to sweep its share of the arc and back."""
    spread_limit: Positive | Auto = "auto"
    """A cow farther than this (m) from the herd centre is a stray; ``auto``: ``r_a N^(2/3)``
    plus the mean flight-zone radius."""
    clearance: Annotated[float, Strict(), AfterValidator(Interval(1, None, False, False))] = 1.3
    """Going round the herd, how far outside the outermost cow (in mean radii)."""
    work_speed: Positive = 0.5
    """Top speed (m/s) within two mean radii of a cow: a handler walks, never runs, at cattle."""
    travel_speed: Positive | Auto = "auto"
    """Top speed (m/s) away from the herd; ``auto``: three quarters of the drive's top speed."""
    lookahead: Positive | Auto = "auto"
    """On a world with a path: how far along it (m) beyond the herd centre's place the target
    lies; ``auto``: three mean radii plus the path's bound."""

    needs_goal: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "stockman (flight zones)"


def working_radius(world: World) -> float:
    """The flight-zone radius the stockman works at: the herd's mean (from the world), or twice
    the herd's interaction distance for a herd with no zone."""
    radius = mean_flight_radius(world)
    return radius if radius is not None else 2.0 * interaction_distance(world)


def edge_distance(rel: np.ndarray, rays: np.ndarray, gap: float) -> np.ndarray:
    """For each unit ray (k, 2) from the herd centre, how far along it the place lies whose
    nearest cow (``rel``, (m, 2) from the centre) is ``gap`` away, coming in from outside;
    a ray that passes farther than ``gap`` from every cow stops ``gap`` beyond the cow
    farthest along it."""
    proj = rel @ rays.T                                   # (m, k)
    off2 = (rel * rel).sum(axis=1)[:, None] - proj * proj
    inside = off2 < gap * gap
    t = np.where(inside, proj + np.sqrt(np.maximum(gap * gap - off2, 0.0)), -np.inf)
    far = t.max(axis=0)
    return np.where(np.isfinite(far), far, proj.max(axis=0) + gap)


def forward_push(places: np.ndarray, cows: np.ndarray, u: np.ndarray, radius: float
                 ) -> np.ndarray:
    """How hard a robot at each place (k, 2) would push the herd along ``u``: the sum over
    the cows within ``radius`` of ``1 - d / radius`` times the cosine between ``u`` and the
    way away from the place (a cow pushed backward counts against)."""
    diff = cows[None, :, :] - places[:, None, :]          # (k, m, 2)
    dist = np.hypot(diff[..., 0], diff[..., 1])
    weight = np.clip(1.0 - dist / radius, 0.0, None)
    along = (diff @ u) / np.maximum(dist, 1e-9)
    return (weight * along).sum(axis=1)


def _rotate(x: float, y: float, a: float) -> tuple[float, float]:
    c, s = math.cos(a), math.sin(a)
    return c * x - s * y, s * x + c * y


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Stockman(Controller):
    """See the module's docs. Telemetry: the pressure's depth, and how many robots collect."""

    telemetry_names: tuple[str, ...] = ("pressure", "collecting")

    def __init__(self, spec: StockmanSpec, context: Context) -> None:
        super().__init__(spec, context)
        world = context.world
        self.R = working_radius(world)
        bound = world.path.bound if world.path is not None else 0.0
        lookahead = (3.0 * self.R + bound if isinstance(spec.lookahead, str)
                     else float(spec.lookahead))
        self.target = Target(context, lookahead)
        herd_size = interaction_distance(world) * world.herd.size ** (2.0 / 3.0)
        """The herd's size (m): ``r_a N^(2/3)``."""
        self.spread_limit = (herd_size + self.R
                             if isinstance(spec.spread_limit, str) else float(spec.spread_limit))
        self.touch = world.herd.radius + world.robots.radius + 1.0
        """Closer than this (m, centre to centre) a robot does not walk toward a cow."""
        self.travel_speed = (0.75 * world.robots.drive.max_speed
                             if isinstance(spec.travel_speed, str) else float(spec.travel_speed))
        self.work_speed = min(float(spec.work_speed), self.travel_speed)
        self.n = world.robots.size
        share = math.radians(float(spec.flank)) / self.n
        self.offsets = (np.arange(self.n) - 0.5 * (self.n - 1)) * share
        """Each slot's angle from the arc's centre."""
        self.sweep = 0.5 * share if self.n > 1 else 0.5 * math.radians(float(spec.flank))
        """How far each robot sweeps either side of its slot (radians)."""
        self.choose = (mean_flight_radius(world) is not None
                       and 2.0 * self.sweep * herd_size > 2.0 * self.R
                       and self.touch < 0.5 * self.R)
        """Whether each robot picks its place in its share of the arc rather than sweeping it:
        when the share (round a herd of ``r_a N^(2/3)``) is wider than a zone's diameter, a
        sweep presses a cow or two at a time, most of it behind stragglers; when half a zone is
        wider than ``touch``, so that a place at half its depth keeps off the cows; and only
        for a herd with flight zones (the choice weighs their push)."""
        self.places = max(3, math.ceil(math.degrees(2.0 * self.sweep) / PLACE_STEP) + 1)
        """How many places along its share a choosing robot weighs."""
        self.previous: np.ndarray | None = None
        self.speed_toward = 0.0
        """The herd centre's speed toward the target, averaged over ``settle`` s."""
        self.motion = np.zeros(2)
        """The herd centre's velocity, averaged the same way."""
        self.depth = 0.0
        self.modes = np.full(self.n, DRIVE, dtype=np.int64)
        self.aims = np.zeros((self.n, 2))
        """Each robot's place this step (for tests and drawings)."""
        self.phase = 0.0
        """Where the sweep is (radians)."""

    def reset(self, state: SimState) -> None:
        self.target.reset(state.herd_center)
        self.previous = np.array(state.herd_center, dtype=float)

    # --- the herd's progress, and the pressure it calls for ----------------------------
    def _observe(self, center: np.ndarray, ux: float, uy: float) -> None:
        spec = self.spec
        if self.previous is None:
            self.previous = center.copy()
        velocity = (center - self.previous) / self.dt
        self.previous = center.copy()
        a = min(1.0, self.dt / float(spec.settle))
        self.motion += a * (velocity - self.motion)
        self.speed_toward = float(self.motion[0] * ux + self.motion[1] * uy)
        short = (float(spec.herd_speed) - self.speed_toward) / float(spec.herd_speed)
        self.depth = float(spec.pressure) * min(1.0, max(0.0, short))

    # --- the decision: where each robot goes -------------------------------------------
    def aim(self, state: SimState) -> None:
        """Set ``modes`` and ``aims`` for every robot from the state."""
        spec = self.spec
        cows = state.cows
        center = np.asarray(state.herd_center, dtype=float)
        gx, gy = float(center[0]), float(center[1])
        tx, ty = self.target.at(center)
        ux, uy = unit(tx - gx, ty - gy)
        if ux == 0.0 and uy == 0.0:
            ux, uy = 1.0, 0.0
        self._observe(center, ux, uy)
        R = self.R
        # The arc's centre: behind the herd, turned to the outside of the bend.
        mx, my = float(self.motion[0]), float(self.motion[1])
        off = 0.0
        if math.hypot(mx, my) > 0.2 * float(spec.herd_speed):
            off = _wrap(math.atan2(uy, ux) - math.atan2(my, mx))
        turn = max(-math.pi / 3.0, min(math.pi / 3.0, float(spec.turn_gain) * off))
        push = math.atan2(uy, ux) + turn              # the direction the herd is pushed
        rel = cows - center
        lead = float((rel @ np.array([ux, uy])).max())   # the leaders' shoulder line along u
        gap = max(R * (1.0 - self.depth), self.touch)
        if self.choose:
            gap = max(R * (1.0 - min(self.depth, 0.5)), self.touch)
            for k in range(self.n):
                self.aims[k] = self._best_place(state, k, rel, center, push, gap, lead, ux, uy)
                self.modes[k] = DRIVE
        else:
            phase = self._sweep(float(np.hypot(rel[:, 0], rel[:, 1]).max()) + gap)
            for k in range(self.n):
                a = push + math.pi + float(self.offsets[k]) + self.sweep * phase
                dx, dy = math.cos(a), math.sin(a)
                reach = float((rel @ np.array([dx, dy])).max())
                px, py = gx + (reach + gap) * dx, gy + (reach + gap) * dy
                ahead = (px - gx) * ux + (py - gy) * uy - (lead - 0.5 * R)
                if ahead > 0.0:                       # keep behind the leaders' balance point
                    px, py = px - ahead * ux, py - ahead * uy
                self.aims[k] = (px, py)
                self.modes[k] = DRIVE
        self._collect(cows, rel, ux, uy)

    def _best_place(self, state: SimState, k: int, rel: np.ndarray, center: np.ndarray, push: float,
                    gap: float, lead: float, ux: float, uy: float) -> np.ndarray:
        """Robot ``k``'s place when it chooses one: of the places along its share of the arc
        (every :data:`PLACE_STEP` degrees) where the nearest cow is ``gap`` away, kept behind
        the leaders' balance point, the one whose pressure drives the herd hardest the way it
        must be pushed (:func:`forward_push`), discounted by the walk to it (halved at two
        mean radii)."""
        angles = push + math.pi + float(self.offsets[k]) + np.linspace(
            -self.sweep, self.sweep, self.places)
        rays = np.column_stack([np.cos(angles), np.sin(angles)])
        places = center + rays * edge_distance(rel, rays, gap)[:, None]
        u = np.array([ux, uy])
        ahead = (places - center) @ u - (lead - 0.5 * self.R)
        places -= np.maximum(ahead, 0.0)[:, None] * u
        walk = np.hypot(*(places - state.robots[k]).T)
        way = np.array([math.cos(push), math.sin(push)])
        value = forward_push(places, state.cows, way, self.R) / (1.0 + walk / (2.0 * self.R))
        return places[int(np.argmax(value))]

    def _sweep(self, radius: float) -> float:
        """This step's place in the sweep (-1 to 1): the phase advances a full sweep in
        ``sweep_period`` s, or slower, so that the slots move at no more than half the working
        speed round a herd of this ``radius`` (m)."""
        rate = 2.0 * math.pi / float(self.spec.sweep_period)
        if self.sweep * radius > 0.0:
            rate = min(rate, 0.5 * self.work_speed / (self.sweep * radius))
        self.phase += rate * self.dt
        return math.sin(self.phase)

    def _collect(self, cows: np.ndarray, rel: np.ndarray, ux: float, uy: float) -> None:
        """Send robots after strays: the nearest free slot to each, the farthest stray first,
        keeping one robot on the herd; a lone robot collects only strays behind the herd
        (those ahead are in the herd's way, and it reaches them)."""
        dist = np.hypot(rel[:, 0], rel[:, 1])
        stray = dist > self.spread_limit
        if self.n == 1:
            stray &= rel @ np.array([ux, uy]) < 0.0
        strays = np.flatnonzero(stray)
        if len(strays) == 0:
            return
        free = np.ones(self.n, dtype=bool)
        budget = max(self.n - 1, 1)
        for i in strays[np.argsort(-dist[strays], kind="stable")][:budget]:
            ox, oy = unit(float(rel[i, 0]), float(rel[i, 1]))
            reach = max(self.R * (1.0 - min(self.depth, 0.5)), self.touch)
            spot = cows[i] + reach * np.array([ox, oy])
            gaps = np.hypot(self.aims[:, 0] - spot[0], self.aims[:, 1] - spot[1])
            gaps[~free] = np.inf
            k = int(np.argmin(gaps))
            if not free[k]:
                break
            free[k] = False
            self.aims[k] = spot
            self.modes[k] = COLLECT

    # --- the command -----------------------------------------------------------------
    def command(self, state: SimState, out: np.ndarray) -> None:
        self.aim(state)
        center = np.asarray(state.herd_center, dtype=float)
        rel = state.cows - center
        R = self.R
        for k in range(self.n):
            out[k] = self._clear(state, k, *self._toward(state, k, center, rel, R))
        self.telemetry[0] = self.depth
        self.telemetry[1] = float(np.count_nonzero(self.modes == COLLECT))

    def _clear(self, state: SimState, k: int, vx: float, vy: float) -> tuple[float, float]:
        """The command less its part toward any cow within ``touch`` of robot ``k``: a
        stockman does not walk into an animal (a tame one that comes to it, say)."""
        gap = state.cows - state.robots[k]
        dist = np.hypot(gap[:, 0], gap[:, 1])
        for i in np.flatnonzero((dist < self.touch) & (dist > 0.0)):
            ux, uy = float(gap[i, 0] / dist[i]), float(gap[i, 1] / dist[i])
            toward = vx * ux + vy * uy
            if toward > 0.0:
                vx, vy = vx - toward * ux, vy - toward * uy
        return vx, vy

    def _toward(self, state: SimState, k: int, center: np.ndarray, rel: np.ndarray,
                R: float) -> tuple[float, float]:
        """Robot ``k``'s velocity toward its aim: round the herd, outside every zone, when the
        herd lies between; at a walk near cows."""
        robot = state.robots[k]
        aim = self.aims[k]
        gx, gy = float(center[0]), float(center[1])
        rx, ry = float(robot[0]) - gx, float(robot[1]) - gy
        ax, ay = float(aim[0]) - gx, float(aim[1]) - gy
        near = float(np.min(np.hypot(state.cows[:, 0] - robot[0], state.cows[:, 1] - robot[1])))
        speed = self.work_speed if near < 2.0 * R else self.travel_speed
        bearing = math.atan2(ry, rx)
        apart = _wrap(math.atan2(ay, ax) - bearing)
        if abs(apart) > math.pi / 2.0:
            # Go round: along the circle outside the herd's zones, toward the aim's side.
            out_r = float(np.hypot(rel[:, 0], rel[:, 1]).max()) + float(self.spec.clearance) * R
            ring = math.hypot(rx, ry)
            ex, ey = (rx / ring, ry / ring) if ring > 0.0 else (1.0, 0.0)
            side = 1.0 if apart > 0.0 else -1.0
            tx, ty = -side * ey, side * ex
            radial = max(-1.0, min(1.0, (out_r - ring) / R))
            vx, vy = unit(tx + 1.5 * radial * ex, ty + 1.5 * radial * ey)
            self.modes[k] = ROUND
            return speed * vx, speed * vy
        dx, dy = ax - rx, ay - ry
        gap = math.hypot(dx, dy)
        if gap == 0.0:
            return 0.0, 0.0
        step = min(speed, gap / self.dt)
        return step * dx / gap, step * dy / gap


register(StockmanSpec, Stockman)
