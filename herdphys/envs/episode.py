"""One episode of a world driven by actions: the part both environments share.

An :class:`Episode` holds the world (with its controller swapped for the ``agent``
controller, keeping the world's collision-aware layers), builds a fresh
:class:`~herdphys.sim.Simulation` on each :meth:`reset`, turns actions into velocity commands,
advances ``action_repeat`` simulation steps, and measures the reward's terms from the run's own
metric accumulators (so the reward and ``metrics.json`` never disagree).

Seeding, in one place: ``reset(seed)`` runs the world with ``seed`` as its ``seed`` key, so
``reset(seed=7)`` is the run ``herdphys WORLD --seed 7`` would make, bit for bit. A reset
without a seed takes the next number of the environment's generator (``np_random``, seeded by
the last seeded reset, or from the operating system's entropy if there was none).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from herdphys import __version__
from herdphys.envs.agent import AgentController, AgentSpec
from herdphys.envs.observation import ObservationBuilder
from herdphys.envs.options import TERM_NAMES, TERM_SIGNS, EnvOptions
from herdphys.errors import SimulationError, UsageError
from herdphys.loading import load_world
from herdphys.metrics import INSIDE_STEPS, ROBOT_COW_STRIKES, STEPS_OUTSIDE
from herdphys.sim import Simulation
from herdphys.world import World

MAX_WORLD_SEED = 2**32
"""Unseeded resets draw world seeds below this."""
PROGRESS, OUTSIDE, DANGER, STRIKE, TIME, GOAL, FAULT = range(7)


def resolve_world(world: str | Path | World, overrides: tuple[str, ...] = ()) -> tuple[World, str]:
    """A world and its source name, from a path (with ``--set``-style overrides) or a World."""
    if isinstance(world, World):
        if overrides:
            raise UsageError("herdphys env: overrides: give them with a world file, not a World")
        return world, f"<world {world.name}>"
    if isinstance(world, str | Path):
        return load_world(world, overrides), str(world)
    raise UsageError("herdphys env: world: must be a world file's path or a World")


class Episode:
    """A world under actions (see the module's docs); ``sim`` is the current episode's."""

    def __init__(self, world: str | Path | World, options: EnvOptions,
                 all_robots: bool) -> None:
        base, self.source = resolve_world(world, options.overrides)
        self.base_world = base
        self.options = options
        self.all_robots = all_robots
        self.n = base.robots.size
        self.builder = ObservationBuilder(base, options)
        self.max_speed = self.builder.max_speed
        self.max_steps = base.max_steps
        self.repeat = options.action_repeat
        self.weights = np.array(options.reward.as_array()) * np.array(TERM_SIGNS)
        self.agent_spec = AgentSpec(collision_aware=base.controller.collision_aware)
        self.sim: Simulation | None = None
        self.agent: AgentController | None = None
        self.terms = np.zeros(len(TERM_NAMES))
        self.error: SimulationError | None = None
        self.done = True
        self.episode = 0
        """How many resets so far (a policy wrapping a controller rebuilds it on a new one)."""

    def world_for(self, seed: int) -> World:
        return self.base_world.model_copy(update={"seed": int(seed),
                                                  "controller": self.agent_spec})

    def reset(self, seed: int) -> None:
        world = self.world_for(seed)
        self.world = world
        sim = Simulation(world, self.source, jit=self.options.jit)
        controller = sim.controller
        agent = getattr(controller, "base", controller)
        assert isinstance(agent, AgentController)
        agent.all_robots = self.all_robots
        agent.velocity[:] = 0.0
        self.sim, self.agent = sim, agent
        self.state = sim.state
        self.builder.bind(sim.state)
        self.error = None
        self.done = False
        self.episode += 1
        metrics = sim.metrics
        self._floats, self._ints = metrics.floats, metrics.ints
        self._scratch = np.zeros((1, self.builder.size))
        self._progress = self.builder.build(sim.state, np.zeros(1, dtype=np.int64),
                                            self._scratch)
        self._accumulated = self._accumulators()

    def _accumulators(self) -> tuple[float, float, float]:
        return (float(self._floats[STEPS_OUTSIDE]), float(self._ints[INSIDE_STEPS].sum()),
                float(self._floats[ROBOT_COW_STRIKES]))

    def act(self, action: np.ndarray) -> None:
        """Velocity commands from an action in [-1, 1] (clipped), times ``max_speed``."""
        assert self.agent is not None
        velocity = self.agent.velocity
        a = np.asarray(action, dtype=np.float64).reshape(-1, 2)
        if len(a) != (self.n if self.all_robots else 1):
            raise UsageError(f"herdphys env: an action has {a.size} numbers; this environment "
                             f"takes {2 * (self.n if self.all_robots else 1)}")
        np.clip(a, -1.0, 1.0, out=velocity[: len(a)])
        velocity[: len(a)] *= self.max_speed

    def advance(self, observers: np.ndarray, out: np.ndarray) -> float:
        """Run ``action_repeat`` steps (fewer at the goal or the duration), observe into
        ``out`` and return the step's reward; :attr:`terms` gets its unweighted terms."""
        sim = self.sim
        assert sim is not None and not self.done
        state = sim.state
        steps_before = state.step
        try:
            for _ in range(self.repeat):
                sim.step()
                if sim.goal_reached or state.step >= self.max_steps:
                    break
        except SimulationError as exc:
            self.error = exc
        progress = self.builder.build(state, observers, out)
        outside, danger, strikes = self._accumulators()
        before = self._accumulated
        terms = self.terms
        dt = sim.dt
        terms[PROGRESS] = progress - self._progress
        terms[OUTSIDE] = (outside - before[0]) * dt
        terms[DANGER] = (danger - before[1]) * dt
        terms[STRIKE] = strikes - before[2]
        terms[TIME] = (state.step - steps_before) * dt
        terms[GOAL] = 1.0 if sim.goal_reached else 0.0
        terms[FAULT] = 1.0 if self.error is not None else 0.0
        if self.error is not None:
            terms[PROGRESS] = 0.0      # a faulted state's herd centre means nothing
        self._progress = progress
        self._accumulated = (outside, danger, strikes)
        self.done = self.terminated or self.truncated
        return float(terms @ self.weights)

    @property
    def terminated(self) -> bool:
        """At the goal, or on a simulation fault (the episode cannot go on)."""
        assert self.sim is not None
        return self.sim.goal_reached or self.error is not None

    @property
    def truncated(self) -> bool:
        """At the world's duration."""
        assert self.sim is not None
        return not self.terminated and self.sim.state.step >= self.max_steps

    def step_info(self) -> dict[str, Any]:
        """The cheap per-step facts (the same keys every step)."""
        sim = self.sim
        assert sim is not None
        return {"t": sim.state.t, "reward_terms": dict(zip(TERM_NAMES, self.terms.tolist(),
                                                           strict=True))}

    def metrics(self) -> dict[str, Any]:
        """The run's metrics so far, as ``metrics.json`` has them (``end_reason`` is
        ``running`` before the episode ends)."""
        sim = self.sim
        assert sim is not None
        if self.error is None:
            sim.finish()
        if sim.goal_reached:
            end_reason = "goal"
        elif self.error is not None:
            end_reason = "fault"
        elif sim.state.step >= self.max_steps:
            end_reason = "duration"
        else:
            end_reason = "running"
        complete = end_reason in ("goal", "duration")
        summary = sim.metrics.summary(sim.state.step, sim.state.t, 0.0, complete)
        for key in ("wall_time_s", "steps_per_second"):
            summary.pop(key, None)
        world = self.world
        return {"world": world.name, "method": "agent", "mode": world.mode, "seed": world.seed,
                "cows": sim.m, "robots": sim.n, **summary, "end_reason": end_reason,
                "error": str(self.error) if self.error else None,
                "herdphys_version": __version__}
