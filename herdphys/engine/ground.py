"""The ground under the bodies: terrain that slows robots and damps cows.

Chosen once from the world's ``terrain``: without any, :meth:`Ground.apply` does nothing and
every robot's speed factor stays 1. With terrain, each step (before the robots' dynamics
runs) it finds the share of its top speed each robot may use where it stands
(:attr:`Ground.factors`, which the dynamics read) and adds the terrain's extra damping to the
forces of the cows on it (:mod:`herdphys.model.terrain`).
"""

from __future__ import annotations

import numpy as np

from herdphys.engine.physics import substep_force_scale
from herdphys.model.state import SimState
from herdphys.model.terrain import Terrain
from herdphys.schema.world import World


class Ground:
    """A world's terrain, and this step's speed factors of the robots on it."""

    def __init__(self, world: World, robots: int, substeps: int) -> None:
        self.terrain = Terrain.from_world(world)
        self.has_terrain = len(self.terrain) > 0
        """Whether any terrain is there to slow anything (robots then have top speeds)."""
        self.factors = np.ones(robots)
        """The share of its top speed each robot may use where it stands (1: no terrain)."""
        self.cow_force_per_dv = world.herd.mass * substep_force_scale(
            world.herd.model.damping, substeps) / world.time.dt

    def apply(self, state: SimState, forces: np.ndarray) -> None:
        """This step's robot speed factors, and the terrain's damping added to the cows'
        forces (the first m rows of ``forces``)."""
        if self.has_terrain:
            terrain = self.terrain
            terrain.robot_factors(state.robots, self.factors)
            terrain.damp_cows(state.cows, state.cow_velocities, self.cow_force_per_dv,
                              forces[: state.m])
