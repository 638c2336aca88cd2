"""Robot formations and the contact-mode drive (section II.B of the paper).

Robot 0 is the overall leader; a controller commands its velocity. The followers move in one of
two formations:

* ``paper``: exactly as written, ``p_i' = p_i + f_i1(p_i, p_1) * dt``, the herd's pair force
  toward the leader. Its speed is at most ``theta1`` (0.0225 m/s), slower than a herd following
  five robots (about 0.05 m/s), so the followers fall behind the leader and the herd.
* ``rigid``: the followers keep their starting offsets from the leader (world axes), so all
  robots lead together, which is what the paper's calibration (n leaders in one place) assumes.

In paper mode a robot is an ideal single integrator, ``p' = p + u * dt``. In contact mode it is a
dynamic body: a drive force steers its velocity to the command (capped at ``max_speed``) within
one step, bounded by ``mass * max_accel``, so a crowd of cows or a fence can stop it. That is
``robots.dynamics: holonomic``; unicycles (a heading and its limits) are
:mod:`herdphys.model.unicycle`'s.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.herd import pair_force
from herdphys.model.kernels import njit

PAPER = 0
RIGID = 1


@njit(cache=True)
def formation_commands(robots: np.ndarray, ux: float, uy: float, offsets: np.ndarray,
                       kind: int, theta1: float, theta2: float, dt: float,
                       out: np.ndarray) -> None:
    """Velocity commands of all robots (the leader's is (ux, uy)) into ``out`` (n, 2)."""
    n = robots.shape[0]
    if n == 0:
        return
    out[0, 0] = ux
    out[0, 1] = uy
    lx = robots[0, 0]
    ly = robots[0, 1]
    for i in range(1, n):
        if kind == RIGID:
            out[i, 0] = ux + (lx + offsets[i, 0] - robots[i, 0]) / dt
            out[i, 1] = uy + (ly + offsets[i, 1] - robots[i, 1]) / dt
        else:
            dx = lx - robots[i, 0]
            dy = ly - robots[i, 1]
            d2 = dx * dx + dy * dy
            if d2 == 0.0:
                out[i, 0] = 0.0
                out[i, 1] = 0.0
                continue
            out[i, 0], out[i, 1] = pair_force(dx, dy, d2, theta1, theta2)


@njit(cache=True)
def drive_forces(commands: np.ndarray, velocities: np.ndarray, damping: float,
                 force_per_dv: float, max_speed: float, max_force: float,
                 out: np.ndarray, free: np.ndarray, commanded: np.ndarray,
                 speed_limited: np.ndarray) -> None:
    """Contact-mode drive: the force that brings each robot to its command in one step.

    Without contacts one step gives ``v' = damping * v + f / force_per_dv``; solving for the
    command ``u`` (capped at ``max_speed``) gives ``f = force_per_dv * (u - damping * v)``, then
    capped at ``max_force``. ``free`` gets the velocity that force gives without contacts (what
    a robot that is not blocked achieves), ``commanded`` a copy of the commands and
    ``speed_limited`` whether each command was capped at ``max_speed``.
    """
    for i in range(commands.shape[0]):
        ux = commands[i, 0]
        uy = commands[i, 1]
        commanded[i, 0] = ux
        commanded[i, 1] = uy
        speed = math.sqrt(ux * ux + uy * uy)
        speed_limited[i] = speed > max_speed
        if speed > max_speed:
            ux *= max_speed / speed
            uy *= max_speed / speed
        fx = force_per_dv * (ux - damping * velocities[i, 0])
        fy = force_per_dv * (uy - damping * velocities[i, 1])
        f = math.sqrt(fx * fx + fy * fy)
        if f > max_force:
            fx *= max_force / f
            fy *= max_force / f
        out[i, 0] = fx
        out[i, 1] = fy
        free[i, 0] = damping * velocities[i, 0] + fx / force_per_dv
        free[i, 1] = damping * velocities[i, 1] + fy / force_per_dv


@njit(cache=True)
def update_blocked(free: np.ndarray, achieved: np.ndarray, ratio: float, min_speed: float,
                   dt: float, blocked: np.ndarray, blocked_seconds: np.ndarray) -> None:
    """A robot is blocked in a step when its drive would have reached a speed of at least
    ``min_speed`` without contacts and it achieved, along that velocity, less than ``ratio`` of
    it. ``blocked_seconds`` counts the time blocked in a row."""
    for i in range(free.shape[0]):
        fx = free[i, 0]
        fy = free[i, 1]
        speed = math.sqrt(fx * fx + fy * fy)
        along = (achieved[i, 0] * fx + achieved[i, 1] * fy) / speed if speed > 0.0 else 0.0
        if speed >= min_speed and along < ratio * speed:
            blocked[i] = True
            blocked_seconds[i] += dt
        else:
            blocked[i] = False
            blocked_seconds[i] = 0.0


class Formation:
    """The followers' rule, with the offsets a rigid formation keeps."""

    def __init__(self, kind: str, start: np.ndarray, theta1: float, theta2: float,
                 dt: float) -> None:
        self.kind = RIGID if kind == "rigid" else PAPER
        self.rigid = self.kind == RIGID
        """Whether followers have slots (the leader's position plus their starting offset)."""
        start = np.asarray(start, dtype=float).reshape(-1, 2)
        self.offsets = np.ascontiguousarray(start - start[:1]) if len(start) else start
        self.theta1 = theta1
        self.theta2 = theta2
        self.dt = dt

    def slots(self, robots: np.ndarray) -> np.ndarray:
        """Where each robot's formation slot is now (the leader's is the leader's place);
        the paper's formation has none: NaN."""
        if not self.rigid:
            return np.full_like(robots, np.nan)
        return robots[:1] + self.offsets

    def commands(self, robots: np.ndarray, ux: float, uy: float, out: np.ndarray) -> None:
        formation_commands(robots, ux, uy, self.offsets, self.kind, self.theta1, self.theta2,
                           self.dt, out)
