"""What a run measured: updated once per step, summarised in ``metrics.json``.

Definitions (all per simulation step, after the bodies moved):

* ``max_path_deviation``: the largest distance of the herd centre from the path (m).
* ``fraction_outside_bounds``: the share of steps with that distance above the bound ``d``.
* ``mean_lead_distance``: the mean of ``s(leader) - s(herd centre)``, both points projected to
  their nearest point on the path, ``s`` the arc length: how far ahead the leader scouts (m).
* ``danger.<name>.entries``: how many times a cow's centre went from outside to inside the
  region; ``cow_seconds``: the time cows' centres spent inside, summed over cows (cow s).
  ``closest_approach``: the smallest distance of the herd centre from the region (0 inside).
  ``touches`` (contact mode only): how many times a cow's body began to overlap the region,
  reported by the region's pymunk sensor.
* ``min_cow_distance``: the smallest centre distance between two cows seen in the run (m).
* ``reached_goal`` / ``time_to_goal``: whether and when the herd centre entered the goal circle.

Per-step values that a controller exposes (its gain, say) are averaged as ``mean_<name>``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from herdphys.geometry import CIRCLE, project, region_contains, region_distance

OK = 0
GOAL = 1
NOT_FINITE = -1

# Slots of the float accumulator the kernel fills (names for the views in Metrics).
CENTER = slice(0, 2)
NOW_DEVIATION = 2
NOW_LEAD = 3
MAX_DEVIATION = 4
STEPS_OUTSIDE = 5
LEAD_SUM = 6
STEPS = 7
TELEMETRY = 8
# Rows of the integer accumulator, one column per danger region.
COUNTS, ENTRIES, INSIDE_STEPS = 0, 1, 2


@njit(cache=True)
def observe(positions: np.ndarray, velocities: np.ndarray, m: int,
            path_points: np.ndarray, path_cum: np.ndarray,
            kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray, offsets: np.ndarray,
            params: np.ndarray, inside: np.ndarray, ints: np.ndarray, floats: np.ndarray,
            telemetry: np.ndarray) -> int:
    """One step's observation and metric update, in one compiled call.

    ``params`` is [bound, goal x, goal y, goal radius] (radius < 0: no goal). ``floats`` and
    ``ints`` are the accumulators laid out by the slot constants above; ``floats`` ends with
    the telemetry sums and then each region's closest approach of the herd centre. The
    arguments are few and packed because passing an array to a compiled function costs about
    0.1 us, a lot at 30 cows.
    Returns OK, GOAL or NOT_FINITE.
    """
    for i in range(positions.shape[0]):
        if not (math.isfinite(positions[i, 0]) and math.isfinite(positions[i, 1])
                and math.isfinite(velocities[i, 0]) and math.isfinite(velocities[i, 1])):
            return NOT_FINITE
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
        if dev > params[0]:
            floats[STEPS_OUTSIDE] += 1.0
        if positions.shape[0] > m:
            _, s_leader = project(path_points, path_cum, positions[m, 0], positions[m, 1])
            floats[NOW_LEAD] = s_leader - s_herd
            floats[LEAD_SUM] += s_leader - s_herd

    n_regions = kinds.shape[0]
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
                now_in = dx * dx + dy * dy < circles[k, 2] * circles[k, 2]
            else:
                now_in = region_contains(kinds, circles, verts, offsets, k, x, y)
            if now_in:
                ints[COUNTS, k] += 1
                if inside[i, k] == 0:
                    ints[ENTRIES, k] += 1
                inside[i, k] = 1
            else:
                inside[i, k] = 0
    closest = TELEMETRY + telemetry.shape[0]
    for k in range(n_regions):
        ints[INSIDE_STEPS, k] += ints[COUNTS, k]
        gap = region_distance(kinds, circles, verts, offsets, k, cx, cy)
        if gap < floats[closest + k]:
            floats[closest + k] = gap

    if params[3] >= 0.0:
        dx = cx - params[1]
        dy = cy - params[2]
        if dx * dx + dy * dy < params[3] * params[3]:
            return GOAL
    return OK


class Metrics:
    """Per-step accumulators and the summary written to ``metrics.json``.

    The accumulators are two packed arrays the compiled :func:`observe` updates; the named
    attributes (``center``, ``entries``, ...) are views into them.
    """

    def __init__(self, danger_names: tuple[str, ...], cows: int, has_path: bool,
                 has_leader: bool, telemetry_names: tuple[str, ...], dt: float,
                 contact: bool) -> None:
        self.danger_names = danger_names
        self.has_path = has_path
        self.has_leader = has_leader
        self.telemetry_names = telemetry_names
        self.dt = dt
        self.contact = contact
        k = len(danger_names)
        self.inside = np.zeros((cows, k), dtype=np.uint8)
        self.ints = np.zeros((3, k), dtype=np.int64)
        t = len(telemetry_names)
        self.floats = np.zeros(TELEMETRY + t + k)
        self.floats[TELEMETRY + t:] = np.inf
        self.center = self.floats[CENTER]
        self.counts = self.ints[COUNTS]
        self.entries = self.ints[ENTRIES]
        self.inside_steps = self.ints[INSIDE_STEPS]
        self.telemetry_sums = self.floats[TELEMETRY:TELEMETRY + t]
        self.closest_approach = self.floats[TELEMETRY + t:]
        self.touches = np.zeros(k, dtype=np.int64)
        self.min_cow_distance = math.inf
        self.time_to_goal: float | None = None

    @property
    def deviation_now(self) -> float:
        return float(self.floats[NOW_DEVIATION])

    @property
    def lead_now(self) -> float:
        return float(self.floats[NOW_LEAD])

    def clear_counts(self) -> None:
        """Zero what accumulates over steps (the start state is observed, not counted)."""
        self.ints[ENTRIES:] = 0
        self.floats[MAX_DEVIATION:TELEMETRY + len(self.telemetry_names)] = 0.0

    def summary(self, steps: int, sim_time: float, wall_time: float,
                complete: bool) -> dict[str, Any]:
        f = self.floats
        observed = max(f[STEPS], 1.0)
        danger: dict[str, dict[str, Any]] = {}
        for k, name in enumerate(self.danger_names):
            danger[name] = {
                "entries": int(self.entries[k]),
                "cow_seconds": float(self.inside_steps[k] * self.dt),
                "closest_approach": float(self.closest_approach[k]),
            }
            if self.contact:
                danger[name]["touches"] = int(self.touches[k])
        out: dict[str, Any] = {
            "reached_goal": self.time_to_goal is not None,
            "time_to_goal": self.time_to_goal,
            "steps": steps,
            "sim_time": sim_time,
            "max_path_deviation": float(f[MAX_DEVIATION]) if self.has_path else None,
            "fraction_outside_bounds": (float(f[STEPS_OUTSIDE] / observed)
                                        if self.has_path else None),
            "mean_lead_distance": (float(f[LEAD_SUM] / observed)
                                   if self.has_path and self.has_leader else None),
            "danger": danger,
            "danger_entries": int(self.entries.sum()),
            "danger_cow_seconds": float(self.inside_steps.sum() * self.dt),
            "min_cow_distance": (float(self.min_cow_distance)
                                 if math.isfinite(self.min_cow_distance) else None),
        }
        for k, name in enumerate(self.telemetry_names):
            out[f"mean_{name}"] = float(self.telemetry_sums[k] / observed)
        out["wall_time_s"] = wall_time
        out["steps_per_second"] = steps / wall_time if wall_time > 0 else None
        out["complete"] = complete
        return out
