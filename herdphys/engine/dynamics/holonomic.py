"""``robots.dynamics: holonomic``: the paper's robots, which move in any direction at once.

* Paper mode: an ideal single integrator, ``p' = p + u dt``: the velocity is the command
  (``state.commands`` is then the very array of ``state.robot_velocities``). On terrain the
  command is capped at the terrain's share of ``robots.drive.max_speed`` where the robot
  stands, and only there: elsewhere it stays the paper's ideal robot.
* Contact mode: a dynamic body driven toward its command, capped at ``drive.max_speed``, by a
  force bounded by ``mass * drive.max_accel`` (:func:`herdphys.model.robots.drive_forces`),
  so that cows and fences can block it (:func:`herdphys.model.robots.update_blocked`). On
  terrain the command is first capped at the terrain's share of ``max_speed``.
"""

from __future__ import annotations

import numpy as np

from herdphys.engine.dynamics import Dynamics
from herdphys.engine.ground import Ground
from herdphys.engine.physics import substep_force_scale
from herdphys.engine.regime import Regime
from herdphys.model.robots import drive_forces, update_blocked
from herdphys.model.state import SimState
from herdphys.model.terrain import cap_speeds
from herdphys.schema.world import World


class Holonomic(Dynamics):
    """See the module's docs."""

    def __init__(self, world: World, regime: Regime, ground: Ground) -> None:
        super().__init__(world, regime, ground)
        n = world.robots.size
        self.on_terrain = ground.has_terrain
        self.max_speed = world.robots.drive.max_speed
        self._commands = np.zeros((n, 2))
        """Paper mode on terrain: what was commanded (the velocities are capped)."""
        self._capped = np.zeros((n, 2))
        self._limited = np.zeros(n, dtype=bool)
        self._asked = self._commands
        """Contact mode on terrain: this step's commands before the terrain's cap."""
        scale = substep_force_scale(world.herd.model.damping, regime.substeps) / regime.dt
        self.damping = world.herd.model.damping
        self.robot_force_per_dv = world.robots.mass * scale
        self.max_force = world.robots.mass * world.robots.drive.max_accel
        self.blocked_ratio = world.metrics.blocked_ratio
        self.blocked_min_speed = world.metrics.blocked_min_speed
        self._free = np.zeros((n, 2))
        """Contact mode: the velocity each robot's drive gives without contacts."""

    def attach(self, state: SimState) -> None:
        if self.regime.has_contacts:
            return
        state.commands = self._commands if self.on_terrain else state.robot_velocities

    def point_mass_velocities(self, state: SimState, commands: np.ndarray) -> None:
        if not self.on_terrain:
            state.robot_velocities[:] = commands
            return
        self._commands[:] = commands
        cap_speeds(commands, self.ground.factors, self.max_speed, True, self._capped,
                   state.speed_limited)
        state.robot_velocities[:] = self._capped

    def begin_rigid_step(self, state: SimState, commands: np.ndarray, forces: np.ndarray
                         ) -> None:
        if self.on_terrain:
            self._asked = commands
            cap_speeds(commands, self.ground.factors, self.max_speed, False, self._capped,
                       self._limited)
            commands = self._capped
        drive_forces(commands, state.robot_velocities, self.damping, self.robot_force_per_dv,
                     self.max_speed, self.max_force, forces[state.m:], self._free,
                     state.commands, state.speed_limited)

    def end_rigid_step(self, state: SimState) -> None:
        if state.n:
            update_blocked(self._free, state.robot_velocities, self.blocked_ratio,
                           self.blocked_min_speed, self.regime.dt, state.blocked,
                           state.blocked_seconds)
        if self.on_terrain:
            state.commands[:] = self._asked
            state.speed_limited |= self._limited
