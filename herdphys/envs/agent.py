"""The controller an environment drives: its commands are set from outside, each step.

``method: agent`` is registered like any controller so that the simulation builds it (with
the world's collision-aware layers on top, if it has any) and the step order stays the
simulation's own. In a plain ``herdphys`` run nobody sets its commands, so the robots hold
still.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from herdphys.controllers.base import Context, Controller, register
from herdphys.world import ControllerSpec

if TYPE_CHECKING:
    from herdphys.state import SimState


class AgentSpec(ControllerSpec):
    method: Literal["agent"] = "agent"
    label = "agent"


class AgentController(Controller):
    """Commands from :attr:`velocity`: the leader's (the formation moves the followers) or,
    with :attr:`all_robots`, every robot's (n, 2)."""

    def __init__(self, spec: AgentSpec, context: Context) -> None:
        super().__init__(spec, context)
        n = context.world.robots.size
        self.velocity = np.zeros((n, 2))
        self.all_robots = False

    def command(self, state: SimState, out: np.ndarray) -> None:
        if self.all_robots:
            out[:] = self.velocity
        else:
            self.formation.commands(state.robots, float(self.velocity[0, 0]),
                                    float(self.velocity[0, 1]), out)


register(AgentSpec, AgentController)
