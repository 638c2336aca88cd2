"""Gymnasium spaces of the observation layout, the actions and the global state."""

from __future__ import annotations

import numpy as np

from herdphys.engine.metrics import MAX_COW_SPEED
from herdphys.engine.run_metrics import Limits
from herdphys.envs.extra import rl_extra
from herdphys.envs.observation import ObservationBuilder
from herdphys.model.mapgeometry import MapGeometry
from herdphys.schema.world import World

with rl_extra():
    import gymnasium as gym


def observation_space(builder: ObservationBuilder, mode: str) -> gym.Space[object]:
    """A flat float32 Box of the layout, or a Dict of its named blocks (same bounds)."""
    if mode == "dict":
        return gym.spaces.Dict({
            b.name: gym.spaces.Box(np.float32(b.low), np.float32(b.high), (b.size,),
                                   dtype=np.float32)
            for b in builder.blocks})
    return gym.spaces.Box(builder.low, builder.high, dtype=np.float32)


def action_space(robots: int, dtype: type[np.floating] = np.float64) -> gym.spaces.Box:
    """Velocities of ``robots`` robots in [-1, 1] (times ``max_speed``). ``herdphys/Herding-v0``
    says float64 (a controller's command passes through bit for bit; its saved models expect
    it), ``v1`` float32 (what learners' checkers ask for). Either environment takes any float
    action and reads it as float64, so a float64 command still passes through on v1."""
    return gym.spaces.Box(-1.0, 1.0, (2 * robots,), dtype=dtype)


def state_bounds(world: World) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the global state (every body's position, then every body's velocity,
    flattened as :attr:`~herdphys.model.state.SimState.kinematics`): the limits past which the
    simulation ends a run as a fault (:class:`~herdphys.engine.run_metrics.Limits`)."""
    limits = Limits.of(world, MapGeometry.from_world(world))
    m, n = world.herd.size, world.robots.size
    low = np.empty((2, m + n, 2))
    high = np.empty((2, m + n, 2))
    low[0, :, 0], high[0, :, 0] = limits.x_lo, limits.x_hi
    low[0, :, 1], high[0, :, 1] = limits.y_lo, limits.y_hi
    high[1, :m] = MAX_COW_SPEED
    high[1, m:] = limits.robot_speed
    low[1] = -high[1]
    return low.reshape(-1), high.reshape(-1)


def state_space(world: World) -> gym.spaces.Box:
    """The PettingZoo environment's ``state_space`` (see :func:`state_bounds`)."""
    low, high = state_bounds(world)
    return gym.spaces.Box(low, high, dtype=np.float64)
