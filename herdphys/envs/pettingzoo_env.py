"""A world as a PettingZoo parallel environment: each robot an agent.

    env = herdphys.envs.parallel_env(world="worlds/crossing.yaml")

Agents ``robot_0`` (the overall leader) to ``robot_{n-1}``. Each observes
:mod:`herdphys.envs.observation` relative to itself and commands its own velocity ([-1, 1]^2
times ``max_speed``); the formation does not move anyone. The reward is the team's (the same
for every agent; :class:`~herdphys.envs.options.RewardWeights`). All agents end together: at
the goal or on a fault (terminated), or at the world's duration or after ``max_cycles`` steps
(truncated). Every agent's info has the reset's keys with numeric leaves
(:meth:`~herdphys.envs.episode.Episode.info`), at every step and the end; the ended episode's
``metrics.json`` is :attr:`HerdingParallelEnv.last_metrics`. ``step`` takes an action for every
live agent: a missing one is an error naming it unless ``missing_agents: zero``, an unknown one
always; a step after the end does what ``after_end`` says. ``state()`` is every body's position
and velocity, within ``state_space``. Seeding is the Gymnasium environment's
(:mod:`herdphys.envs.episode`); ``reset(seed=s)`` also seeds every agent's spaces (agent i's
with ``s + i``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from herdphys.envs.extra import rl_extra

with rl_extra():
    import gymnasium as gym
    from pettingzoo import ParallelEnv

from herdphys.envs import spaces
from herdphys.envs.episode import MAX_WORLD_SEED, Episode
from herdphys.envs.options import DEFAULT_WORLD, parse_options
from herdphys.envs.rendering import RENDER_MODES, Display
from herdphys.schema.errors import UsageError
from herdphys.schema.world import World


class HerdingParallelEnv(ParallelEnv[str, Any, np.ndarray]):
    """See the module's docs; options are :class:`~herdphys.envs.options.EnvOptions`
    (``action`` is always ``robots`` here)."""

    metadata: ClassVar[dict[str, Any]] = {
        "name": "herdphys_herding_v0", "render_modes": list(RENDER_MODES), "render_fps": 30,
        "is_parallelizable": True}

    def __init__(self, world: str | Path | World = DEFAULT_WORLD,
                 render_mode: str | None = None, **options: Any) -> None:
        self.options = parse_options({**options, "action": "robots"}, type(self).__name__)
        self.render_mode = render_mode
        self.episode = Episode(world, self.options, all_robots=True, observe_all=True)
        self.builder = self.episode.builder
        n = self.episode.n
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents: list[str] = []
        # One space object per agent, kept (seeding an agent's space must stick).
        self._observation_spaces = {
            a: spaces.observation_space(self.builder, self.options.observation)
            for a in self.possible_agents}
        self._action_spaces = {a: spaces.action_space(1) for a in self.possible_agents}
        self.state_space = spaces.state_space(self.episode.base_world)
        self._state_low, self._state_high = self.state_space.low, self.state_space.high
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._observers = np.arange(n, dtype=np.int64)
        self._actions = np.zeros((n, 2))
        self._dict = self.options.observation == "dict"
        self._np_random: np.random.Generator | None = None
        self.display = Display(render_mode, self.episode)

    def observation_space(self, agent: str) -> gym.Space[Any]:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> gym.Space[Any]:
        return self._action_spaces[agent]

    @property
    def sim(self) -> Any:
        return self.episode.sim

    def _observations(self, out: np.ndarray) -> dict[str, Any]:
        if self._dict:
            return {a: self.builder.as_dict(out[i]) for i, a in enumerate(self.agents)}
        return {a: out[i] for i, a in enumerate(self.agents)}

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
            for i, agent in enumerate(self.possible_agents):
                self.action_space(agent).seed(seed + i)
                self.observation_space(agent).seed(seed + i)
            world_seed = seed
        else:
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            world_seed = int(self._np_random.integers(MAX_WORLD_SEED))
        self.episode.reset(world_seed)
        self.agents = list(self.possible_agents)
        out = np.empty((len(self._observers), self.builder.size), dtype=np.float32)
        self.builder.build(self.episode.state, self._observers, out)
        self.display.after_step()
        info = self.episode.info()
        infos = {a: (dict(info) if k else info) for k, a in enumerate(self.agents)}
        return self._observations(out), infos

    def step(self, actions: dict[str, np.ndarray]) -> tuple[
            dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool],
            dict[str, dict[str, Any]]]:
        episode = self.episode
        if len(actions) != len(self.agents) or any(a not in self._index for a in actions):
            self._check_agents(actions)
        if episode.done or not self.agents:
            return self._after_end()
        commands = self._actions
        commands[:] = 0.0
        index = self._index
        for agent, action in actions.items():
            commands[index[agent]] = np.asarray(action, dtype=np.float64).reshape(2)
        episode.act(commands)
        out = np.empty((len(self._observers), self.builder.size), dtype=np.float32)
        reward = episode.advance(out)
        terminated, truncated = episode.terminated, episode.truncated
        observations = self._observations(out)
        info = episode.info()
        agents = self.agents
        rewards = dict.fromkeys(agents, reward)
        terminations = dict.fromkeys(agents, terminated)
        truncations = dict.fromkeys(agents, truncated)
        infos = {a: (dict(info) if k else info) for k, a in enumerate(agents)}
        if terminated or truncated:
            self.agents = []
        self.display.after_step()
        return observations, rewards, terminations, truncations, infos

    def _check_agents(self, actions: dict[str, Any]) -> None:
        """Unknown agents are an error; so are missing live ones, unless missing_agents: zero
        (and after the end, when no agent is live, whatever ``after_end`` does)."""
        for agent in actions:
            if agent not in self._index:
                raise UsageError(f"herdphys env: step: unknown agent {agent!r}; agents: "
                                 f"{', '.join(self.possible_agents)}")
        if self.options.missing_agents == "error":
            for agent in self.agents:
                if agent not in actions:
                    raise UsageError(f"herdphys env: step: no action for agent {agent!r} (every "
                                     "live agent needs one, or give the option "
                                     "missing_agents: zero)")

    def _after_end(self) -> tuple[dict[str, Any], dict[str, float], dict[str, bool],
                                  dict[str, bool], dict[str, dict[str, Any]]]:
        mode = self.options.after_end
        if self.episode.sim is None or mode == "raise":
            raise UsageError("herdphys env: the episode is over (or never began): call reset() "
                             "(or give the option after_end: noop or reset)")
        if mode == "reset":
            observations, infos = self.reset()
            agents = self.agents
            return (observations, dict.fromkeys(agents, 0.0), dict.fromkeys(agents, False),
                    dict.fromkeys(agents, False), infos)
        return {}, {}, {}, {}, {}

    def render(self) -> np.ndarray | None:
        return self.display.frame()

    def state(self) -> np.ndarray:
        """Every body's position and velocity, (2 (m + n) 2,) flattened (a global state), in
        metres and m/s, within ``state_space`` (clipped to it: only a faulted state is not)."""
        if self.episode.sim is None:
            raise UsageError("herdphys env: state() before reset()")
        state = self.episode.state.kinematics.reshape(-1)
        out = np.clip(state, self._state_low, self._state_high)
        bad = np.isnan(out)
        if bad.any():
            out[bad] = self._state_high[bad]
        return out

    def metrics(self) -> dict[str, Any]:
        """The run's metrics so far (``metrics.json``'s keys)."""
        return self.episode.metrics()

    @property
    def last_metrics(self) -> dict[str, Any] | None:
        """``metrics.json`` of the last episode that ended (None before one has), kept until
        the next one ends."""
        return self.episode.last_metrics

    def close(self) -> None:
        self.display.close()
