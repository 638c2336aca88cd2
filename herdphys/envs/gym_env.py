"""``herdphys/Herding-v1`` (and ``v0``): a world file as a Gymnasium environment.

    env = gymnasium.make("herdphys/Herding-v1", world="worlds/paper-fixed-gain.yaml")

Action: the leader's velocity in [-1, 1]^2 times ``max_speed`` (the followers move by the
world's formation), or every robot's with ``action="robots"``. Observation: the leader's
(:mod:`herdphys.envs.observation`), a Box or, with ``observation="dict"``, a Dict. Reward:
:class:`~herdphys.envs.options.RewardWeights`. ``terminated`` at the goal (or on a simulation
fault), ``truncated`` at the world's duration (or after ``max_cycles`` steps). Every info
has the reset's keys with numeric leaves (:meth:`~herdphys.envs.episode.Episode.info`); the
ended episode's ``metrics.json`` is :attr:`HerdingEnv.last_metrics`. Without a world, the
paper's. A step after the end does what ``after_end`` says. Seeding and copies:
:mod:`herdphys.envs.episode`.

The two ids differ in the action box and the info only. ``v1`` (:class:`HerdingEnvV1`): a
float32 action box, and nothing but the fixed keys, typed by numpy, in any info. ``v0``
(:class:`HerdingEnv`, kept for the code and saved models made with it): a float64 action box,
the fixed keys in plain Python types, and its last step's info adds ``metrics`` (the
``metrics.json`` dict) and, on a fault, ``error`` (its message), as it always has.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, SupportsFloat, cast

import numpy as np

from herdphys.envs.extra import rl_extra

with rl_extra():
    import gymnasium as gym

from herdphys.envs import spaces
from herdphys.envs.episode import MAX_WORLD_SEED, Episode
from herdphys.envs.options import DEFAULT_WORLD, parse_options
from herdphys.envs.rendering import RENDER_MODES, Display
from herdphys.schema.errors import UsageError
from herdphys.schema.world import World

ObsType = np.ndarray | dict[str, np.ndarray]

LEADER = np.zeros(1, dtype=np.int64)


class HerdingEnv(gym.Env[ObsType, np.ndarray]):
    """``herdphys/Herding-v0`` (see the module's docs); options are
    :class:`~herdphys.envs.options.EnvOptions`."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 30}  # noqa: RUF012 (as gym.Env)
    action_dtype: type[np.floating] = np.float64
    """The action box's dtype (v0: float64, v1: float32)."""
    legacy_info = True
    """v0's info: plain Python types (:meth:`~herdphys.envs.episode.Episode.info_v0`), and
    the last step's adds ``metrics`` (and ``error`` on a fault)."""

    def __init__(self, world: str | Path | World = DEFAULT_WORLD,
                 render_mode: str | None = None, **options: Any) -> None:
        self.options = parse_options(options, type(self).__name__)
        self.render_mode = render_mode
        self.episode = Episode(world, self.options, self.options.action == "robots")
        self.builder = self.episode.builder
        robots = self.episode.n if self.options.action == "robots" else 1
        self.action_space = spaces.action_space(robots, self.action_dtype)
        self.observation_space = cast(gym.Space[ObsType], spaces.observation_space(
            self.builder, self.options.observation))
        self._dict = self.options.observation == "dict"
        self._shape = (1, self.builder.size)
        self.display = Display(render_mode, self.episode)
        self._info = self.episode.info_v0 if self.legacy_info else self.episode.info
        """The info of the current step (the id's layout: the module's docs)."""
        self._last: tuple[ObsType, dict[str, Any]] | None = None
        """The last step's observation and info (what ``after_end: noop`` repeats)."""

    @property
    def sim(self) -> Any:
        """The current episode's :class:`~herdphys.engine.sim.Simulation` (None before a reset)."""
        return self.episode.sim

    def _observation(self, out: np.ndarray) -> ObsType:
        return self.builder.as_dict(out[0]) if self._dict else out[0]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[ObsType, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.action_space.seed(seed)
            self.observation_space.seed(seed)
            world_seed = seed
        else:
            world_seed = int(self.np_random.integers(MAX_WORLD_SEED))
        episode = self.episode
        episode.reset(world_seed)
        self._last = None
        out = np.empty((1, self.builder.size), dtype=np.float32)
        episode.builder.build(episode.state, LEADER, out)
        self.display.after_step()
        return self._observation(out), self._info()

    def step(self, action: np.ndarray) -> tuple[ObsType, SupportsFloat, bool, bool,
                                                dict[str, Any]]:
        episode = self.episode
        if episode.done:
            return self._after_end()
        episode.act(action)
        out = np.empty(self._shape, dtype=np.float32)
        reward = episode.advance(out)
        info = self._info()
        if episode.done and self.legacy_info:
            info["metrics"] = episode.last_metrics
            if episode.error is not None:
                info["error"] = str(episode.error)
        self.display.after_step()
        obs = self.builder.as_dict(out[0]) if self._dict else out[0]
        if episode.done:
            self._last = (obs, info)
        return obs, reward, episode.terminated, episode.truncated, info

    def _after_end(self) -> tuple[ObsType, SupportsFloat, bool, bool, dict[str, Any]]:
        mode = self.options.after_end
        if self._last is None or mode == "raise":
            raise UsageError("herdphys env: the episode is over (or never began): call reset() "
                             "(or give the option after_end: noop or reset)")
        if mode == "reset":
            obs, info = self.reset()
            return obs, 0.0, False, False, info
        obs, info = self._last
        episode = self.episode
        zeros = np.zeros(len(episode.terms))
        info = {**info, "reward_terms": zeros.tolist() if self.legacy_info else zeros}
        obs = {k: v.copy() for k, v in obs.items()} if isinstance(obs, dict) else obs.copy()
        return obs, 0.0, episode.terminated, episode.truncated, info

    def render(self) -> np.ndarray | None:
        return self.display.frame()

    def metrics(self) -> dict[str, Any]:
        """The run's metrics so far (``metrics.json``'s keys)."""
        return self.episode.metrics()

    @property
    def last_metrics(self) -> dict[str, Any] | None:
        """``metrics.json`` of the last episode that ended (None before one has), kept until
        the next one ends: a vector env's autoreset does not lose it."""
        return self.episode.last_metrics

    def close(self) -> None:
        self.display.close()


class HerdingEnvV1(HerdingEnv):
    """``herdphys/Herding-v1``: a float32 action box, and every info has exactly the reset's
    keys (the metrics are :attr:`last_metrics`)."""

    action_dtype = np.float32
    legacy_info = False
