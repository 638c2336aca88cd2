"""The two worlds of one engine, chosen once per run: point masses (the paper) or rigid bodies.

A mode builds the pymunk space of a world and moves it one ``dt``: it writes the robots'
commands and the cows' herd forces to pymunk, steps the space, reads the new state back in bulk
and fills in what the step sensed (:mod:`herdphys.model.state`). Nothing else in herdphys asks which
mode a world is in; it asks the mode (``has_contacts``, ``enforces_fences``).

* :class:`PointMasses` (``physics.collisions: false``): no shapes, so nothing collides; robots
  are kinematic bodies whose velocity is their command (ideal single integrators). One pymunk
  step is the paper's difference equation (see :mod:`herdphys.engine.physics`).
* :class:`RigidBodies` (``physics.collisions: true``): cows and robots are circles, fences solid
  segments; a robot is a dynamic body driven toward its command by a bounded force
  (:func:`herdphys.model.robots.drive_forces`), so cows and fences can block it. Contacts are read
  in
  bulk at the end of each step (:mod:`herdphys.engine.contacts`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from herdphys.engine.contacts import COWS_ON_FENCES, ContactSensor
from herdphys.engine.physics import BodyTable, build_space, substep_force_scale
from herdphys.engine.substeps import substeps
from herdphys.model.mapgeometry import MapGeometry
from herdphys.model.robots import drive_forces, update_blocked
from herdphys.model.state import SimState
from herdphys.schema.world import World


class Mode:
    """What both modes share: the space, its bulk table and the fence proximity of robots."""

    name: ClassVar[str]
    has_contacts: ClassVar[bool]
    """Whether bodies touch (contacts, blocked robots and the contact metrics exist)."""
    enforces_fences: ClassVar[bool]
    """Whether fences stop bodies."""

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        self.world = world
        self.geometry = geometry
        self.dt = world.time.dt
        self.substeps = substeps(world)
        self.h = self.dt / self.substeps
        self.bodies = build_space(world, cows, robots, self.has_contacts)
        self.space = self.bodies.space
        self.table = BodyTable(self.space, [*self.bodies.cows, *self.bodies.robots])
        self.robot_radius = world.robots.radius
        self._fences = geometry.fences if len(geometry.fences) else None

    def attach(self, state: SimState) -> None:
        """Point the state's sensed arrays at the mode's own (once, before the first step)."""

    def read(self, state: SimState) -> None:
        """The state from pymunk, and where the fences are from each robot."""
        self.table.read(state.positions, state.velocities)
        if self._fences is not None and state.n:
            state.robot_fence.update(self._fences, state.robots, self.robot_radius)

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        """One ``dt``: robots follow ``commands`` (n, 2), cows get ``forces`` (m + n, 2; the
        robots' rows are the mode's to fill); then the new state and what it sensed."""
        raise NotImplementedError


class PointMasses(Mode):
    """Paper mode: see the module's docs."""

    name = "paper"
    has_contacts = False
    enforces_fences = False

    def attach(self, state: SimState) -> None:
        """A robot achieves its command exactly: the commands are its velocities."""
        state.commands = state.robot_velocities

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        state.robot_velocities[:] = commands
        table, space, h = self.table, self.space, self.h
        table.write(state.velocities, forces)
        space.step(h)
        for _ in range(self.substeps - 1):
            table.write_forces(forces)
            space.step(h)
        table.read(state.positions, state.velocities)
        if self._fences is not None and state.n:
            state.robot_fence.update(self._fences, state.robots, self.robot_radius)


class RigidBodies(Mode):
    """Contact mode: see the module's docs."""

    name = "contact"
    has_contacts = True
    enforces_fences = True

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        super().__init__(world, cows, robots, geometry)
        scale = substep_force_scale(world.herd.model.damping, self.substeps) / self.dt
        self.damping = world.herd.model.damping
        self.robot_force_per_dv = world.robots.mass * scale
        self.max_speed = world.robots.drive.max_speed
        self.max_force = world.robots.mass * world.robots.drive.max_accel
        self.blocked_ratio = world.metrics.blocked_ratio
        self.blocked_min_speed = world.metrics.blocked_min_speed
        b = self.bodies
        self.sensor = ContactSensor(self.space, b.cows, b.robots, b.fences, self.substeps,
                                    world.metrics.strike_speed)
        self._free = np.zeros((len(b.robots), 2))

    def attach(self, state: SimState) -> None:
        state.contacts = self.sensor.contacts

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        m = state.m
        sensor = self.sensor
        sensor.begin_step()
        drive_forces(commands, state.robot_velocities, self.damping, self.robot_force_per_dv,
                     self.max_speed, self.max_force, forces[m:], self._free, state.commands,
                     state.speed_limited)
        table, space, h, t = self.table, self.space, self.h, state.t
        for k in range(self.substeps):
            sensor.now = t + (k + 1) * h
            table.write_forces(forces)
            space.step(h)
        self.read(state)
        sensor.read()
        state.cows_on_fences = int(sensor.events[COWS_ON_FENCES])
        if state.n:
            update_blocked(self._free, state.robot_velocities, self.blocked_ratio,
                           self.blocked_min_speed, self.dt, state.blocked, state.blocked_seconds)


MODES: dict[str, type[Mode]] = {PointMasses.name: PointMasses, RigidBodies.name: RigidBodies}
