"""Numbers a study needs that ``metrics.json`` does not have, from a run's recorded rows.

``metrics.json`` is updated every step by the simulation; these are computed afterwards from the
rows a :class:`~herdphys.io.record.Recorder` kept (every ``output.record_every`` steps), so they
cost nothing during a run and can be recomputed from any saved ``trajectory.npz``:

* ``mean_separation``: the mean straight distance leader - herd centre (m), every method;
* ``turn_speed_ratio``: the leader's mean speed near the path's sharp turns over its mean speed
  on the straights (the paper's Fig. 10: Method 2's leader waits at the turns). Near: from 10 m
  before to 40 m past a turn of 60 degrees or more, by the arc length of the leader's nearest
  path point; straights: more than 60 m from every turn, past the first 100 m (where the leader
  starts close to the herd) and 20 m short of the end. None without a path or a sharp turn;
* ``herd_radius``: the mean distance of a cow from the herd centre (m), over cows and rows;
* ``nearest_neighbour``: the mean distance from a cow to its nearest cow (m);
* ``touch_share``: the share of rows in which two cows' centres are closer than a body
  diameter, ``2 * herd.radius`` (bodies touching, or point masses overlapping);
* ``overlap_share``: the share of rows in which two cows' centres are closer than a body
  radius: cows overlapping by more than half their width, which bodies cannot do;
* ``closest_approach``: the smallest over the danger regions of the herd centre's closest
  approach (m, 0 if it went inside), from ``metrics.json``.

``herd_radius``, ``nearest_neighbour``, ``touch_share`` and ``overlap_share`` are None for a
run that recorded only some of the cows (``output.record_cows``): the gaps between some of the
cows are not the herd's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from herdphys.model.geometry import Path
from herdphys.schema.world import World

SHARP_TURN_DEG = 60.0
BEFORE_TURN, AFTER_TURN = 10.0, 40.0
STRAIGHT_CLEARANCE, START_SKIP, END_SKIP = 60.0, 100.0, 20.0
_CHUNK = 256
"""Rows compared at once, at most: their pairs of cows are arrays of (rows, m, m)."""
_CHUNK_PAIRS = 1 << 22
"""Pairs of cows per block, at most (about 100 MB of arrays): fewer rows at once for a large
herd, whose every row has m^2 pairs (256 rows of 3 000 cows would need 37 GB); herds of up
to 128 cows keep blocks of 256 rows, and so the same sums."""


def trajectory_metrics(world: World, arrays: Mapping[str, np.ndarray],
                       metrics: Mapping[str, Any]) -> dict[str, float | None]:
    """The numbers above for one run (its world, recorded arrays and ``metrics.json``)."""
    cows = np.asarray(arrays["cows"], dtype=float)
    out: dict[str, float | None] = {
        "mean_separation": mean_separation(arrays),
        "turn_speed_ratio": turn_speed_ratio(world, arrays),
    }
    if world.output.record_cows == "all":
        out.update(herd_shape(cows, world.herd.radius))
    else:   # distances between some of the cows are not the herd's
        out.update(herd_shape(cows[:, :0], world.herd.radius))
    closest = [d["closest_approach"] for d in metrics.get("danger", {}).values()]
    out["closest_approach"] = float(min(closest)) if closest else None
    return out


def mean_separation(arrays: Mapping[str, np.ndarray]) -> float | None:
    robots = np.asarray(arrays["robots"], dtype=float)
    if robots.ndim != 3 or robots.shape[1] == 0 or not len(robots):
        return None
    gap = robots[:, 0] - np.asarray(arrays["herd_center"], dtype=float)
    return float(np.hypot(gap[:, 0], gap[:, 1]).mean())


def sharp_turns(path: Path, degrees: float = SHARP_TURN_DEG) -> np.ndarray:
    """Arc lengths of the interior waypoints where the heading turns by ``degrees`` or more."""
    seg = np.diff(path.points, axis=0)
    u, v = seg[:-1], seg[1:]
    angle = np.degrees(np.abs(np.arctan2(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0],
                                         np.sum(u * v, axis=1))))
    return path.cum[1:-1][angle >= degrees]


def turn_speed_ratio(world: World, arrays: Mapping[str, np.ndarray]) -> float | None:
    """The leader's mean speed near sharp turns over that on the straights (module docs)."""
    robots = np.asarray(arrays["robots"], dtype=float)
    if world.path is None or robots.ndim != 3 or robots.shape[1] == 0 or len(robots) < 2:
        return None
    path = Path.from_waypoints(world.path.waypoints, world.path.bound)
    turns = sharp_turns(path)
    if not len(turns):
        return None
    all_turns = path.cum[1:-1]
    s = np.array([path.project(p)[1] for p in robots[:, 0]])
    speed = np.hypot(*np.asarray(arrays["robot_velocities"], dtype=float)[:, 0].T)
    near = np.zeros(len(s), dtype=bool)
    for turn in turns:
        near |= (s > turn - BEFORE_TURN) & (s < turn + AFTER_TURN)
    far = (s > START_SKIP) & (s < path.length - END_SKIP)
    if len(all_turns):
        far &= np.abs(s[:, None] - all_turns[None, :]).min(axis=1) > STRAIGHT_CLEARANCE
    if not near.any() or not far.any():
        return None
    straight = float(speed[far].mean())
    return float(speed[near].mean()) / straight if straight > 0 else None


def herd_shape(cows: np.ndarray, radius: float) -> dict[str, float | None]:
    """``herd_radius``, ``nearest_neighbour``, ``touch_share`` and ``overlap_share`` of rows of
    cow positions, for cows of body ``radius``."""
    if cows.ndim != 3 or not len(cows) or cows.shape[1] < 2:
        return dict.fromkeys(("herd_radius", "nearest_neighbour", "touch_share",
                              "overlap_share"))
    centre = cows.mean(axis=1, keepdims=True)
    spread = float(np.hypot(*(cows - centre).transpose(2, 0, 1)).mean())
    nearest_sum = 0.0
    touching = overlapping = 0
    eye = np.eye(cows.shape[1], dtype=bool)
    chunk = max(1, min(_CHUNK, _CHUNK_PAIRS // cows.shape[1] ** 2))
    for start in range(0, len(cows), chunk):
        block = cows[start:start + chunk]
        gaps = block[:, :, None, :] - block[:, None, :, :]
        dist = np.hypot(gaps[..., 0], gaps[..., 1])
        dist[:, eye] = np.inf
        nearest = dist.min(axis=2)
        nearest_sum += float(nearest.mean(axis=1).sum())
        closest = nearest.min(axis=1)
        touching += int(np.count_nonzero(closest < 2.0 * radius))
        overlapping += int(np.count_nonzero(closest < radius))
    rows = len(cows)
    return {"herd_radius": spread, "nearest_neighbour": nearest_sum / rows,
            "touch_share": touching / rows, "overlap_share": overlapping / rows}
