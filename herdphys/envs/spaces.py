"""Gymnasium spaces of the observation layout and the actions."""

from __future__ import annotations

import numpy as np

from herdphys.envs.extra import rl_extra
from herdphys.envs.observation import ObservationBuilder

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


def action_space(robots: int) -> gym.spaces.Box:
    """Velocities of ``robots`` robots in [-1, 1] (times ``max_speed``), float64 so that a
    controller's command passes through bit for bit."""
    return gym.spaces.Box(-1.0, 1.0, (2 * robots,), dtype=np.float64)
