"""The two regimes of one engine, chosen once per run: point masses (the paper) or rigid bodies.

A regime builds the pymunk space of a world, steps it one ``dt`` (``substeps`` pymunk steps),
reads the new state back in bulk and senses what the step did. How the robots turn their
commands into motion is not the regime's business but the robots' dynamics'
(:mod:`herdphys.engine.dynamics`), which the regime calls at fixed points of its step
(:class:`RobotDriver`); the terrain is the ground's (:mod:`herdphys.engine.ground`). The
three are chosen from the world independently, so any dynamics runs in either regime.

* :class:`PointMasses` (``physics.collisions: false``): no shapes, so nothing collides; the
  robots are kinematic bodies whose velocities the dynamics sets. One pymunk step is the
  paper's difference equation (see :mod:`herdphys.engine.physics`).
* :class:`RigidBodies` (``physics.collisions: true``): cows and robots are circles, fences
  solid segments; robots are dynamic bodies that the dynamics drives by bounded forces, so
  cows and fences can block them. Contacts are read in bulk at the end of each step
  (:mod:`herdphys.engine.contacts`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar, Protocol

import numpy as np

from herdphys.engine.contacts import COWS_ON_FENCES, ContactSensor
from herdphys.engine.physics import BodyTable, build_space
from herdphys.model.mapgeometry import MapGeometry
from herdphys.model.state import SimState
from herdphys.schema.world import World


class RobotDriver(Protocol):
    """What a regime asks of the robots' dynamics (:class:`herdphys.engine.dynamics.Dynamics`
    is the one implementation; see it for the meaning of each)."""

    push: Callable[[np.ndarray], None]

    def point_mass_velocities(self, state: SimState, commands: np.ndarray) -> None: ...

    def begin_rigid_step(self, state: SimState, commands: np.ndarray,
                         forces: np.ndarray) -> None: ...

    def end_rigid_step(self, state: SimState) -> None: ...


class Regime:
    """What both regimes share: the space, its bulk table and the fence proximity of robots."""

    has_contacts: ClassVar[bool]
    """Whether bodies touch (contacts, blocked robots and the contact metrics exist)."""

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry, substeps: int) -> None:
        self.world = world
        self.dt = world.time.dt
        self.substeps = substeps
        """pymunk steps per ``dt`` (:func:`herdphys.engine.substeps.substeps`)."""
        self.h = self.dt / substeps
        self.bodies = build_space(world, cows, robots, self.has_contacts, geometry.fences)
        self.space = self.bodies.space
        self.table = BodyTable(self.space, [*self.bodies.cows, *self.bodies.robots])
        self.robot_reach = world.robots.radius
        """The radius of the circle about a robot that holds its footprint, for the nearest
        fence (a dynamics that gives robots another shape sets it)."""
        self.sensor: ContactSensor | None = None
        """The contact sensor (contact mode), whose events the metrics sum."""
        self._fences = geometry.fences if len(geometry.fences) else None

    def attach(self, state: SimState) -> None:
        """Point the state's sensed arrays at the regime's own (once, before the first step)."""

    def read(self, state: SimState) -> None:
        """The state from pymunk, and where the fences are from each robot."""
        self.table.read(state.positions, state.velocities)
        if self._fences is not None and state.n:
            state.robot_fence.update(self._fences, state.robots, self.robot_reach)

    def advance(self, state: SimState, robots: RobotDriver, commands: np.ndarray,
                forces: np.ndarray) -> None:
        """One ``dt``: the robots follow ``commands`` (n, 2) as their dynamics moves them, the
        cows get ``forces`` (m + n, 2; the robots' rows are the dynamics' to fill); then the
        new state and what the step sensed."""
        raise NotImplementedError


class PointMasses(Regime):
    """Paper mode: see the module's docs."""

    has_contacts = False

    def advance(self, state: SimState, robots: RobotDriver, commands: np.ndarray,
                forces: np.ndarray) -> None:
        robots.point_mass_velocities(state, commands)
        table, space, h = self.table, self.space, self.h
        table.write(state.velocities, forces)
        space.step(h)
        for _ in range(self.substeps - 1):
            table.write_forces(forces)
            space.step(h)
        table.read(state.positions, state.velocities)   # self.read, inlined: the paper's hot path
        if self._fences is not None and state.n:
            state.robot_fence.update(self._fences, state.robots, self.robot_reach)


class RigidBodies(Regime):
    """Contact mode: see the module's docs."""

    has_contacts = True

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry, substeps: int) -> None:
        super().__init__(world, cows, robots, geometry, substeps)
        b = self.bodies
        self.sensor = ContactSensor(self.space, b.cows, b.robots, b.fences, self.substeps,
                                    world.metrics.strike_speed)
        self._sensor = self.sensor

    def attach(self, state: SimState) -> None:
        state.contacts = self._sensor.contacts

    def advance(self, state: SimState, robots: RobotDriver, commands: np.ndarray,
                forces: np.ndarray) -> None:
        sensor = self._sensor
        sensor.begin_step(commands)
        robots.begin_rigid_step(state, commands, forces)
        push, space, h, t = robots.push, self.space, self.h, state.t
        for k in range(self.substeps):
            sensor.now = t + (k + 1) * h
            push(forces)
            space.step(h)
        self.read(state)
        robots.end_rigid_step(state)
        sensor.read()
        state.cows_on_fences = int(sensor.events[COWS_ON_FENCES])


def regime_class(world: World) -> type[Regime]:
    """The regime a world runs in: rigid bodies where bodies touch, else the paper's."""
    return RigidBodies if world.has_contacts else PointMasses
