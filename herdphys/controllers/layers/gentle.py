"""``gentle``: robots never strike a cow hard; they slow down as they close on one.

A control-barrier filter on each robot's velocity command. For a cow at surface gap ``g`` in
direction ``d`` (unit, robot to cow), the robot's speed toward it, ``u . d``, may be at most
the speed from which it can still brake to ``touch_speed`` by the time it touches, decelerating
at ``braking`` and reacting one step late:

    allowed(g) = -b dt + sqrt((b dt)^2 + touch_speed^2 + 2 b g_eff)

with ``g_eff`` the gap less what the cow closes by walking toward the robot this step. A command
that approaches faster loses the excess along ``d``: it keeps its sideways part, so the robot
slides round the cow instead of stopping dead. Cows are taken nearest first, each constraint
applied to the command the nearer ones left (a sequential projection onto the allowed
half-planes).

Why this design: what counts as a strike (``robot_cow_strikes``) is the robot's own speed at
the cow at contact, and the barrier bounds exactly that, with a braking curve the drive can
follow (``braking`` is half its acceleration by default, the rest a margin for the herd's
noise); everything away from cows is left untouched, so the method's behaviour away from the
herd is the method's own. The robot does not back away from a cow that walks into it: robots
lead a herd that is drawn to them.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from herdphys.controllers.base import Context, Layer, register_layer
from herdphys.model.kernels import njit
from herdphys.model.state import SimState
from herdphys.schema.world import LayerSpec, NonNegative, Positive


class GentleSpec(LayerSpec):
    name: Literal["gentle"] = "gentle"
    touch_speed: NonNegative = 0.15
    """Closing speed (m/s) allowed at the moment of contact (half the default strike speed)."""
    braking: Positive | None = None
    """Deceleration (m/s^2) the approach is planned with; default half the drive's max_accel."""


@njit(cache=True)
def limit_closing(robots: np.ndarray, cows: np.ndarray, cow_velocities: np.ndarray,
                  contact_gap: float, touch_speed: float, braking: float, dt: float,
                  reach: float, commands: np.ndarray, order: np.ndarray,
                  gaps: np.ndarray) -> int:
    """Apply the barrier (module docs) to every robot's command in place; returns how many
    commands it changed."""
    changed = 0
    m = cows.shape[0]
    for i in range(robots.shape[0]):
        rx = robots[i, 0]
        ry = robots[i, 1]
        near = 0
        for j in range(m):
            dx = cows[j, 0] - rx
            dy = cows[j, 1] - ry
            g = math.sqrt(dx * dx + dy * dy) - contact_gap
            if g < reach:
                gaps[near] = g
                order[near] = j
                near += 1
        if near == 0:
            continue
        ranked = np.argsort(gaps[:near])
        ux = commands[i, 0]
        uy = commands[i, 1]
        touched = False
        for q in range(near):
            j = order[ranked[q]]
            g = max(gaps[ranked[q]], 0.0)
            dx = cows[j, 0] - rx
            dy = cows[j, 1] - ry
            dist = math.sqrt(dx * dx + dy * dy)
            if dist == 0.0:
                continue
            dx /= dist
            dy /= dist
            toward = ux * dx + uy * dy
            cow_toward = -(cow_velocities[j, 0] * dx + cow_velocities[j, 1] * dy)
            g_eff = max(g - max(cow_toward, 0.0) * dt, 0.0)
            bdt = braking * dt
            allowed = -bdt + math.sqrt(bdt * bdt + touch_speed * touch_speed
                                       + 2.0 * braking * g_eff)
            if toward > allowed:
                ux -= (toward - allowed) * dx
                uy -= (toward - allowed) * dy
                touched = True
        if touched:
            commands[i, 0] = ux
            commands[i, 1] = uy
            changed += 1
    return changed


class Gentle(Layer):
    """See the module's docs. Telemetry ``limited``: how many robots it slowed this step."""

    telemetry_names = ("limited",)
    goes_last = "no layer after it can speed a robot toward a cow again"

    def __init__(self, spec: GentleSpec, context: Context) -> None:
        super().__init__(spec, context)
        world = context.world
        drive = world.robots.drive
        self.braking = float(spec.braking) if spec.braking is not None else 0.5 * drive.max_accel
        self.touch_speed = float(spec.touch_speed)
        self.contact_gap = world.herd.radius + world.robots.radius
        # Beyond this gap even a robot at full speed can brake in time: nothing to limit.
        fastest = drive.max_speed + 1.0
        self.reach = fastest * fastest / (2.0 * self.braking) + fastest * self.dt
        m = world.herd.size
        self._order = np.zeros(m, dtype=np.int64)
        self._gaps = np.zeros(m)

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        self.telemetry[0] = limit_closing(
            state.robots, state.cows, state.cow_velocities, self.contact_gap,
            self.touch_speed, self.braking, self.dt, self.reach, commands, self._order,
            self._gaps)


register_layer(GentleSpec, Gentle)
