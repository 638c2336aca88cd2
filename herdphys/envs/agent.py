"""The controller an environment drives: its commands are set from outside, each step.

``method: agent`` is registered like any controller so that the simulation builds it (with
the world's collision-aware layers on top, if it has any) and the step order stays the
simulation's own. In a plain ``herdphys`` run nobody sets its commands, so the robots hold
still.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np

from herdphys.controllers.base import Context, Controller, register
from herdphys.model.kernels import njit
from herdphys.model.robots import formation_commands
from herdphys.schema.world import ControllerSpec

if TYPE_CHECKING:
    from herdphys.model.state import SimState


class ActionNotFinite(ValueError):
    """An action with a NaN or an infinity in it."""


@njit(cache=True)
def action_commands(action: np.ndarray, max_speed: float, all_robots: bool,
                    robots: np.ndarray, offsets: np.ndarray, kind: int, theta1: float,
                    theta2: float, dt: float, out: np.ndarray) -> bool:
    """Robot commands from a flat action (each number clipped to [-1, 1], times
    ``max_speed``): every robot's, or the leader's with the formation moving the others.
    False, and nothing written, if the action is not finite."""
    for k in range(action.shape[0]):
        if not math.isfinite(action[k]):
            return False
    if all_robots:
        for k in range(action.shape[0]):
            out[k // 2, k % 2] = min(max(action[k], -1.0), 1.0) * max_speed
        return True
    ux = min(max(action[0], -1.0), 1.0) * max_speed
    uy = min(max(action[1], -1.0), 1.0) * max_speed
    formation_commands(robots, ux, uy, offsets, kind, theta1, theta2, dt, out)
    return True


class AgentSpec(ControllerSpec):
    method: Literal["agent"] = "agent"
    label = "agent"


class AgentController(Controller):
    """Commands from :attr:`action` (flat, in [-1, 1], times :attr:`max_speed`): the leader's
    velocity (the formation moves the followers) or, with :attr:`all_robots`, every robot's."""

    def __init__(self, spec: AgentSpec, context: Context) -> None:
        super().__init__(spec, context)
        n = context.world.robots.size
        self.all_robots = False
        self.max_speed = context.world.robots.drive.max_speed
        self.action = np.zeros(2 * n)
        f = self.formation
        self._formation = (f.offsets, f.kind, f.theta1, f.theta2, f.dt)

    def command(self, state: SimState, out: np.ndarray) -> None:
        if not action_commands(self.action, self.max_speed, self.all_robots, state.robots,
                               *self._formation, out):
            raise ActionNotFinite(f"the action must be finite, got {self.action.tolist()}")


register(AgentSpec, AgentController)
