"""What a run measured: the shipped metrics, each declared once as a :class:`Reporter`, and the
compiled per-step observe that feeds the cheap ones.

What each metric means, and its unit, is in docs/run-folder.md ("Metrics"); each reporter below
declares its own (``unit``, ``label``, ``better``, ``meaning``), and the terminal, ``compare``'s
tables and figures read those. The interface (:class:`Reporter`, :func:`register_metric`,
:class:`MetricState`) is :mod:`herdphys.engine.reporter`'s, re-exported here; a plugin's
metrics are written the same way (docs/controllers.md, "Metrics").

Why one compiled call for most of them: the simulation hands :func:`observe` each step's facts
(the state after the bodies moved, the contact sensor's events, which robots were blocked) and
it updates a float tally and a per-region table in one call, where a Python call per metric and
step would cost more than the rest of the step. A shipped reporter with ``tallied = True`` owns
the tally's slot of its own name, ``SLOT.<name>`` (its running sum, count or maximum: the layout
is built from these declarations, below), and its ``result()`` reads that slot by name; so a
new shipped metric is its class here and its lines in :func:`observe`. ``min_cow_distance``
comes from the herd-force pass, the split numbers from
:class:`~herdphys.model.split.HerdSplit`, every ``output.record_every`` steps.

A state that stops being physical ends the run as a fault: a non-finite position or velocity,
a cow faster than ``MAX_COW_SPEED``, a robot faster than ten times ``robots.drive.max_speed`` or
than crossing the map's diagonal in one step (paper-mode robots are ideal integrators: Method
3's leader may jump across the herd when the field turns), or a body farther outside the map
than ``FAR_OUTSIDE`` map sizes.
"""

from __future__ import annotations

import math
from collections import namedtuple
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from herdphys.engine.contacts import (
    BEGUN_ROBOT_COW,
    BEGUN_ROBOT_FENCE,
    COMMANDED_STRIKES,
    COWS_ON_FENCES,
    IMPACT_MAX,
    PUSH,
    STRIKES,
)
from herdphys.engine.reporter import (
    METRICS,
    MetricState,
    Reporter,
    format_value,
    metric_class,
    register_metric,
)
from herdphys.model.geometry import CIRCLE, project, region_contains, region_distance
from herdphys.model.kernels import njit
from herdphys.model.perception import cow_zone
from herdphys.model.split import HerdSplit
from herdphys.model.state import BLOCKED
from herdphys.model.state import SPEED_LIMITED as SPEED_LIMITED_FLAG
from herdphys.model.state import TURN_LIMITED as TURN_LIMITED_FLAG
from herdphys.schema.world import FAR_OUTSIDE as FAR_OUTSIDE  # validation refuses a start beyond

if TYPE_CHECKING:
    from herdphys.model.state import SimState
    from herdphys.schema.world import World

__all__ = ["FAR_OUTSIDE", "MAX_COW_SPEED", "METRICS", "SHIPPED", "MetricState", "Reporter",
           "Tally", "metric_class", "observe", "register_metric"]

OK = 0
GOAL = 1
NOT_FINITE = -1
TOO_FAST = -2
FAR_AWAY = -3

MAX_COW_SPEED = 50.0
"""m/s: a cow running flat out makes about 11; the herd model's noise gives about 0.3."""


def layout(*names: str) -> Any:
    """Slot numbers by name: ``layout("a", "b").b == 1`` (a namedtuple: numba folds a global
    one's fields to constants, so a compiled ``floats[SLOT.x]`` costs what ``floats[3]``
    does)."""
    return namedtuple("Slots", names)(*range(len(names)))


# --- The shipped reporters, in metrics.json's order ------------------------------------------


class Shipped(Reporter):
    """A shipped metric: read off the run's :class:`Tally` when the run ends."""

    tallied: ClassVar[bool] = False
    """Whether :func:`observe` keeps ``SLOT.<name>``, this metric's running value."""

    def reset(self, state: MetricState) -> None:
        assert isinstance(state.metrics, Tally)
        self.metrics = state.metrics
        self.state = state

    def tally(self) -> float:
        """This metric's slot of the float tally."""
        return float(self.metrics.floats[getattr(SLOT, self.name)])

    def per_step(self) -> float:
        """The slot's sum per observed step."""
        return self.tally() / self.metrics.observed_steps


class ReachedGoal(Shipped):
    name = "reached_goal"
    better = "higher"
    headline = True
    meaning = ("the goal's end rule was met (goal.until: by default the herd centre entered "
               "the goal)")

    def result(self) -> bool:
        return self.metrics.time_to_goal is not None


class TimeToGoal(Shipped):
    name = "time_to_goal"
    better = "lower"
    unit = "s"
    headline = True
    meaning = "when it did (s), or null"

    def result(self) -> float | None:
        return self.metrics.time_to_goal


class CowsInGoal(Shipped):
    name = "cows_in_goal"
    better = "higher"
    meaning = "the share of the cows inside the goal (disc or polygon) at the end, or null"

    def result(self) -> float | None:
        goal = self.state.geometry.goal
        return goal.fraction_inside(self.state.cows) if goal is not None else None


class Steps(Shipped):
    name = "steps"
    better = "lower"
    meaning = "the steps the run went"

    def result(self) -> int:
        return self.state.step

    @classmethod
    def terminal_rows(cls, metrics: Mapping[str, Any]) -> list[tuple[str, str]]:
        return [("steps / sim time",
                 f"{metrics['steps']} / {format_value(metrics['sim_time'], SimTime.unit)}")]


class SimTime(Shipped):
    name = "sim_time"
    better = "lower"
    unit = "s"
    terminal = False
    elsewhere = "on the steps' line"
    meaning = "the simulated time the run went (s)"

    def result(self) -> float:
        return self.state.t


class MaxPathDeviation(Shipped):
    name = "max_path_deviation"
    better = "lower"
    unit = "m"
    headline = True
    tallied = True
    meaning = "largest distance of the herd centre from the path (m)"

    def result(self) -> float | None:
        return self.tally() if self.metrics.has_path else None


class FractionOutsideBounds(Shipped):
    name = "fraction_outside_bounds"
    better = "lower"
    headline = True
    tallied = True         # steps outside
    meaning = "share of steps with that distance above the bound d"

    def result(self) -> float | None:
        return self.per_step() if self.metrics.has_path else None


class MeanLeadDistance(Shipped):
    name = "mean_lead_distance"
    unit = "m"
    headline = True
    tallied = True         # the sum
    meaning = "mean of s(leader) - s(herd centre), arc lengths of their nearest path points (m)"

    def result(self) -> float | None:
        return self.per_step() if self.metrics.has_path and self.metrics.has_leader else None


class Danger(Shipped):
    name = "danger"
    better_within = MappingProxyType({"entries": "lower", "cow_seconds": "lower",
                                      "touches": "lower", "closest_approach": "higher"})
    unit_within = MappingProxyType({"cow_seconds": "cow s", "closest_approach": "m"})
    meaning = "per danger region: entries, cow_seconds, closest_approach (and touches)"

    def result(self) -> dict[str, dict[str, Any]]:
        mx = self.metrics
        danger: dict[str, dict[str, Any]] = {}
        for k, region in enumerate(mx.danger_names):
            danger[region] = {
                "entries": int(mx.entries[k]),
                "cow_seconds": float(mx.inside_steps[k] * mx.dt),
                "closest_approach": float(mx.closest_approach[k]),
            }
            if mx.contact:
                danger[region]["touches"] = int(mx.touches[k])
        return danger

    @classmethod
    def terminal_rows(cls, metrics: Mapping[str, Any]) -> list[tuple[str, str]]:
        rows = []
        for region, d in metrics[cls.name].items():
            text = f"{d['entries']} entries, {d['cow_seconds']:.0f} cow s"
            if "touches" in d:
                text += f", {d['touches']} touches"
            rows.append((f"danger {region}", text))
        return rows


class DangerEntries(Shipped):
    name = "danger_entries"
    better = "lower"
    terminal = False
    elsewhere = "the sum of the danger lines' entries"
    meaning = "times a cow's centre went from outside to inside a region, over all regions"

    def result(self) -> int:
        return int(self.metrics.entries.sum())


class DangerCowSeconds(Shipped):
    name = "danger_cow_seconds"
    better = "lower"
    unit = "cow s"
    terminal = False
    elsewhere = "the sum of the danger lines' cow s"
    meaning = "time cows' centres spent inside regions, summed over cows and regions"

    def result(self) -> float:
        return float(self.metrics.inside_steps.sum() * self.metrics.dt)


class MinCowDistance(Shipped):
    name = "min_cow_distance"
    unit = "m"
    meaning = "closest pair of cow centres seen (m)"

    def result(self) -> float | None:
        d = self.metrics.min_cow_distance
        return float(d) if math.isfinite(d) else None


class SplitNumber(Shipped):
    """One of :class:`~herdphys.model.split.HerdSplit`'s numbers, under its own name."""

    def result(self) -> Any:
        split = self.metrics.split
        return split.summary()[self.name] if split is not None else None


class CowsLeftBehind(SplitNumber):
    name = "cows_left_behind"
    better = "lower"
    meaning = ("most cows apart from the main group at once for as long as the herd takes to "
               "walk its radius (herdphys/model/split.py; 0: the herd held together)")


class LongestApart(SplitNumber):
    name = "longest_apart"
    better = "lower"
    unit = "s"
    meaning = "the longest time one cow was apart from the main group (s)"


class CowsApartAtEnd(SplitNumber):
    name = "cows_apart_at_end"
    better = "lower"
    meaning = "cows apart from the main group in the last observed state"


class FormationErrorMean(Shipped):
    name = "formation_error_mean"
    better = "lower"
    label = "formation error mean"
    unit = "m"
    tallied = True
    meaning = "followers' mean distance from their formation slots (rigid formation, m)"

    def result(self) -> float | None:
        return self.per_step() if self.metrics.rigid and self.metrics.followers else None


class ContactTally(Shipped):
    """A contact-mode tally reported as it stands (0 in paper mode)."""

    tallied = True
    contact_only = True

    def result(self) -> float:
        return self.tally()


class ContactCount(ContactTally):
    """A count of contact events (kept as a float in the tally: exact to 2**53)."""

    def result(self) -> int:
        return int(self.tally())


class RobotCowContacts(ContactCount):
    name = "robot_cow_contacts"
    better = "lower"
    label = "robot-cow contacts"
    meaning = "robot-cow contacts begun (contact mode)"


class RobotCowStrikes(ContactCount):
    name = "robot_cow_strikes"
    better = "lower"
    label = "robot-cow strikes"
    meaning = "of those, begun with the robot moving at the cow faster than metrics.strike_speed"


class RobotCowStrikesCommanded(ContactCount):
    name = "robot_cow_strikes_commanded"
    better = "lower"
    label = "strikes commanded"
    meaning = ("of those, the ones where the robot's own command also pointed at the cow "
               "faster than metrics.strike_speed (the rest the herd caused)")


class RobotCowImpulseMax(ContactTally):
    name = "robot_cow_impulse_max"
    better = "lower"
    label = "robot-cow impulse max"
    unit = "N s"
    meaning = "impact impulse of the hardest robot-cow contact begun (N s)"


class RobotCowImpulseTotal(ContactTally):
    name = "robot_cow_impulse_total"
    better = "lower"
    label = "robot-cow impulse total"
    unit = "N s"
    meaning = "the robots' push on cows, summed over the run (N s)"


class RobotFenceContacts(ContactCount):
    name = "robot_fence_contacts"
    better = "lower"
    label = "robot-fence contacts"
    meaning = "robot-fence contacts begun"


class CowFenceSeconds(ContactTally):
    name = "cow_fence_seconds"
    better = "lower"
    label = "cow-fence contact"
    unit = "cow s"
    meaning = "cow-seconds in contact with a fence"


class LeaderBlockedSeconds(ContactTally):
    name = "leader_blocked_seconds"
    better = "lower"
    label = "leader blocked"
    unit = "s"
    meaning = "time the leader got less than metrics.blocked_ratio of its free velocity (s)"


class RobotBlockedSeconds(ContactTally):
    name = "robot_blocked_seconds"
    better = "lower"
    label = "robots blocked"
    unit = "robot s"
    meaning = "the same summed over every robot (robot s)"


class TrackingErrorMean(Shipped):
    name = "tracking_error_mean"
    better = "lower"
    label = "tracking error mean"
    unit = "m"
    tallied = True         # the sum
    meaning = ("the leader's mean distance from where its command would have taken it in a "
               "step, |p' - (p + u dt)| (m)")

    def result(self) -> float | None:
        return self.per_step() if self.metrics.has_leader else None


class TrackingErrorMax(Shipped):
    name = "tracking_error_max"
    better = "lower"
    unit = "m"
    tallied = True
    meaning = "the largest such distance (m)"

    def result(self) -> float | None:
        return self.tally() if self.metrics.has_leader else None


class LeaderSpeedLimitedSeconds(Shipped):
    name = "leader_speed_limited_seconds"
    better = "lower"
    label = "leader at speed limit"
    unit = "s"
    tallied = True
    meaning = "time the leader's command asked for more than its top speed (s)"

    def result(self) -> float:
        return self.tally()


class LeaderTurnLimitedSeconds(LeaderSpeedLimitedSeconds):
    name = "leader_turn_limited_seconds"
    better = "lower"
    label = "leader at turn limit"
    meaning = "time the leader's command asked for more than its turn rate (unicycles, s)"


class CowFlightSeconds(Shipped):
    name = "cow_flight_seconds"
    better = "lower"
    unit = "cow s"
    tallied = True
    meaning = "cow-seconds inside the flight zone of a robot the cow fears"

    def result(self) -> float:
        return self.tally()


class HerdPressureMean(Shipped):
    name = "herd_pressure_mean"
    better = "lower"
    tallied = True
    meaning = ("mean over cows and steps of the depth inside feared robots' flight zones "
               "(0 outside, 1 at a robot)")

    def result(self) -> float:
        return self.per_step()


class CowDeepFlightSeconds(Shipped):
    name = "cow_deep_flight_seconds"
    better = "lower"
    unit = "cow s"
    tallied = True
    meaning = ("cow-seconds with a feared robot it sees within half the cow's flight-zone "
               "radius")

    def result(self) -> float:
        return self.tally()


class BlindSpotSeconds(Shipped):
    name = "blind_spot_seconds"
    better = "lower"
    unit = "cow s"
    tallied = True
    meaning = "cow-seconds with a feared robot inside the cow's zone in its blind spot"

    def result(self) -> float:
        return self.tally()


class CowRunningSeconds(Shipped):
    name = "cow_running_seconds"
    better = "lower"
    unit = "cow s"
    tallied = True
    meaning = "cow-seconds faster than metrics.running_speed"

    def result(self) -> float:
        return self.tally()


class MaxCowSpeed(Shipped):
    name = "max_cow_speed"
    better = "lower"
    unit = "m/s"
    tallied = True
    meaning = "the largest speed of any cow in any step (m/s)"

    def result(self) -> float:
        return math.sqrt(self.tally())


class CowsOutsideMapSeconds(Shipped):
    name = "cows_outside_map_seconds"
    better = "lower"
    label = "cows outside map"
    unit = "cow s"
    tallied = True
    meaning = "cow-seconds with the cow's centre outside the map's rectangle"

    def result(self) -> float:
        return self.tally()


class MaxOutsideMapDistance(Shipped):
    name = "max_outside_map_distance"
    better = "lower"
    label = "max outside map"
    unit = "m"
    tallied = True
    meaning = "the farthest any cow's centre was outside the map's rectangle (m; 0 inside)"

    def result(self) -> float:
        return self.tally()


class RobotOutsideMapSeconds(Shipped):
    name = "robot_outside_map_seconds"
    better = "lower"
    label = "robots outside map"
    unit = "robot s"
    tallied = True
    meaning = "robot-seconds with the robot's centre outside the map's rectangle"

    def result(self) -> float:
        return self.tally()


SHIPPED: tuple[type[Shipped], ...] = (
    ReachedGoal, TimeToGoal, CowsInGoal, Steps, SimTime, MaxPathDeviation, FractionOutsideBounds,
    MeanLeadDistance, Danger, DangerEntries, DangerCowSeconds, MinCowDistance, CowsLeftBehind,
    LongestApart, CowsApartAtEnd, FormationErrorMean, RobotCowContacts, RobotCowStrikes,
    RobotCowStrikesCommanded, RobotCowImpulseMax, RobotCowImpulseTotal, RobotFenceContacts,
    CowFenceSeconds, LeaderBlockedSeconds, RobotBlockedSeconds, TrackingErrorMean,
    TrackingErrorMax, LeaderSpeedLimitedSeconds, LeaderTurnLimitedSeconds, CowFlightSeconds,
    HerdPressureMean, CowRunningSeconds, MaxCowSpeed, CowsOutsideMapSeconds,
    MaxOutsideMapDistance, RobotOutsideMapSeconds,
    CowDeepFlightSeconds, BlindSpotSeconds,
)
"""The metrics herdphys ships, in ``metrics.json``'s order."""
for _reporter in SHIPPED:
    register_metric(_reporter)

# --- The compiled observe's buffers, by name --------------------------------------------------

LAST_STATE = ("center_x", "center_y", "deviation_now", "lead_now", "formation_error_now",
              "leader_x_before", "leader_y_before")
"""What :func:`observe` keeps of the state it last saw (never cleared)."""
SLOT = layout(*LAST_STATE, "observed_steps", *(r.name for r in SHIPPED if r.tallied))
"""The float tally: the last state's numbers, then what accumulates over the steps (from
``observed_steps``); the telemetry sums and each region's closest approach follow."""
FIRST_SUM = SLOT.observed_steps
TELEMETRY = len(SLOT)
ROW = layout("counts", "entries", "inside_steps", "touches")
"""Rows of the integer table, one column per danger region (``counts``: cows inside now)."""
MARK = layout("inside", "touching")
"""Planes of the per-cow marks: whether each cow is inside / touching each region."""
PARAM = layout("bound", "goal_x", "goal_y", "goal_r", "cow_r", "cow_v2", "robot_v2", "x_lo",
              "x_hi", "y_lo", "y_hi", "dt", "rigid", "run_v2", "flight_r", "map_w", "map_h",
              "blind_cos")
"""Slots of :func:`observe`'s constants (the run's :class:`~herdphys.engine.run_metrics.Metrics`
fills them)."""


@njit(cache=True)
def observe(positions: np.ndarray, velocities: np.ndarray, m: int,
            path_points: np.ndarray, path_cum: np.ndarray,
            kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray, offsets: np.ndarray,
            params: np.ndarray, marks: np.ndarray, ints: np.ndarray, floats: np.ndarray,
            telemetry: np.ndarray, slots: np.ndarray, flags: np.ndarray,
            commands: np.ndarray, events: np.ndarray, evader: np.ndarray,
            radii: np.ndarray, heading: np.ndarray) -> int:
    """One step's observation and metric update, in one compiled call.

    ``params`` is laid out by ``PARAM`` (a goal radius < 0: no goal; a cow radius < 0: no
    touches, as in paper mode). ``marks`` (2, m, k) says which cows were inside and touching
    which region (``MARK``). ``floats`` is the tally laid out by ``SLOT``, ending with the
    telemetry sums and then each region's closest approach of the herd centre; ``ints`` the
    per-region table laid out by ``ROW``. ``slots`` are the followers' offsets from the leader
    (rigid formation), ``flags`` which robots were blocked, speed-limited and turn-limited
    (:attr:`herdphys.model.state.SimState.robot_flags`), ``commands`` the robots' commands of
    the step, ``events`` the contact sensor's tally of the step (:mod:`herdphys.engine.contacts`),
    ``evader`` which cows fear the robots (a flight radius < 0: none does), ``radii`` and
    ``heading`` each cow's flight-zone radius and heading
    (:class:`~herdphys.model.perception.Perception`).
    The arguments are packed because passing an array to a compiled function costs about 0.1
    us, a lot at 30 cows.
    Returns OK, GOAL or a fault (NOT_FINITE, TOO_FAST, FAR_AWAY).
    """
    cow_v2 = params[PARAM.cow_v2]
    robot_v2 = params[PARAM.robot_v2]
    dt = params[PARAM.dt]
    run_v2 = params[PARAM.run_v2]
    fastest = 0.0
    running = 0
    map_w = params[PARAM.map_w]
    map_h = params[PARAM.map_h]
    cows_out = 0
    robots_out = 0
    farthest = 0.0
    for i in range(positions.shape[0]):
        x = positions[i, 0]
        y = positions[i, 1]
        vx = velocities[i, 0]
        vy = velocities[i, 1]
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(vx)
                and math.isfinite(vy)):
            return NOT_FINITE
        v2 = vx * vx + vy * vy
        if i < m:
            if v2 > cow_v2:
                return TOO_FAST
            if v2 > fastest:
                fastest = v2
            if v2 > run_v2:
                running += 1
        elif v2 > robot_v2:
            return TOO_FAST
        if (x < params[PARAM.x_lo] or x > params[PARAM.x_hi] or y < params[PARAM.y_lo]
                or y > params[PARAM.y_hi]):
            return FAR_AWAY
        if x < 0.0 or x > map_w or y < 0.0 or y > map_h:
            if i < m:
                cows_out += 1
                ox = max(-x, x - map_w, 0.0)
                oy = max(-y, y - map_h, 0.0)
                out = math.sqrt(ox * ox + oy * oy)
                if out > farthest:
                    farthest = out
            else:
                robots_out += 1
    sx = 0.0
    sy = 0.0
    for i in range(m):
        sx += positions[i, 0]
        sy += positions[i, 1]
    cx = sx / m
    cy = sy / m
    floats[SLOT.center_x] = cx
    floats[SLOT.center_y] = cy
    floats[SLOT.observed_steps] += 1.0
    if fastest > floats[SLOT.max_cow_speed]:
        floats[SLOT.max_cow_speed] = fastest
    floats[SLOT.cow_running_seconds] += running * dt
    floats[SLOT.cows_outside_map_seconds] += cows_out * dt
    floats[SLOT.robot_outside_map_seconds] += robots_out * dt
    if farthest > floats[SLOT.max_outside_map_distance]:
        floats[SLOT.max_outside_map_distance] = farthest
    flight_r = params[PARAM.flight_r]
    if flight_r > 0.0 and positions.shape[0] > m:
        robots = positions[m:]
        inside = 0
        deep = 0
        blind = 0
        pressure = 0.0
        blind_cos = params[PARAM.blind_cos]
        for i in range(m):
            if evader[i]:
                depth, _, _, deepest, unseen = cow_zone(
                    positions[i, 0], positions[i, 1], heading[i, 0], heading[i, 1], robots,
                    radii[i], 0.0, False, blind_cos)
                if depth > 0.0:
                    inside += 1
                    pressure += depth
                if deepest > 0.5:
                    deep += 1
                if unseen:
                    blind += 1
        floats[SLOT.cow_flight_seconds] += inside * dt
        floats[SLOT.herd_pressure_mean] += pressure / m
        floats[SLOT.cow_deep_flight_seconds] += deep * dt
        floats[SLOT.blind_spot_seconds] += blind * dt
    for k in range(telemetry.shape[0]):
        floats[TELEMETRY + k] += telemetry[k]

    if path_points.shape[0] >= 2:
        dev, s_herd = project(path_points, path_cum, cx, cy)
        floats[SLOT.deviation_now] = dev
        if dev > floats[SLOT.max_path_deviation]:
            floats[SLOT.max_path_deviation] = dev
        if dev > params[PARAM.bound]:
            floats[SLOT.fraction_outside_bounds] += 1.0
        if positions.shape[0] > m:
            _, s_leader = project(path_points, path_cum, positions[m, 0], positions[m, 1])
            floats[SLOT.lead_now] = s_leader - s_herd
            floats[SLOT.mean_lead_distance] += s_leader - s_herd

    n = positions.shape[0] - m
    if params[PARAM.rigid] > 0.0 and n > 1:
        err = 0.0
        for i in range(1, n):
            dx = positions[m + i, 0] - positions[m, 0] - slots[i, 0]
            dy = positions[m + i, 1] - positions[m, 1] - slots[i, 1]
            err += math.sqrt(dx * dx + dy * dy)
        floats[SLOT.formation_error_now] = err / (n - 1)
        floats[SLOT.formation_error_mean] += err / (n - 1)
    if n > 0:
        if flags[BLOCKED, 0]:
            floats[SLOT.leader_blocked_seconds] += dt
        for i in range(n):
            if flags[BLOCKED, i]:
                floats[SLOT.robot_blocked_seconds] += dt
        # Where the leader's command would have taken it from where it was.
        lx = positions[m, 0]
        ly = positions[m, 1]
        ex = lx - (floats[SLOT.leader_x_before] + commands[0, 0] * dt)
        ey = ly - (floats[SLOT.leader_y_before] + commands[0, 1] * dt)
        miss = math.sqrt(ex * ex + ey * ey)
        floats[SLOT.tracking_error_mean] += miss
        if miss > floats[SLOT.tracking_error_max]:
            floats[SLOT.tracking_error_max] = miss
        floats[SLOT.leader_x_before] = lx
        floats[SLOT.leader_y_before] = ly
        if flags[SPEED_LIMITED_FLAG, 0]:
            floats[SLOT.leader_speed_limited_seconds] += dt
        if flags[TURN_LIMITED_FLAG, 0]:
            floats[SLOT.leader_turn_limited_seconds] += dt
    floats[SLOT.robot_cow_contacts] += events[BEGUN_ROBOT_COW]
    floats[SLOT.robot_cow_strikes] += events[STRIKES]
    floats[SLOT.robot_cow_strikes_commanded] += events[COMMANDED_STRIKES]
    floats[SLOT.robot_fence_contacts] += events[BEGUN_ROBOT_FENCE]
    floats[SLOT.cow_fence_seconds] += events[COWS_ON_FENCES] * dt
    floats[SLOT.robot_cow_impulse_total] += events[PUSH]
    if events[IMPACT_MAX] > floats[SLOT.robot_cow_impulse_max]:
        floats[SLOT.robot_cow_impulse_max] = events[IMPACT_MAX]

    n_regions = kinds.shape[0]
    cow_r = params[PARAM.cow_r]
    for k in range(n_regions):
        ints[ROW.counts, k] = 0
    for i in range(m):
        x = positions[i, 0]
        y = positions[i, 1]
        for k in range(n_regions):
            if kinds[k] == CIRCLE:
                # Inline the common case: a compiled call per cow and region costs more than
                # the test itself.
                dx = x - circles[k, 0]
                dy = y - circles[k, 1]
                d2 = dx * dx + dy * dy
                r = circles[k, 2]
                now_in = d2 < r * r
                now_touching = cow_r >= 0.0 and d2 < (r + cow_r) * (r + cow_r)
            else:
                now_in = region_contains(kinds, circles, verts, offsets, k, x, y)
                now_touching = cow_r >= 0.0 and (
                    now_in or region_distance(kinds, circles, verts, offsets, k, x, y) < cow_r)
            if now_in:
                ints[ROW.counts, k] += 1
                if marks[MARK.inside, i, k] == 0:
                    ints[ROW.entries, k] += 1
                marks[MARK.inside, i, k] = 1
            else:
                marks[MARK.inside, i, k] = 0
            if now_touching:
                if marks[MARK.touching, i, k] == 0:
                    ints[ROW.touches, k] += 1
                marks[MARK.touching, i, k] = 1
            else:
                marks[MARK.touching, i, k] = 0
    closest = TELEMETRY + telemetry.shape[0]
    for k in range(n_regions):
        ints[ROW.inside_steps, k] += ints[ROW.counts, k]
        gap = region_distance(kinds, circles, verts, offsets, k, cx, cy)
        if gap < floats[closest + k]:
            floats[closest + k] = gap

    if params[PARAM.goal_r] >= 0.0:
        dx = cx - params[PARAM.goal_x]
        dy = cy - params[PARAM.goal_y]
        if dx * dx + dy * dy < params[PARAM.goal_r] * params[PARAM.goal_r]:
            return GOAL
    return OK


class Tally:
    """The buffers :func:`observe` updates, and the run's other running values, by name: what
    the shipped reporters read (and a plugin's may: ``state.metrics``)."""

    def __init__(self, world: World, state: SimState, telemetry_names: tuple[str, ...],
                 rigid: bool, contact: bool) -> None:
        geometry = state.geometry
        self.state = state
        self.danger_names = geometry.regions.names
        self.has_path = geometry.path is not None
        self.has_leader = state.n > 0
        self.followers = max(state.n - 1, 0)
        self.rigid = rigid
        self.telemetry_names = telemetry_names
        self.dt = world.time.dt
        self.contact = contact
        k = len(self.danger_names)
        self.marks = np.zeros((len(MARK), state.m, k), dtype=np.uint8)
        self.ints = np.zeros((len(ROW), k), dtype=np.int64)
        t = len(telemetry_names)
        self.floats = np.zeros(TELEMETRY + t + k)
        self.floats[TELEMETRY + t:] = np.inf
        self.center = self.floats[SLOT.center_x:SLOT.center_y + 1]
        self.counts = self.ints[ROW.counts]
        self.entries = self.ints[ROW.entries]
        self.inside_steps = self.ints[ROW.inside_steps]
        self.touches = self.ints[ROW.touches]
        self.telemetry_sums = self.floats[TELEMETRY:TELEMETRY + t]
        self.closest_approach = self.floats[TELEMETRY + t:]
        self.min_cow_distance = math.inf
        """The closest pair of cows so far (the herd-force pass measures it)."""
        self.time_to_goal: float | None = None
        self.split: HerdSplit | None = HerdSplit.from_world(world)
        """Whether the herd holds together (:mod:`herdphys.model.split`), observed every
        ``split_every`` steps (the recording's), as the metric is defined; on its grid it
        costs a small share of a step at any herd size (docs/scale.md)."""
        self.split_every = world.output.record_every

    @property
    def deviation_now(self) -> float:
        return float(self.floats[SLOT.deviation_now])

    @property
    def lead_now(self) -> float:
        return float(self.floats[SLOT.lead_now])

    @property
    def formation_error_now(self) -> float:
        return float(self.floats[SLOT.formation_error_now])

    @property
    def strikes_so_far(self) -> int:
        return int(self.floats[SLOT.robot_cow_strikes])

    @property
    def flight_so_far(self) -> float:
        return float(self.floats[SLOT.cow_flight_seconds])

    @property
    def leader_blocked_so_far(self) -> float:
        return float(self.floats[SLOT.leader_blocked_seconds])

    @property
    def observed_steps(self) -> float:
        return max(float(self.floats[SLOT.observed_steps]), 1.0)

    def clear_sums(self) -> None:
        """Zero what accumulates over steps (the start state is observed, not counted)."""
        self.ints[ROW.entries:] = 0
        self.floats[FIRST_SUM:TELEMETRY + len(self.telemetry_names)] = 0.0
