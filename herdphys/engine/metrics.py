"""What a run measured: one :class:`Metrics` per run, updated once per step, nowhere else.

The simulation hands :meth:`Metrics.update` each step's facts (the state after the bodies moved,
the closest pair of cows from the herd-force pass, the contact sensor's events, which robots were
blocked) and the compiled :func:`observe` turns them into the accumulators below. What
``metrics.json`` reports is declared once, as named :data:`REPORTERS` (key, label, unit,
meaning and how to read it off the accumulators): the summary, the terminal table and the docs'
table come from that list.

Definitions (per simulation step, after the bodies moved):

* ``max_path_deviation``: the largest distance of the herd centre from the path (m);
  ``fraction_outside_bounds``: the share of steps with that distance above the bound ``d``.
* ``mean_lead_distance``: the mean of ``s(leader) - s(herd centre)``, both projected to their
  nearest path point, ``s`` the arc length: how far ahead the leader scouts (m).
* ``danger.<name>.entries``: times a cow's centre went from outside to inside the region;
  ``cow_seconds``: time cows' centres spent inside, summed over cows; ``closest_approach``:
  the smallest distance of the herd centre from the region (0 inside); ``touches`` (contact
  mode): times a cow's body began to overlap the region (its centre closer than its radius).
* ``min_cow_distance``: the smallest centre distance between two cows in any step's state.
* ``reached_goal`` / ``time_to_goal``: whether and when the herd centre entered the goal.
* Contact mode (0 in paper mode, where nothing touches; see :mod:`herdphys.engine.contacts` for when
  a contact begins and how closing speed is measured): ``robot_cow_contacts`` robot-cow
  contacts begun; ``robot_cow_strikes`` those begun with the robot moving toward the cow
  faster than ``metrics.strike_speed``; ``robot_cow_impulse_max`` the impact impulse of the
  hardest of them and ``robot_cow_impulse_total`` the robots' push on cows summed over the
  run (N s);
  ``robot_fence_contacts`` robot-fence contacts
  begun; ``cow_fence_seconds`` cow-seconds in contact with a fence; ``leader_blocked_seconds``
  (and ``robot_blocked_seconds``, summed over robots) the time a robot achieved less than
  ``metrics.blocked_ratio`` of the velocity its drive would have reached without contacts.
* ``formation_error_mean``: the followers' mean distance from their formation slots (the
  leader's position plus their starting offset; ``rigid`` formation only, else null).
* ``tracking_error_mean`` / ``tracking_error_max``: the leader's distance, after each step,
  from where its command would have taken it, ``|p' - (p + u dt)|`` (m): 0 for the paper's
  ideal robots, the cost of a drive's limits, of contacts and of a unicycle's heading
  otherwise (:mod:`herdphys.model.unicycle`).
* ``leader_speed_limited_seconds`` / ``leader_turn_limited_seconds``: the time the leader's
  command asked for more than its top speed (``drive.max_speed`` in contact mode, the terrain's
  share of it, a unicycle's ``max_speed``) or, for a unicycle, its turn rate.

Per-step values a controller exposes (its gain, say) are averaged as ``mean_<name>``.

A state that stops being physical ends the run as a fault: a non-finite position or velocity,
a cow faster than ``MAX_COW_SPEED``, a robot faster than ten times ``robots.drive.max_speed`` or
than crossing the map's diagonal in one step (paper-mode robots are ideal integrators: Method
3's leader may jump across the herd when the field turns), or a body farther outside the map
than ``FAR_OUTSIDE`` map sizes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from herdphys.engine.contacts import (
    BEGUN_ROBOT_COW,
    BEGUN_ROBOT_FENCE,
    COWS_ON_FENCES,
    IMPACT_MAX,
    N_EVENTS,
    PUSH,
    STRIKES,
)
from herdphys.model.geometry import CIRCLE, project, region_contains, region_distance
from herdphys.model.kernels import njit
from herdphys.model.split import HerdSplit
from herdphys.model.state import BLOCKED
from herdphys.model.state import SPEED_LIMITED as SPEED_LIMITED_FLAG
from herdphys.model.state import TURN_LIMITED as TURN_LIMITED_FLAG
from herdphys.schema.world import FAR_OUTSIDE as FAR_OUTSIDE  # validation refuses a start beyond

OK = 0
GOAL = 1
NOT_FINITE = -1
TOO_FAST = -2
FAR_AWAY = -3

MAX_COW_SPEED = 50.0
"""m/s: a cow running flat out makes about 11; the herd model's noise gives about 0.3."""

# Slots of the float accumulator (names for the views in Metrics).
CENTER = slice(0, 2)
NOW_DEVIATION = 2
NOW_LEAD = 3
NOW_FORMATION = 4
LEADER_BEFORE = 5            # and 6: the leader's position at the observation before
MAX_DEVIATION = 7
STEPS_OUTSIDE = 8
LEAD_SUM = 9
STEPS = 10
FORMATION_SUM = 11
LEADER_BLOCKED = 12
ROBOTS_BLOCKED = 13
IMPULSE_TOTAL = 14
IMPULSE_MAX = 15
COW_FENCE_SECONDS = 16
ROBOT_COW_CONTACTS = 17      # counts, kept as floats (exact to 2**53)
ROBOT_COW_STRIKES = 18
ROBOT_FENCE_CONTACTS = 19
TRACKING_SUM = 20
TRACKING_MAX = 21
SPEED_LIMITED = 22
TURN_LIMITED = 23
TELEMETRY = 24
FIRST_SUM = MAX_DEVIATION   # floats[FIRST_SUM:TELEMETRY + t] accumulate over steps
# Rows of the integer accumulator, one column per danger region.
COUNTS, ENTRIES, INSIDE_STEPS, TOUCHES = 0, 1, 2, 3
# Planes of the per-cow marks: whether each cow is inside / touching each region.
INSIDE, TOUCHING = 0, 1
# Slots of observe's params.
P_BOUND, P_GOAL_X, P_GOAL_Y, P_GOAL_R, P_COW_R, P_COW_V2, P_ROBOT_V2 = 0, 1, 2, 3, 4, 5, 6
P_X_LO, P_X_HI, P_Y_LO, P_Y_HI, P_DT, P_RIGID = 7, 8, 9, 10, 11, 12
N_PARAMS = 13


@njit(cache=True)
def observe(positions: np.ndarray, velocities: np.ndarray, m: int,
            path_points: np.ndarray, path_cum: np.ndarray,
            kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray, offsets: np.ndarray,
            params: np.ndarray, marks: np.ndarray, ints: np.ndarray, floats: np.ndarray,
            telemetry: np.ndarray, slots: np.ndarray, flags: np.ndarray,
            commands: np.ndarray, events: np.ndarray) -> int:
    """One step's observation and metric update, in one compiled call.

    ``params`` is laid out by the ``P_*`` slots (a goal radius < 0: no goal; a cow radius < 0:
    no touches, as in paper mode). ``marks`` (2, m, k) says which cows were inside and
    touching which region. ``floats`` and ``ints`` are the accumulators laid out by the slot
    constants; ``floats`` ends with the telemetry sums and then each region's closest approach
    of the herd centre. ``slots`` are the followers' offsets from the leader (rigid
    formation), ``flags`` which robots were blocked, speed-limited and turn-limited
    (:attr:`herdphys.model.state.SimState.robot_flags`), ``commands`` the robots' commands of the
    step, ``events`` the contact sensor's tally of the step (:mod:`herdphys.engine.contacts`). The
    arguments are packed because passing an array to a compiled function costs about 0.1 us,
    a lot at 30 cows.
    Returns OK, GOAL or a fault (NOT_FINITE, TOO_FAST, FAR_AWAY).
    """
    cow_v2 = params[P_COW_V2]
    robot_v2 = params[P_ROBOT_V2]
    for i in range(positions.shape[0]):
        x = positions[i, 0]
        y = positions[i, 1]
        vx = velocities[i, 0]
        vy = velocities[i, 1]
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(vx)
                and math.isfinite(vy)):
            return NOT_FINITE
        if vx * vx + vy * vy > (cow_v2 if i < m else robot_v2):
            return TOO_FAST
        if x < params[P_X_LO] or x > params[P_X_HI] or y < params[P_Y_LO] or y > params[P_Y_HI]:
            return FAR_AWAY
    dt = params[P_DT]
    sx = 0.0
    sy = 0.0
    for i in range(m):
        sx += positions[i, 0]
        sy += positions[i, 1]
    cx = sx / m
    cy = sy / m
    floats[0] = cx
    floats[1] = cy
    floats[STEPS] += 1.0
    for k in range(telemetry.shape[0]):
        floats[TELEMETRY + k] += telemetry[k]

    if path_points.shape[0] >= 2:
        dev, s_herd = project(path_points, path_cum, cx, cy)
        floats[NOW_DEVIATION] = dev
        if dev > floats[MAX_DEVIATION]:
            floats[MAX_DEVIATION] = dev
        if dev > params[P_BOUND]:
            floats[STEPS_OUTSIDE] += 1.0
        if positions.shape[0] > m:
            _, s_leader = project(path_points, path_cum, positions[m, 0], positions[m, 1])
            floats[NOW_LEAD] = s_leader - s_herd
            floats[LEAD_SUM] += s_leader - s_herd

    n = positions.shape[0] - m
    if params[P_RIGID] > 0.0 and n > 1:
        err = 0.0
        for i in range(1, n):
            dx = positions[m + i, 0] - positions[m, 0] - slots[i, 0]
            dy = positions[m + i, 1] - positions[m, 1] - slots[i, 1]
            err += math.sqrt(dx * dx + dy * dy)
        floats[NOW_FORMATION] = err / (n - 1)
        floats[FORMATION_SUM] += err / (n - 1)
    if n > 0:
        if flags[BLOCKED, 0]:
            floats[LEADER_BLOCKED] += dt
        for i in range(n):
            if flags[BLOCKED, i]:
                floats[ROBOTS_BLOCKED] += dt
        # Where the leader's command would have taken it from where it was.
        lx = positions[m, 0]
        ly = positions[m, 1]
        ex = lx - (floats[LEADER_BEFORE] + commands[0, 0] * dt)
        ey = ly - (floats[LEADER_BEFORE + 1] + commands[0, 1] * dt)
        miss = math.sqrt(ex * ex + ey * ey)
        floats[TRACKING_SUM] += miss
        if miss > floats[TRACKING_MAX]:
            floats[TRACKING_MAX] = miss
        floats[LEADER_BEFORE] = lx
        floats[LEADER_BEFORE + 1] = ly
        if flags[SPEED_LIMITED_FLAG, 0]:
            floats[SPEED_LIMITED] += dt
        if flags[TURN_LIMITED_FLAG, 0]:
            floats[TURN_LIMITED] += dt
    floats[ROBOT_COW_CONTACTS] += events[BEGUN_ROBOT_COW]
    floats[ROBOT_COW_STRIKES] += events[STRIKES]
    floats[ROBOT_FENCE_CONTACTS] += events[BEGUN_ROBOT_FENCE]
    floats[COW_FENCE_SECONDS] += events[COWS_ON_FENCES] * dt
    floats[IMPULSE_TOTAL] += events[PUSH]
    if events[IMPACT_MAX] > floats[IMPULSE_MAX]:
        floats[IMPULSE_MAX] = events[IMPACT_MAX]

    n_regions = kinds.shape[0]
    cow_r = params[P_COW_R]
    for k in range(n_regions):
        ints[COUNTS, k] = 0
    for i in range(m):
        x = positions[i, 0]
        y = positions[i, 1]
        for k in range(n_regions):
            if kinds[k] == CIRCLE:
                # Inline the common case: a compiled call per cow and region costs ~25 ns.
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
                ints[COUNTS, k] += 1
                if marks[INSIDE, i, k] == 0:
                    ints[ENTRIES, k] += 1
                marks[INSIDE, i, k] = 1
            else:
                marks[INSIDE, i, k] = 0
            if now_touching:
                if marks[TOUCHING, i, k] == 0:
                    ints[TOUCHES, k] += 1
                marks[TOUCHING, i, k] = 1
            else:
                marks[TOUCHING, i, k] = 0
    closest = TELEMETRY + telemetry.shape[0]
    for k in range(n_regions):
        ints[INSIDE_STEPS, k] += ints[COUNTS, k]
        gap = region_distance(kinds, circles, verts, offsets, k, cx, cy)
        if gap < floats[closest + k]:
            floats[closest + k] = gap

    if params[P_GOAL_R] >= 0.0:
        dx = cx - params[P_GOAL_X]
        dy = cy - params[P_GOAL_Y]
        if dx * dx + dy * dy < params[P_GOAL_R] * params[P_GOAL_R]:
            return GOAL
    return OK


class Metrics:
    """Per-step accumulators and the summary written to ``metrics.json``.

    The accumulators are packed arrays the compiled :func:`observe` updates; the named
    attributes (``center``, ``entries``, ...) are views into them.
    """

    def __init__(self, danger_names: tuple[str, ...], cows: int, robots: int, has_path: bool,
                 telemetry_names: tuple[str, ...], dt: float, contact: bool, rigid: bool,
                 split: HerdSplit | None = None, split_every: int = 1) -> None:
        self.danger_names = danger_names
        self.has_path = has_path
        self.has_leader = robots > 0
        self.followers = max(robots - 1, 0)
        self.rigid = rigid
        self.telemetry_names = telemetry_names
        self.dt = dt
        self.contact = contact
        k = len(danger_names)
        self.marks = np.zeros((2, cows, k), dtype=np.uint8)
        self.ints = np.zeros((4, k), dtype=np.int64)
        self.no_events = np.zeros(N_EVENTS)
        """The contact events of a mode where nothing touches."""
        t = len(telemetry_names)
        self.floats = np.zeros(TELEMETRY + t + k)
        self.floats[TELEMETRY + t:] = np.inf
        self.center = self.floats[CENTER]
        self.counts = self.ints[COUNTS]
        self.entries = self.ints[ENTRIES]
        self.inside_steps = self.ints[INSIDE_STEPS]
        self.touches = self.ints[TOUCHES]
        self.telemetry_sums = self.floats[TELEMETRY:TELEMETRY + t]
        self.closest_approach = self.floats[TELEMETRY + t:]
        self.min_cow_distance = math.inf
        self.time_to_goal: float | None = None
        self.split = split
        """Whether the herd holds together (:mod:`herdphys.model.split`), observed every
        ``split_every`` steps: grouping the cows costs about a herd-force pass."""
        self.split_every = split_every

    @property
    def deviation_now(self) -> float:
        return float(self.floats[NOW_DEVIATION])

    @property
    def lead_now(self) -> float:
        return float(self.floats[NOW_LEAD])

    @property
    def formation_error_now(self) -> float:
        return float(self.floats[NOW_FORMATION])

    @property
    def strikes_so_far(self) -> int:
        return int(self.floats[ROBOT_COW_STRIKES])

    @property
    def leader_blocked_so_far(self) -> float:
        return float(self.floats[LEADER_BLOCKED])

    @property
    def observed_steps(self) -> float:
        return max(float(self.floats[STEPS]), 1.0)

    def clear_counts(self) -> None:
        """Zero what accumulates over steps (the start state is observed, not counted)."""
        self.ints[ENTRIES:] = 0
        self.floats[FIRST_SUM:TELEMETRY + len(self.telemetry_names)] = 0.0

    def see_herd(self, step: int, cows: np.ndarray) -> None:
        """The herd's grouping, every ``split_every`` steps (the simulation calls it)."""
        if self.split is not None and step % self.split_every == 0:
            self.split.observe(cows, self.split_every * self.dt)

    def see_closest_cows(self, distance: float) -> None:
        """The closest pair of cows of a state (the herd-force pass measures it)."""
        if distance < self.min_cow_distance:
            self.min_cow_distance = distance

    def reach_goal(self, t: float) -> None:
        if self.time_to_goal is None:
            self.time_to_goal = t

    def summary(self, steps: int, sim_time: float, wall_time: float, complete: bool,
                timed: tuple[float, int] | None = None) -> dict[str, Any]:
        """``metrics.json``: ``timed`` is (seconds, steps) of the loop after its first step,
        which ``steps_per_second`` is measured on (the first step loads the kernels)."""
        danger: dict[str, dict[str, Any]] = {}
        for k, name in enumerate(self.danger_names):
            danger[name] = {
                "entries": int(self.entries[k]),
                "cow_seconds": float(self.inside_steps[k] * self.dt),
                "closest_approach": float(self.closest_approach[k]),
            }
            if self.contact:
                danger[name]["touches"] = int(self.touches[k])
        reported = {r.key: r.value(self) for r in REPORTERS}
        out: dict[str, Any] = {
            "reached_goal": reported.pop("reached_goal"),
            "time_to_goal": reported.pop("time_to_goal"),
            "steps": steps,
            "sim_time": sim_time,
        }
        for key in ("max_path_deviation", "fraction_outside_bounds", "mean_lead_distance"):
            out[key] = reported.pop(key)
        out["danger"] = danger
        out.update(reported)
        for k, name in enumerate(self.telemetry_names):
            out[f"mean_{name}"] = float(self.telemetry_sums[k] / self.observed_steps)
        out["wall_time_s"] = wall_time
        seconds, timed_steps = timed if timed is not None and timed[1] > 0 else (wall_time, steps)
        out["steps_per_second"] = timed_steps / seconds if seconds > 0 else None
        out["complete"] = complete
        return out


@dataclass(frozen=True)
class Reporter:
    """One number of ``metrics.json``: its key, how it reads in the terminal, and its value."""

    key: str
    label: str
    unit: str
    meaning: str
    value: Callable[[Metrics], Any]
    terminal: bool = True
    """Whether the run's summary in the terminal shows it."""


def _per_step(slot: int, needs: str = "") -> Callable[[Metrics], float | None]:
    def value(mx: Metrics) -> float | None:
        if (needs == "path" and not mx.has_path) or (needs == "lead" and not (
                mx.has_path and mx.has_leader)):
            return None
        return float(mx.floats[slot] / mx.observed_steps)
    return value


def _float(slot: int) -> Callable[[Metrics], float]:
    return lambda mx: float(mx.floats[slot])


def _split(mx: Metrics, key: str) -> Any:
    return mx.split.summary()[key] if mx.split is not None else None


def _count(slot: int) -> Callable[[Metrics], int]:
    return lambda mx: int(mx.floats[slot])


REPORTERS: tuple[Reporter, ...] = (
    Reporter("reached_goal", "reached goal", "", "the herd centre entered the goal circle",
             lambda mx: mx.time_to_goal is not None),
    Reporter("time_to_goal", "time to goal", " s", "when it did (s), or null",
             lambda mx: mx.time_to_goal),
    Reporter("max_path_deviation", "max path deviation", " m",
             "largest distance of the herd centre from the path (m)",
             lambda mx: float(mx.floats[MAX_DEVIATION]) if mx.has_path else None),
    Reporter("fraction_outside_bounds", "fraction outside bounds", "",
             "share of steps with that distance above the bound d",
             _per_step(STEPS_OUTSIDE, "path")),
    Reporter("mean_lead_distance", "mean lead distance", " m",
             "mean of s(leader) - s(herd centre), arc lengths of their nearest path points (m)",
             _per_step(LEAD_SUM, "lead")),
    Reporter("danger_entries", "danger entries", "",
             "times a cow's centre went from outside to inside a region, over all regions",
             lambda mx: int(mx.entries.sum()), terminal=False),
    Reporter("danger_cow_seconds", "danger cow seconds", " cow s",
             "time cows' centres spent inside regions, summed over cows and regions",
             lambda mx: float(mx.inside_steps.sum() * mx.dt), terminal=False),
    Reporter("min_cow_distance", "min cow distance", " m",
             "closest pair of cow centres seen (m)",
             lambda mx: (float(mx.min_cow_distance) if math.isfinite(mx.min_cow_distance)
                         else None)),
    Reporter("cows_left_behind", "cows left behind", "",
             "most cows apart from the main group at once for as long as the herd takes to "
             "walk its radius (herdphys/model/split.py; 0: the herd held together)",
             lambda mx: _split(mx, "cows_left_behind")),
    Reporter("longest_apart", "longest apart", " s",
             "the longest time one cow was apart from the main group (s)",
             lambda mx: _split(mx, "longest_apart")),
    Reporter("cows_apart_at_end", "cows apart at end", "",
             "cows apart from the main group in the last observed state",
             lambda mx: _split(mx, "cows_apart_at_end"), terminal=False),
    Reporter("formation_error_mean", "formation error", " m",
             "followers' mean distance from their formation slots (rigid formation, m)",
             lambda mx: (float(mx.floats[FORMATION_SUM] / mx.observed_steps)
                         if mx.rigid and mx.followers else None)),
    Reporter("robot_cow_contacts", "robot-cow contacts", "",
             "robot-cow contacts begun (contact mode)", _count(ROBOT_COW_CONTACTS)),
    Reporter("robot_cow_strikes", "robot-cow strikes", "",
             "of those, begun with the robot moving at the cow faster than "
             "metrics.strike_speed",
             _count(ROBOT_COW_STRIKES)),
    Reporter("robot_cow_impulse_max", "robot-cow impulse max", " N s",
             "impact impulse of the hardest robot-cow contact begun (N s)",
             _float(IMPULSE_MAX)),
    Reporter("robot_cow_impulse_total", "robot-cow impulse total", " N s",
             "the robots' push on cows, summed over the run (N s)", _float(IMPULSE_TOTAL)),
    Reporter("robot_fence_contacts", "robot-fence contacts", "",
             "robot-fence contacts begun", _count(ROBOT_FENCE_CONTACTS)),
    Reporter("cow_fence_seconds", "cow-fence contact", " cow s",
             "cow-seconds in contact with a fence", _float(COW_FENCE_SECONDS)),
    Reporter("leader_blocked_seconds", "leader blocked", " s",
             "time the leader got less than metrics.blocked_ratio of its free velocity (s)",
             _float(LEADER_BLOCKED)),
    Reporter("robot_blocked_seconds", "robots blocked", " robot s",
             "the same summed over every robot (robot s)", _float(ROBOTS_BLOCKED),
             terminal=False),
    Reporter("tracking_error_mean", "tracking error", " m",
             "the leader's mean distance from where its command would have taken it in a "
             "step, |p' - (p + u dt)| (m)",
             lambda mx: (float(mx.floats[TRACKING_SUM] / mx.observed_steps)
                         if mx.has_leader else None)),
    Reporter("tracking_error_max", "tracking error max", " m",
             "the largest such distance (m)",
             lambda mx: float(mx.floats[TRACKING_MAX]) if mx.has_leader else None,
             terminal=False),
    Reporter("leader_speed_limited_seconds", "leader at speed limit", " s",
             "time the leader's command asked for more than its top speed (s)",
             _float(SPEED_LIMITED)),
    Reporter("leader_turn_limited_seconds", "leader at turn limit", " s",
             "time the leader's command asked for more than its turn rate (unicycles, s)",
             _float(TURN_LIMITED)),
)
CONTACT_REPORTERS = frozenset(r.key for r in REPORTERS if r.key.startswith(
    ("robot_cow", "robot_fence", "cow_fence", "leader_blocked", "robot_blocked")))
"""The reporters that only contact mode can make non-zero (the terminal hides them in paper
mode)."""
