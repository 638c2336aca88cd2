"""``lead_herd``: lead when possible, herd when necessary (Strömbom, Hoitt and Cloud, arXiv
2602.16750, 2026).

Each step the robots ask whether some cow follows them, from the state alone, as the 2026
code does (its MATLAB never reads a sheep's role to decide; it asks whether a sheep is within
one agent radius of the robot). Here a cow follows when it is within ``follow_radius`` of a
robot and not moving away from it: followers come to a robot and stay by it, evaders flee
its flight zone, so a cow close and not receding is one that chose to be there. The motion
test keeps an evader that the herd presses toward a robot from counting.
Cows that have been inside the goal (disc or pen) are delivered and count no more, for good (the
2026 code removes them): neither as followers nor for the herding half, which herds, and
stops near, only the cows still out.

* **Someone follows: lead.** The overall leader walks toward the goal ahead of its followers,
  with Method 1's leading (:mod:`herdphys.controllers.fixed_gain`): along the path if the world
  has one (drawn or planned: its waypoints are the sub-goals), else straight at the goal, at
  the speed ``k_L / d``, ``d`` the leader's distance from its followers' centre, capped at
  ``lead_speed`` (the 2026 leader walks at 0.9 of a sheep's step, so its followers keep up).
  The other robots keep the world's formation about it, as in the paper.
* **Nobody follows: herd.** Every robot runs ``collect_drive`` (Strömbom 2014, with its
  sectors for several robots) on the cows not yet delivered; with ``edge: true`` with its
  rules for the map's edge (:mod:`herdphys.controllers.herding_edge`), but for a robot
  collecting a stray beside it, which stands for the stray to come instead of going round.

``strategy: lead`` is the 2026 paper's lead-only robot instead: when nobody follows, the
leader walks to the herd centre (at the herding speed) to be found, stopping half a follow
radius short of it (so it never stands on a cow), and never drives. The
herding half's parameters are ``collect_drive``'s, and mean the same.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, ClassVar, Literal

import numpy as np
from pydantic import Strict

from herdphys.controllers.base import Context, register
from herdphys.controllers.collect_drive import (
    COLLECT,
    DRIVE,
    CollectDrive,
    CollectDriveSpec,
    Lengths,
    sheep_speed,
    unit,
)
from herdphys.controllers.tracking import PathFollower
from herdphys.schema.world import Fraction, Positive, World

if TYPE_CHECKING:
    from herdphys.model.state import SimState

Auto = Literal["auto"]


class LeadHerdSpec(CollectDriveSpec):
    method: Literal["lead_herd"] = "lead_herd"  # type: ignore[assignment]
    strategy: Literal["mixed", "lead"] = "mixed"
    """``mixed``: lead while a cow follows, herd otherwise (the 2026 paper's mixed algorithm);
    ``lead``: its lead-only robot, which walks to the herd centre when nobody follows."""
    follow_radius: Positive | Auto = "auto"
    """A cow this close (m, centre to centre) to a robot, and not moving away from it,
    follows it; ``auto``: ``r_a``, plus a cow's and a robot's radius in contact mode (the
    2026 code's one agent radius is ``r_a / 2`` between points; bodies cannot come that
    close, and followers held off by their herd-mates' repulsion stop about ``r_a`` away)."""
    follow_motion: bool = True
    """Whether a cow moving away from a robot is no follower, however near (``false``: the
    2026 code's test, position alone)."""
    k_L: Positive = 3.0
    """Leading gain (m^2/s), Method 1's: the leader's speed times its distance from its
    followers' centre."""
    lead_speed: Positive | Auto = "auto"
    """Top leading speed (m/s); ``auto``: 0.9 times the sheep's ``delta`` per step if the herd
    model has one (the 2026 leader's), else the drive's top speed."""
    min_distance: Positive = 1.0
    """Floor on the leader's distance from its followers (m) in the speed law."""
    track_window: Positive = 20.0
    """How far ahead along the path (m) the leader's place is searched each step."""
    hold_margin: Fraction = 0.5
    """Hold the delivered herd (docs/shepherding.md): a robot followed by delivered cows
    leads them to the goal's centre, instead of out after the cows still out, while those
    cows pull the herd centre less than this fraction of the goal's radius off the goal's
    centre (their count over the herd's times their centre's distance from it); 0: never
    hold, the 2026 code's rule (its delivered sheep are removed and cannot follow), and what
    a herd whose delivered cows leave it (``herd.model.delivered: leave``) gets."""

    edge: Annotated[bool, Strict()] = False
    """The herding half's edge rules, as ``collect_drive``'s (docs/shepherding.md), but for
    one: a robot collecting a stray within the driving offset of it does not go round the
    herd (:meth:`LeadHerd.goes_round`); in a mixed herd such a stray is a cow that walked out
    to it. Off by default: with them a herd that follows is slower, and on generated maps a
    mixed herd is kept on the map no better than without them (docs/shepherding.md, "What is
    not done"); on a herd that only flees, ``true`` keeps it on the map as
    ``collect_drive``'s do."""

    label: ClassVar[str] = "lead when possible, herd when necessary (Strömbom 2026)"


def follow_radius(spec: LeadHerdSpec, world: World, lengths: Lengths) -> float:
    if not isinstance(spec.follow_radius, str):
        return float(spec.follow_radius)
    bodies = world.herd.radius + world.robots.radius if world.has_contacts else 0.0
    return lengths.r_a + bodies


def lead_speed(spec: LeadHerdSpec, world: World) -> float:
    """The leader's top speed: given, or 0.9 of the sheep's, or the drive's top speed."""
    if not isinstance(spec.lead_speed, str):
        return float(spec.lead_speed)
    sheep = sheep_speed(world)
    return 0.9 * sheep if sheep is not None else world.robots.drive.max_speed


class LeadHerd(CollectDrive):
    """See the module's docs. Telemetry: ``collecting`` and ``stopped`` as ``collect_drive``,
    ``leading`` (1 while leading) and ``followers`` (cows that follow)."""

    telemetry_names: tuple[str, ...] = ("collecting", "stopped", "leading", "followers")

    def __init__(self, spec: LeadHerdSpec, context: Context) -> None:
        super().__init__(spec, context)
        world = context.world
        self.follow = follow_radius(spec, world, self.lengths)
        self.follow_motion = bool(spec.follow_motion)
        self.lead_only = spec.strategy == "lead"
        self.k_L = float(spec.k_L)
        self.min_distance = float(spec.min_distance)
        self.lead_cap = lead_speed(spec, world)
        self.hold_margin = (0.0 if world.herd.model.delivered_cows_leave()
                            else float(spec.hold_margin))
        """0 where delivered cows leave the herd (they stand, and cannot follow)."""
        self.herd_reach = max(self.lengths.drive_offset, self.follow)
        """How near a robot (m) a delivered cow counts as one it keeps with it: the whole
        herd's driving offset, ``r_a sqrt(N)``, about a herd's radius."""
        path = context.geometry.path
        self.path_follower = (PathFollower(path.points, path.cum, spec.track_window)
                              if path is not None else None)
        goal = context.geometry.goal
        assert goal is not None, "needs_goal: the world is checked to have one"
        self.goal_region = goal
        self.goal_center = np.asarray(goal.center, dtype=float)
        self.goal_radius = float(goal.radius)
        """The disc's radius, or a pen's largest disc about its aim point (the scale of
        ``hold_margin``)."""
        self.leading = False
        self.delivered = np.zeros(world.herd.size, dtype=bool)
        """Cows that have been inside the goal: delivered for good, as the 2026 code
        removes them (a follower that walks back out after its robot does not call it back)."""
        self._lengths: dict[int, Lengths] = {}

    def lengths_for(self, count: int) -> Lengths:
        """The herding lengths for the ``count`` cows not yet delivered (the 2026 code's
        ``N`` shrinks as they are)."""
        found = self._lengths.get(count)
        if found is None:
            found = self._lengths[count] = Lengths.of(self.spec, self.world, count)
        return found

    def reset(self, state: SimState) -> None:
        super().reset(state)
        self._start_leading(state)
        self.leading = False
        self.delivered[:] = False

    def _start_leading(self, state: SimState) -> None:
        if self.path_follower is not None:
            leader = state.robots[0]
            self.path_follower.reset(float(leader[0]), float(leader[1]))

    def followers(self, state: SimState, waiting: np.ndarray,
                  radius: float | None = None) -> np.ndarray:
        """Which cows follow: of ``waiting``, those within the follow radius (or ``radius``)
        of a robot and not moving away from it (an evader in the flight zone flees; a follower
        does not)."""
        cows, velocities = state.cows, state.cow_velocities
        found = np.zeros(len(cows), dtype=bool)
        reach = self.follow if radius is None else radius
        r2 = reach * reach
        for r in state.robots:
            dx, dy = cows[:, 0] - r[0], cows[:, 1] - r[1]
            near = dx * dx + dy * dy < r2
            if self.follow_motion:
                near &= dx * velocities[:, 0] + dy * velocities[:, 1] <= 0.0
            found |= near
        return found & waiting

    def command(self, state: SimState, out: np.ndarray) -> None:
        cows = state.cows
        gap = cows - self.goal_center
        inside = self.goal_region.contains(cows)
        self.delivered |= inside
        waiting = ~self.delivered
        following = self.followers(state, waiting)
        if not following.any():
            theirs = self.followers(state, self.delivered, self.herd_reach)
            if theirs.any() and self.holds(gap, ~inside & ~theirs):
                following = theirs
        count = int(np.count_nonzero(following))
        leading = count > 0
        if leading and not self.leading:
            self._start_leading(state)
        self.leading = leading
        self.telemetry[2] = 1.0 if leading else 0.0
        self.telemetry[3] = float(count)
        self.telemetry[0] = self.telemetry[1] = 0.0
        if leading:
            ux, uy = self._lead(state, cows[following].mean(axis=0))
            self.formation.commands(state.robots, ux, uy, out)
            return
        if not waiting.any():
            out[:] = 0.0                 # every cow is in: nothing to herd
            return
        rest = cows[waiting]
        center = rest.mean(axis=0)
        if self.lead_only:
            self._seek(state, center, out)
            return
        self.lengths = self.lengths_for(len(rest))
        self.aim_at(rest, center, state.robots)
        near = self.near_cows(state, rest) | self.near_center(state.robots, center)
        self.heads(state, near, np.ones(self.n, dtype=bool), out,
                   around=self.goes_round(state.robots))
        self.telemetry[0] = float(np.count_nonzero(self.modes == COLLECT))
        self.telemetry[1] = float(np.count_nonzero(near))

    def goes_round(self, robots: np.ndarray) -> np.ndarray:
        """Which robots the edge's round rule governs: every driving robot, and a collecting
        one whose stray is farther from it than the driving offset (``r_a sqrt(N)``, N the
        cows still out: about their herd's radius). A stray that near its robot,
        away from the herd, is a cow that walked out to it (a follower): the robot stands for
        it to come (it stops near a cow) and leads it, where going round the herd would take
        it away at full speed and leave the cow behind."""
        gap = self.strays - robots
        far = np.hypot(gap[:, 0], gap[:, 1]) > self.lengths.drive_offset
        return np.asarray((self.modes == DRIVE) | far)

    def holds(self, gap: np.ndarray, outside: np.ndarray) -> bool:
        """Whether the cows ``outside`` (the goal, and not following the robot; ``gap``:
        every cow's offset from the goal's centre) are too few, or too near, to keep the herd
        centre off the goal once the rest stand at its centre: then the robot keeps its
        delivered followers in (leads them to the goal's centre) rather than taking them back
        out after the others."""
        out = int(np.count_nonzero(outside))
        if out == 0:
            return True
        pull = gap[outside].sum(axis=0) / len(gap)
        return math.hypot(float(pull[0]), float(pull[1])) < self.hold_margin * self.goal_radius

    def _lead(self, state: SimState, center: np.ndarray) -> tuple[float, float]:
        leader = state.robots[0]
        x, y = float(leader[0]), float(leader[1])
        d = max(math.hypot(x - float(center[0]), y - float(center[1])), self.min_distance)
        speed = min(self.k_L / d, self.lead_cap)
        if self.path_follower is not None:
            return self.path_follower.velocity(x, y, speed, self.dt)
        dx, dy = float(self.goal_center[0]) - x, float(self.goal_center[1]) - y
        gap = math.hypot(dx, dy)
        step = min(speed, gap / self.dt)
        hx, hy = unit(dx, dy)
        return hx * step, hy * step

    def seek_point(self, robot: np.ndarray, center: np.ndarray) -> np.ndarray:
        """Where the lead-only robot walks when nobody follows: toward the herd centre, but
        half a follow radius short of it (it stands if nearer). Stepping onto the centre
        lands it on a lone cow, which then has no direction to it (a point-mass follower's
        heading toward a robot on top of it is 0/0, decided by rounding), and leaves the
        two exactly one cow's step, the follow radius of the 2026 field, apart."""
        gap = center - robot
        d = math.hypot(float(gap[0]), float(gap[1]))
        keep = 0.5 * self.follow
        if d <= keep:
            return robot.copy()
        return center - gap * (keep / d)

    def _seek(self, state: SimState, center: np.ndarray, out: np.ndarray) -> None:
        """Lead-only with nobody following: the leader walks to the herd centre."""
        self.aims[:] = center
        self.aims[0] = self.seek_point(state.robots[0], center)
        near = np.zeros(self.n, dtype=bool)
        mine = np.zeros(self.n, dtype=bool)
        mine[0] = True
        self.heads(state, near, mine, out)
        self.formation.commands(state.robots, float(out[0, 0]), float(out[0, 1]), out)


register(LeadHerdSpec, LeadHerd)
