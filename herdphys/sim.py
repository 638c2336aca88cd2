"""The simulation: one world, one seed, one random generator, a fixed step order.

Each :meth:`Simulation.step`:

1. the controller turns the current state into robot velocity commands;
2. the herd force of every cow, ``F_i = (1/m) sum_j f_ij + w_i``, over all other cows and all
   robots (robots are socially integrated: cows feel them as herd members);
3. forces (and, in paper mode, robot velocities) are written to pymunk in bulk;
4. ``Space.step(dt / substeps)`` substeps times, forces rewritten before each substep;
5. the new state is read back in bulk, observed (herd centre, danger regions, goal) and the
   metrics updated.

Paper mode (``physics.collisions: false``) is the paper's point-mass model; see
:mod:`herdphys.physics` for why the pymunk step is its difference equation.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk

from herdphys import controllers
from herdphys.errors import SimulationError
from herdphys.geometry import Path, Regions
from herdphys.herd import NoiseSource, herd_forces
from herdphys.metrics import GOAL, NOT_FINITE, OK, Metrics, observe
from herdphys.physics import COW, DANGER, BodyTable, build_space, substep_force_scale
from herdphys.placement import herd_start, robots_start
from herdphys.robots import Formation, drive_forces
from herdphys.world import World


class SimState:
    """The state every step starts from. Arrays are views into one table: read, don't keep."""

    def __init__(self, cows: int, robots: int) -> None:
        self.m = cows
        self.n = robots
        self.positions = np.zeros((cows + robots, 2))
        self.velocities = np.zeros((cows + robots, 2))
        self.cows = self.positions[:cows]
        self.cow_velocities = self.velocities[:cows]
        self.robots = self.positions[cows:]
        self.robot_velocities = self.velocities[cows:]
        self.herd_center = np.zeros(2)
        self.step = 0
        self.t = 0.0


class Simulation:
    """A world brought to life. ``Simulation(world)`` is ready to :meth:`step`."""

    def __init__(self, world: World, source: str = "<world>") -> None:
        self.world = world
        self.rng = np.random.default_rng(world.seed)
        m = world.herd.size
        cows0 = herd_start(world.herd, self.rng, source)
        robots0 = robots_start(world.robots)
        n = len(robots0)
        self.m, self.n = m, n
        self.contact = world.physics.collisions
        self.dt = world.time.dt
        self.substeps = world.substeps
        model = world.herd.model
        self.theta1, self.theta2 = model.theta1, model.theta2
        self.damping = model.damping

        self.bodies = build_space(world, cows0, robots0)
        self.space: pymunk.Space = self.bodies.space
        self.table = BodyTable(self.space, [*self.bodies.cows, *self.bodies.robots])
        self.noise = NoiseSource(self.rng, m, model.noise_var)

        scale = substep_force_scale(self.damping, self.substeps) / self.dt
        self.cow_force_per_dv = world.herd.mass * scale
        self.robot_force_per_dv = world.robots.mass * scale
        self.robot_max_speed = world.robots.drive.max_speed
        self.robot_max_force = world.robots.mass * world.robots.drive.max_accel

        self.state = SimState(m, n)
        self.herd_accel = np.zeros((m, 2))
        self.commands = np.zeros((n, 2))
        self.forces_out = np.zeros((m + n, 2))

        self.path = (Path.from_waypoints(world.path.waypoints, world.path.bound)
                     if world.path else None)
        self.regions = Regions.build([
            (d.name, (*d.circle.center, d.circle.radius) if d.circle else None, d.polygon)
            for d in world.danger
        ])
        self._path_points = self.path.points if self.path else np.zeros((0, 2))
        self._path_cum = self.path.cum if self.path else np.zeros(0)
        self._bound = self.path.bound if self.path else math.inf

        self.formation = Formation(world.robots.formation, robots0, self.theta1, self.theta2,
                                   self.dt)
        self.controller = controllers.build(world)
        self.metrics = Metrics(self.regions.names, m, self.path is not None, n > 0,
                               self.controller.telemetry_names, self.dt, self.contact)
        self.state.herd_center = self.metrics.center
        if self.contact and len(self.regions):
            self._watch_danger_touches()

        self.table.read(self.state.positions, self.state.velocities)
        self._observe_args = self._observe_arguments()
        status = observe(*self._observe_args)
        if status == NOT_FINITE:
            self._raise_not_finite()
        # The start is observed (herd centre, who is inside which region) but not counted.
        self.metrics.clear_counts()
        self.goal_reached = status == GOAL
        self.controller.reset(self.state)

    @property
    def step_count(self) -> int:
        return self.state.step

    @property
    def t(self) -> float:
        return self.state.t

    def step(self) -> None:
        """Advance one ``dt``. Raises SimulationError if the state stops being finite."""
        state = self.state
        m = self.m
        self.controller.command(state, self.formation, self.commands)
        forces = self.forces_out
        closest = herd_forces(state.cows, state.robots, self.theta1, self.theta2,
                              self.noise.draw(), self.noise.sigma, self.cow_force_per_dv,
                              forces[:m])
        metrics = self.metrics
        if closest < metrics.min_cow_distance:
            metrics.min_cow_distance = closest
        h = self.dt / self.substeps
        if self.contact:
            drive_forces(self.commands, state.robot_velocities, self.damping,
                         self.robot_force_per_dv, self.robot_max_speed, self.robot_max_force,
                         forces[m:])
            self.table.write_forces(forces)
        else:
            # A paper-mode robot is a kinematic body: its velocity is its command.
            state.robot_velocities[:] = self.commands
            self.table.write(state.velocities, forces)
        self.space.step(h)
        for _ in range(self.substeps - 1):
            self.table.write_forces(forces)
            self.space.step(h)

        state.step += 1
        state.t = state.step * self.dt
        self.table.read(state.positions, state.velocities)
        status = observe(*self._observe_args)
        if status != OK:
            if status == NOT_FINITE:
                self._raise_not_finite()
            if not self.goal_reached:
                self.goal_reached = True
                metrics.time_to_goal = state.t

    def _observe_arguments(self) -> tuple[Any, ...]:
        goal = self.world.goal
        params = np.array([self._bound, *(goal.center if goal else (0.0, 0.0)),
                           goal.radius if goal else -1.0])
        metrics = self.metrics
        return (
            self.state.positions, self.state.velocities, self.m,
            self._path_points, self._path_cum,
            self.regions.kinds, self.regions.circles, self.regions.verts, self.regions.offsets,
            params, metrics.inside, metrics.ints, metrics.floats, self.controller.telemetry,
        )

    def _raise_not_finite(self) -> None:
        bad = ~np.isfinite(self.state.positions).all(axis=1)
        bad |= ~np.isfinite(self.state.velocities).all(axis=1)
        i = int(np.flatnonzero(bad)[0])
        who = f"cow {i}" if i < self.m else f"robot {i - self.m}"
        p = self.state.positions[i]
        v = self.state.velocities[i]
        raise SimulationError(
            self.state.step,
            f"{who} has a non-finite state (position ({p[0]}, {p[1]}), velocity "
            f"({v[0]}, {v[1]}))",
        )

    def final_closest_cows(self) -> None:
        """Include the last state in ``min_cow_distance`` (forces only saw the earlier ones)."""
        closest = herd_forces(self.state.cows, self.state.robots, self.theta1, self.theta2,
                              np.zeros((self.m, 2)), 0.0, 1.0, self.herd_accel)
        self.metrics.min_cow_distance = min(self.metrics.min_cow_distance, closest)

    def contact_count(self) -> int:
        """How many pairs of shapes touch right now (0 in paper mode)."""
        if not self.contact:
            return 0
        return self.bodies.contact_count()

    def _watch_danger_touches(self) -> None:
        """Count each time a cow's body begins to overlap a danger region (pymunk sensor)."""
        region_of = self.bodies.danger_of_shape
        touching: dict[tuple[int, int], int] = {}
        touches = self.metrics.touches

        def key(arbiter: pymunk.Arbiter) -> tuple[int, int]:
            a, b = arbiter.shapes
            region = b if b.collision_type == DANGER else a
            cow = a if region is b else b
            return id(cow), region_of[id(region)]

        def begin(arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
            k = key(arbiter)
            if touching.get(k, 0) == 0:
                touches[k[1]] += 1
            touching[k] = touching.get(k, 0) + 1

        def separate(arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
            k = key(arbiter)
            touching[k] = max(0, touching.get(k, 0) - 1)

        self.space.on_collision(COW, DANGER, begin=begin, separate=separate)
