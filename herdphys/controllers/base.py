"""The one controller interface and the registry that maps ``controller.method`` to it.

A controller decides the overall leader's velocity each step; the formation (see
:mod:`herdphys.robots`) moves the other robots. To add a controller, subclass
:class:`ControllerSpec` with a ``method: Literal["name"]`` field for its parameters, subclass
:class:`Controller`, and call :func:`register`::

    class WanderSpec(ControllerSpec):
        method: Literal["wander"] = "wander"
        speed: float = 0.1

    class Wander(Controller):
        def leader_velocity(self, state):
            return (self.spec.speed, 0.0)

    register(WanderSpec, Wander)

World files can then say ``controller: {method: wander, speed: 0.2}``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, get_args

import numpy as np

from herdphys.world import ControllerSpec, World

if TYPE_CHECKING:
    from herdphys.robots import Formation
    from herdphys.sim import SimState


class Controller:
    """Turns the simulation state into the overall leader's commanded velocity.

    ``telemetry_names`` lists per-step values (the gain, say) the controller exposes in
    ``telemetry``; they are recorded in the trajectory and averaged in the metrics.
    """

    telemetry_names: ClassVar[tuple[str, ...]] = ("gain",)

    def __init__(self, spec: Any, world: World) -> None:
        self.spec = spec
        self.world = world
        self.telemetry = np.zeros(len(self.telemetry_names))

    def reset(self, state: SimState) -> None:
        """Called once with the initial state, before the first step."""

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        """The leader's velocity command for this step (m/s)."""
        raise NotImplementedError

    def command(self, state: SimState, formation: Formation, out: np.ndarray) -> None:
        """Every robot's velocity command into ``out`` (n, 2): the leader's, then the formation's.

        Override this instead of :meth:`leader_velocity` to command all robots yourself.
        """
        ux, uy = self.leader_velocity(state)
        formation.commands(state.robots, ux, uy, out)


@dataclass(frozen=True)
class Registration:
    spec: type[ControllerSpec]
    build: Callable[[Any, World], Controller]


CONTROLLERS: dict[str, Registration] = {}


def register(spec: type[ControllerSpec], build: Callable[[Any, World], Controller]) -> None:
    """Make ``spec``'s method name usable as ``controller.method`` in world files."""
    (name,) = get_args(spec.model_fields["method"].annotation)
    CONTROLLERS[name] = Registration(spec, build)


def build_controller(world: World) -> Controller:
    return CONTROLLERS[world.controller.method].build(world.controller, world)
