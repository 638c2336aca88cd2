"""Moving the leader along the path at a given speed, for Methods 1 and 2.

The paper writes ``u = speed * T(p_L)`` with ``T`` the unit tangent where the leader is. Two
details it leaves open are fixed here:

* The leader's place on the path is its arc length ``s_L``, found by projecting the leader onto
  the part of the path just ahead of where it was (``[s_L, s_L + window]``), so it never jumps
  backward and never skips to a later stretch of path that passes nearby.
* At a corner, moving along the old tangent would overshoot and leave the leader off the path
  by up to one step's travel, for good. Instead the leader aims at the path point one step's
  travel ahead, ``r(s_L + speed * dt)``: on a straight stretch this is exactly
  ``speed * T(p_L)``; across a corner it takes the chord; and a leader pushed off the path (in
  contact mode) heads back to it at the same speed. The leader stops at the path's end.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.geometry import point_at, project_window
from herdphys.model.kernels import njit


@njit(cache=True)
def follow_path(points: np.ndarray, cum: np.ndarray, s_prev: float, x: float, y: float,
                speed: float, dt: float, window: float) -> tuple[float, float, float]:
    """Advance the leader's arc length and return (s_L, ux, uy) for a leader at (x, y)."""
    step = speed * dt
    _, s = project_window(points, cum, x, y, s_prev, s_prev + max(window, 2.0 * step))
    s = max(s, s_prev)
    if step <= 0.0:
        return s, 0.0, 0.0
    tx, ty = point_at(points, cum, min(s + step, cum[-1]))
    dx = tx - x
    dy = ty - y
    dist = math.sqrt(dx * dx + dy * dy)
    if dist <= step:
        return s, dx / dt, dy / dt
    return s, dx / dist * speed, dy / dist * speed


@njit(cache=True)
def speed_law(points: np.ndarray, cum: np.ndarray, s_prev: float, robots: np.ndarray,
              center: np.ndarray, gain: float, min_distance: float, dt: float,
              window: float) -> tuple[float, float, float]:
    """Methods 1 and 2: move along the path at ``gain / max(|p_L - p_f|, min_distance)``."""
    x = robots[0, 0]
    y = robots[0, 1]
    separation = max(math.hypot(x - center[0], y - center[1]), min_distance)
    return follow_path(points, cum, s_prev, x, y, gain / separation, dt, window)


class PathFollower:
    """Holds the leader's arc length between steps."""

    def __init__(self, points: np.ndarray, cum: np.ndarray, window: float) -> None:
        self.points = points
        self.cum = cum
        self.window = window
        self.s = 0.0

    def reset(self, x: float, y: float) -> None:
        """Start from the leader's nearest point on the whole path."""
        _, self.s = project_window(self.points, self.cum, x, y, 0.0, float(self.cum[-1]))

    def velocity(self, x: float, y: float, speed: float, dt: float) -> tuple[float, float]:
        self.s, ux, uy = follow_path(self.points, self.cum, self.s, x, y, speed, dt, self.window)
        return ux, uy

    def speed_law(self, robots: np.ndarray, center: np.ndarray, gain: float,
                  min_distance: float, dt: float) -> tuple[float, float]:
        """The leader (robots[0]) moves at ``gain / |p_L - p_f|`` along the path."""
        self.s, ux, uy = speed_law(self.points, self.cum, self.s, robots, center, gain,
                                   min_distance, dt, self.window)
        return ux, uy
