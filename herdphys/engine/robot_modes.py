"""The modes' variants for realistic robots: unicycles, and holonomic robots on terrain.

:func:`herdphys.engine.modes.mode_class` hands a world here when its robots are unicycles
(``robots.dynamics: unicycle``) or it has ``terrain``; otherwise the plain
:class:`~herdphys.engine.modes.PointMasses` and :class:`~herdphys.engine.modes.RigidBodies` run
untouched,
so the paper's step pays nothing for what it does not use. The choice is made once, when the
simulation is built.

* :class:`TerrainPointMasses`, :class:`TerrainRigidBodies`: holonomic robots whose commands
  are capped at the terrain's share of ``robots.drive.max_speed`` where they stand (in paper
  mode only on the terrain: elsewhere they stay the paper's ideal robots), and cows damped by
  the terrain (:mod:`herdphys.model.terrain`).
* :class:`UnicyclePointMasses`, :class:`UnicycleRigidBodies`: unicycles
  (:mod:`herdphys.model.unicycle`), on whatever terrain the world has. In contact mode a robot is a
  circle of ``robots.radius`` or a box of ``robots.unicycle.length`` by ``width``, with its
  rotational inertia, turned to its starting heading.

In all of them ``state.commands`` is what the controller commanded, and
``state.robot_velocities`` what the robot achieved.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as batch

from herdphys.engine.bulk import BulkReader
from herdphys.engine.contacts import COWS_ON_FENCES
from herdphys.engine.modes import MODES, Mode, PointMasses, RigidBodies
from herdphys.engine.physics import ROBOT, BodyTable, substep_force_scale
from herdphys.engine.substeps import substeps
from herdphys.model.kernels import njit
from herdphys.model.mapgeometry import MapGeometry
from herdphys.model.state import SimState
from herdphys.model.terrain import Terrain, cap_speeds
from herdphys.model.unicycle import (
    M_DAMPING,
    M_FORCE,
    M_GRIP_FORCE,
    M_H,
    M_MASS,
    M_MOMENT,
    M_TORQUE,
    N_MOTOR,
    N_TRACK,
    T_DT,
    T_MAX_ACCEL,
    T_MAX_REVERSE,
    T_MAX_SPEED,
    T_MAX_TURN,
    T_MAX_TURN_ACCEL,
    T_STEER,
    T_TOLERANCE,
    drive,
    free_speeds,
    track_and_step,
    update_blocked_forward,
)
from herdphys.schema.world import World

_POSE = (batch.BodyFields.ANGLE | batch.BodyFields.VELOCITY
         | batch.BodyFields.ANGULAR_VELOCITY)
_PUSH = batch.BodyFields.FORCE | batch.BodyFields.TORQUE


class _Ground:
    """A mode's terrain: the robots' speed factors and the cows' extra damping."""

    def __init__(self, world: World, robots: int, substeps: int) -> None:
        self.terrain = Terrain.from_world(world)
        self.factors = np.ones(robots)
        self.cow_force_per_dv = world.herd.mass * substep_force_scale(
            world.herd.model.damping, substeps) / world.time.dt

    def apply(self, state: SimState, forces: np.ndarray) -> None:
        """This step's robot speed factors, and the terrain's damping added to cow forces."""
        terrain = self.terrain
        if len(terrain):
            terrain.robot_factors(state.robots, self.factors)
            terrain.damp_cows(state.cows, state.cow_velocities, self.cow_force_per_dv,
                              forces[: state.m])


class TerrainPointMasses(PointMasses):
    """Paper mode, holonomic robots, terrain: see the module's docs."""

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        super().__init__(world, cows, robots, geometry)
        n = len(robots)
        self.ground = _Ground(world, n, self.substeps)
        self.max_speed = world.robots.drive.max_speed
        self._commands = np.zeros((n, 2))
        self._capped = np.zeros((n, 2))

    def attach(self, state: SimState) -> None:
        state.commands = self._commands

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        self._commands[:] = commands
        self.ground.apply(state, forces)
        cap_speeds(commands, self.ground.factors, self.max_speed, True, self._capped,
                   state.speed_limited)
        super().advance(state, self._capped, forces)


class TerrainRigidBodies(RigidBodies):
    """Contact mode, holonomic robots, terrain: see the module's docs."""

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        super().__init__(world, cows, robots, geometry)
        n = len(robots)
        self.ground = _Ground(world, n, self.substeps)
        self._capped = np.zeros((n, 2))
        self._limited = np.zeros(n, dtype=bool)

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        self.ground.apply(state, forces)
        cap_speeds(commands, self.ground.factors, self.max_speed, False, self._capped,
                   self._limited)
        super().advance(state, self._capped, forces)
        state.commands[:] = commands
        state.speed_limited |= self._limited


def _tracking_parameters(world: World) -> np.ndarray:
    spec = world.robots.unicycle
    params = np.zeros(N_TRACK)
    params[T_MAX_SPEED] = spec.max_speed
    params[T_MAX_REVERSE] = spec.max_reverse_speed
    params[T_MAX_TURN] = spec.max_turn_rate
    params[T_MAX_ACCEL] = spec.max_accel
    params[T_MAX_TURN_ACCEL] = spec.max_turn_accel
    params[T_DT] = world.time.dt
    params[T_TOLERANCE] = spec.tolerance
    params[T_STEER] = world.time.dt / substeps(world) if world.has_contacts else \
        world.time.dt
    return params


class UnicyclePointMasses(PointMasses):
    """Paper mode, unicycles: the exact kinematic update
    (:func:`herdphys.model.unicycle.track_and_step`).
    """

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        super().__init__(world, cows, robots, geometry)
        n = len(robots)
        self.ground = _Ground(world, n, self.substeps)
        self.params = _tracking_parameters(world)
        self.start_headings = np.array(world.robots.unicycle.headings(n), dtype=np.float64)
        self.vw = np.zeros((n, 2))
        """Each robot's forward speed and turn rate in the last step."""
        self._commands = np.zeros((n, 2))
        self._headings = self.start_headings.copy()

    def attach(self, state: SimState) -> None:
        state.commands = self._commands
        state.robot_headings[:] = self.start_headings
        self._headings = state.robot_headings

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        self._commands[:] = commands
        self.ground.apply(state, forces)
        track_and_step(commands, self._headings, self.ground.factors, self.params, self.vw,
                       state.robot_velocities, state.speed_limited, state.turn_limited)
        # The robots' velocities are set: the plain step moves them (p += v dt) with the cows.
        super().advance(state, state.robot_velocities, forces)


@njit(cache=True)
def _unpack_pose(table: np.ndarray, rows: np.ndarray, angle_col: int, vel_col: int,
                 rate_col: int, angles: np.ndarray, velocities: np.ndarray,
                 rates: np.ndarray) -> None:
    for i in range(rows.shape[0]):
        r = rows[i]
        angles[i] = table[r, angle_col]
        velocities[i, 0] = table[r, vel_col]
        velocities[i, 1] = table[r, vel_col + 1]
        rates[i] = table[r, rate_col]


@njit(cache=True)
def _pack_push(out: np.ndarray, rows: np.ndarray, m: int, force_col: int, torque_col: int,
               forces: np.ndarray, torques: np.ndarray) -> None:
    for i in range(rows.shape[0]):
        r = rows[i]
        out[r, force_col] = forces[i, 0]
        out[r, force_col + 1] = forces[i, 1]
        if i >= m:
            out[r, torque_col] = torques[i - m]


class RobotPoses:
    """The robots' heading, velocity and turn rate read in bulk, and every body's force and
    torque written in bulk (the unicycles' motor loop runs every substep)."""

    def __init__(self, space: pymunk.Space, table: BodyTable, m: int, n: int) -> None:
        self.space = space
        self.m = m
        self.rows = table.rows
        self.robot_rows = np.ascontiguousarray(table.rows[m:])
        self._reader = BulkReader(space, _POSE)
        layout = self._reader.layout
        self._angle_col = layout[batch.BodyFields.ANGLE][0]
        self._vel_col = layout[batch.BodyFields.VELOCITY][0]
        self._rate_col = layout[batch.BodyFields.ANGULAR_VELOCITY][0]
        _, floats = self._reader.read()
        push = batch.get_body_layout(_PUSH)
        self._out = np.zeros((floats.shape[0], push.float_stride))
        self._force_col = push[batch.BodyFields.FORCE][0]
        self._torque_col = push[batch.BodyFields.TORQUE][0]
        self._write = batch.Buffer()
        self._write.set_float_buf(self._out)
        self.headings = np.zeros(n)
        self.velocities = np.zeros((n, 2))
        self.turn_rates = np.zeros(n)

    def read(self) -> None:
        _, floats = self._reader.read()
        _unpack_pose(floats, self.robot_rows, self._angle_col, self._vel_col, self._rate_col,
                     self.headings, self.velocities, self.turn_rates)

    def write(self, forces: np.ndarray, torques: np.ndarray) -> None:
        """Every body's force (cows then robots, (m + n, 2)) and the robots' torques (n,)."""
        _pack_push(self._out, self.rows, self.m, self._force_col, self._torque_col, forces,
                   torques)
        batch.set_space_bodies(self.space, _PUSH, self._write)


def fit_robot_bodies(robots: list[pymunk.Body], shapes: list[pymunk.Shape], world: World,
                     headings: np.ndarray) -> float:
    """Give contact-mode unicycles their footprint, rotational inertia and starting heading;
    returns the radius of the circle about each robot that holds its footprint."""
    spec = world.robots.unicycle
    mass = world.robots.mass
    by_body = {id(b) for b in robots}
    if spec.shape == "box":
        assert spec.length is not None and spec.width is not None
        size = (float(spec.length), float(spec.width))
        moment = pymunk.moment_for_box(mass, size)
        reach = 0.5 * math.hypot(*size)
        for shape in [s for s in shapes if id(s.body) in by_body]:
            space = shape.space
            assert space is not None
            space.remove(shape)
            shapes.remove(shape)
            box = pymunk.Poly.create_box(shape.body, size)
            box.friction = shape.friction
            box.elasticity = shape.elasticity
            box.collision_type = ROBOT
            space.add(box)
            shapes.append(box)
    else:
        radius = float(world.robots.radius)
        moment = pymunk.moment_for_circle(mass, 0.0, radius)
        reach = radius
    for body, heading in zip(robots, headings, strict=True):
        body.moment = moment
        body.angle = float(heading)
    return reach


class UnicycleRigidBodies(RigidBodies):
    """Contact mode, unicycles: a motor loop every substep
    (:func:`herdphys.model.unicycle.motor_forces`)."""

    def __init__(self, world: World, cows: np.ndarray, robots: np.ndarray,
                 geometry: MapGeometry) -> None:
        super().__init__(world, cows, robots, geometry)
        n, m = len(robots), len(cows)
        spec = world.robots.unicycle
        self.ground = _Ground(world, n, self.substeps)
        self.params = _tracking_parameters(world)
        start = np.array(spec.headings(n), dtype=np.float64)
        self.robot_radius = fit_robot_bodies(self.bodies.robots, self.bodies.shapes, world,
                                             start)
        moment = self.bodies.robots[0].moment if n else 1.0
        mass = world.robots.mass
        motor = np.zeros(N_MOTOR)
        motor[M_MASS] = mass
        motor[M_MOMENT] = moment
        motor[M_DAMPING] = self.damping ** (1.0 / self.substeps)
        motor[M_H] = self.h
        motor[M_FORCE] = mass * spec.max_accel
        motor[M_GRIP_FORCE] = mass * spec.grip
        motor[M_TORQUE] = moment * spec.max_turn_accel
        self.motor = motor
        self.poses = RobotPoses(self.space, self.table, m, n)
        self.vw = np.zeros((n, 2))
        """Each robot's forward speed and turn rate setpoints of the last step."""
        self._commands = np.zeros((n, 2))
        self._torques = np.zeros(n)
        self._free_speeds = np.zeros(n)

    def attach(self, state: SimState) -> None:
        super().attach(state)
        state.commands = self._commands

    def read(self, state: SimState) -> None:
        super().read(state)
        self.poses.read()
        state.robot_headings[:] = self.poses.headings

    def advance(self, state: SimState, commands: np.ndarray, forces: np.ndarray) -> None:
        m = state.m
        sensor, poses, motor = self.sensor, self.poses, self.motor
        sensor.begin_step()
        self._commands[:] = commands
        self.ground.apply(state, forces)
        robot_forces, factors, params = forces[m:], self.ground.factors, self.params
        space, h, t = self.space, self.h, state.t
        for k in range(self.substeps):
            sensor.now = t + (k + 1) * h
            drive(commands, poses.headings, poses.velocities, poses.turn_rates, factors, params,
                  motor, self.vw, robot_forces, self._torques, state.speed_limited,
                  state.turn_limited, k == 0)
            if k == 0:
                free_speeds(self.vw, poses.velocities, poses.headings, motor, self.substeps,
                            self._free_speeds)
            poses.write(forces, self._torques)
            space.step(h)
            poses.read()
        Mode.read(self, state)
        state.robot_headings[:] = poses.headings
        sensor.read()
        state.cows_on_fences = int(sensor.events[COWS_ON_FENCES])
        if state.n:
            update_blocked_forward(self._free_speeds, state.robot_velocities, poses.headings,
                                   self.blocked_ratio, self.blocked_min_speed, self.dt,
                                   state.blocked, state.blocked_seconds)


ROBOT_MODES: dict[tuple[str, str], type[Mode]] = {
    ("paper", "holonomic"): TerrainPointMasses,
    ("contact", "holonomic"): TerrainRigidBodies,
    ("paper", "unicycle"): UnicyclePointMasses,
    ("contact", "unicycle"): UnicycleRigidBodies,
}


def robot_mode_class(world: World) -> type[Mode]:
    """The mode of a world with unicycles or terrain (see the module's docs)."""
    return ROBOT_MODES[(world.mode, world.robots.dynamics)]


def mode_class(world: World) -> type[Mode]:
    """The mode a world runs in (``world.mode``: ``paper`` or ``contact``); unicycle robots
    or terrain choose its variant in :mod:`herdphys.engine.robot_modes`."""
    if world.robots.dynamics != "holonomic" or world.terrain:
        return robot_mode_class(world)
    return MODES[world.mode]
