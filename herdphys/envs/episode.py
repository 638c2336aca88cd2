"""One episode of a world driven by actions: the part both environments share.

An :class:`Episode` holds the world (with its controller swapped for the ``agent``
controller, keeping the world's collision-aware layers), builds a fresh
:class:`~herdphys.engine.sim.Simulation` on each :meth:`reset`, turns actions into velocity
commands,
advances ``action_repeat`` simulation steps, and measures the reward's terms from the run's own
metric accumulators (so the reward and ``metrics.json`` never disagree).

Seeding, in one place: ``reset(seed)`` runs the world with ``seed`` as its ``seed`` key, so
``reset(seed=7)`` is the run ``herdphys WORLD --seed 7`` would make, bit for bit. A reset
without a seed takes the next number of the environment's generator (``np_random``, seeded by
the last seeded reset, or from the operating system's entropy if there was none).

Copies (``copy.deepcopy``, ``pickle``) continue bit for bit: an episode keeps the actions it
was given, and a copy rebuilds its simulation from the world seed and replays them. A state
copy cannot promise that in contact mode: pymunk's broadphase and its solver's order depend on
the space's whole history, which no copy of a space carries (a copied space drifts from the
original within a few steps), so the copy is made of what decides the run, not of the engine's
buffers. A copy thus costs replaying the episode so far (a simulation step per step).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from herdphys.engine.metrics import ROW, SLOT
from herdphys.engine.sim import Simulation
from herdphys.envs.agent import ActionNotFinite, AgentController, AgentSpec
from herdphys.envs.observation import N_Q, ObservationBuilder, build_observations
from herdphys.envs.options import TERM_NAMES, TERM_SIGNS, EnvOptions
from herdphys.io.loading import load_world
from herdphys.model.kernels import njit
from herdphys.run.contract import end_reason, run_metrics
from herdphys.schema.errors import ControllerError, SimulationError, UsageError
from herdphys.schema.world import World

MAX_WORLD_SEED = 2**32
"""Unseeded resets draw world seeds below this."""
PROGRESS, OUTSIDE, DANGER, STRIKE, TIME, GOAL, FAULT = range(7)
N_TERMS = 7


# Slots of settle's pack: sizes, where the metrics it reads are in the run's buffers (their
# slots, looked up by name: a compiled kernel of another module would keep stale constants),
# then the accumulators' last values and the reward's terms, then the constants (see pack).
K_M, K_DT, K_POINTS, K_REGIONS, K_VERTS, K_OBSERVERS = 0, 1, 2, 3, 4, 5
K_OUTSIDE, K_STRIKES, K_INSIDE = 6, 7, 8
K_LAST = 9                      # progress, outside, danger, strikes
K_TERMS = K_LAST + 4
K_PARAMS = K_TERMS + N_TERMS    # how many observation parameters follow (the builder's N_Q)
K_CONSTANTS = K_PARAMS + 1
GOAL_FLAG, FAULT_FLAG = 1, 2


def pack(builder: ObservationBuilder, weights: np.ndarray, observers: np.ndarray, m: int,
         dt: float) -> np.ndarray:
    """Everything :func:`settle` needs that is the environment's own, in one flat array: a
    compiled call costs time per argument, a share a small environment's step notices."""
    kinds, circles, verts, offsets = builder._regions
    head = np.zeros(K_CONSTANTS)
    head[K_M], head[K_DT] = m, dt
    head[K_POINTS], head[K_REGIONS], head[K_VERTS] = len(builder._path_cum), len(kinds), \
        len(verts)
    head[K_OBSERVERS] = len(observers)
    head[K_OUTSIDE] = SLOT.fraction_outside_bounds     # steps outside the bound, so far
    head[K_STRIKES] = SLOT.robot_cow_strikes
    head[K_INSIDE] = ROW.inside_steps
    head[K_PARAMS] = N_Q
    return np.concatenate([head, builder.params, weights, builder._path_points.reshape(-1),
                           builder._path_cum, circles.reshape(-1), verts.reshape(-1), kinds,
                           offsets, observers]).astype(np.float64)


@njit(cache=True)
def settle(out: np.ndarray, t: float, seconds: float, flags: int, kinematics: np.ndarray,
           fence_points: np.ndarray, fence_gaps: np.ndarray, floats: np.ndarray,
           ints: np.ndarray, packed: np.ndarray) -> float:
    """After a step: the observations (into ``out``), the reward's terms (into ``packed``,
    from the change of the run's accumulators since the last call) and the reward, in one
    compiled call. ``packed`` is :func:`pack`'s; ``flags`` says goal and fault."""
    m = int(packed[K_M])
    dt = packed[K_DT]
    p = int(packed[K_POINTS])
    k = int(packed[K_REGIONS])
    v = int(packed[K_VERTS])
    at = K_CONSTANTS
    n_q = int(packed[K_PARAMS])
    params = packed[at:at + n_q]
    at += n_q
    weights = packed[at:at + N_TERMS]
    at += N_TERMS
    points = packed[at:at + 2 * p].reshape((p, 2))
    at += 2 * p
    cum = packed[at:at + p]
    at += p
    circles = packed[at:at + 3 * k].reshape((k, 3))
    at += 3 * k
    verts = packed[at:at + 2 * v].reshape((v, 2))
    at += 2 * v
    kinds = packed[at:at + k].astype(np.int64)
    at += k
    offsets = packed[at:at + k + 1].astype(np.int64)
    at += k + 1
    observers = packed[at:at + int(packed[K_OBSERVERS])].astype(np.int64)
    goal = (flags & GOAL_FLAG) != 0
    fault = (flags & FAULT_FLAG) != 0
    progress = build_observations(kinematics[0], kinematics[1], m, observers, t, points, cum,
                                  kinds, circles, verts, offsets, fence_points, fence_gaps,
                                  params, out)
    outside = floats[int(packed[K_OUTSIDE])]
    strikes = floats[int(packed[K_STRIKES])]
    inside = int(packed[K_INSIDE])
    danger = 0.0
    for j in range(ints.shape[1]):
        danger += ints[inside, j]
    terms = packed[K_TERMS:K_TERMS + N_TERMS]
    last = packed[K_LAST:K_TERMS]
    terms[PROGRESS] = 0.0 if fault else progress - last[0]
    terms[OUTSIDE] = (outside - last[1]) * dt
    terms[DANGER] = (danger - last[2]) * dt
    terms[STRIKE] = strikes - last[3]
    terms[TIME] = seconds
    terms[GOAL] = 1.0 if goal else 0.0
    terms[FAULT] = 1.0 if fault else 0.0
    if not fault:
        last[0] = progress
    last[1] = outside
    last[2] = danger
    last[3] = strikes
    reward = 0.0
    for j in range(N_TERMS):
        reward += terms[j] * weights[j]
    return reward


SEED_PART_BITS = 24
"""Bits of each of ``info["world_seed_parts"]``: a float32 holds every integer below 2**24."""


def seed_parts(seed: int) -> np.ndarray:
    """A 64-bit world seed as three int64 numbers below 2**24, high to low:
    ``seed == (p[0] << 48) + (p[1] << 24) + p[2]`` (:meth:`Episode.info`)."""
    mask = (1 << SEED_PART_BITS) - 1
    return np.array([seed >> 2 * SEED_PART_BITS, (seed >> SEED_PART_BITS) & mask, seed & mask],
                    dtype=np.int64)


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
                 all_robots: bool, observe_all: bool = False) -> None:
        base, self.source = resolve_world(world, options.overrides)
        self.base_world = base
        self.options = options
        self.all_robots = all_robots
        self.n = base.robots.size
        self.builder = ObservationBuilder(base, options)
        self.max_speed = self.builder.max_speed
        self.max_steps = base.max_steps
        self.max_cycles = options.max_cycles or 0
        self.cycles = 0
        """Environment steps (:meth:`advance` calls) of the current episode."""
        self.repeat = options.action_repeat
        self._action_size = 2 * (self.n if all_robots else 1)
        self.observers = np.arange(self.n if observe_all else 1, dtype=np.int64)
        """Whose observations :meth:`advance` builds: the leader's, or every robot's."""
        self.weights = np.array(options.reward.as_array()) * np.array(TERM_SIGNS)
        self.agent_spec = AgentSpec(collision_aware=base.controller.collision_aware)
        self.sim: Simulation | None = None
        self.agent: AgentController | None = None
        self.terms = np.zeros(len(TERM_NAMES))
        """The last step's unweighted reward terms, in ``TERM_NAMES`` order."""
        self.error: SimulationError | None = None
        self.done = True
        self.terminated = False
        self.truncated = False
        self.episode = 0
        """How many resets so far (a policy wrapping a controller rebuilds it on a new one)."""
        self.seed: int | None = None
        """The world seed of the current episode (None before the first reset)."""
        self.last_metrics: dict[str, Any] | None = None
        """``metrics.json`` of the last episode that ended (None before one has): kept through
        the next reset, so a vector env's autoreset does not lose it."""
        self._log = np.zeros((0, self._action_size))
        self._logged = 0
        """The current episode's actions, one row per :meth:`advance` (what a copy replays)."""

    _REBUILT = ("sim", "agent", "state", "dt", "world", "terms", "_static", "_settle_kernel")
    """What a copy does not carry but rebuilds by replaying (see the module's docs)."""

    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if k not in self._REBUILT}
        state["_log"] = self._log[:self._logged].copy()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.sim = None
        self.agent = None
        self.terms = np.zeros(len(TERM_NAMES))
        if self.seed is not None:
            self._replay()

    def _replay(self) -> None:
        """Rebuild the simulation of the current episode from its seed and actions."""
        assert self.seed is not None
        log, done, terminated, truncated = self._log, self.done, self.terminated, self.truncated
        episode, error = self.episode, self.error
        self._log = np.empty_like(log)
        self.reset(self.seed)
        self.episode = episode
        scratch = np.zeros((len(self.observers), self.builder.size), dtype=np.float32)
        for action in log:
            self.act(action)
            self.advance(scratch)
        if (self.done, self.terminated, self.truncated) != (done, terminated, truncated) or \
                (self.error is None) != (error is None):
            raise RuntimeError("herdphys env: a copy's replay did not reach the original's "
                               "state (the simulation is not deterministic)")
        self.error = error

    def world_for(self, seed: int) -> World:
        return self.base_world.model_copy(update={"seed": int(seed),
                                                  "controller": self.agent_spec})

    def reset(self, seed: int) -> None:
        world = self.world_for(seed)
        self.world = world
        self.seed = int(seed)
        self._seed64 = np.int64(self.seed)
        self._seed_parts = seed_parts(self.seed)
        self._logged = 0
        self.cycles = 0
        sim = Simulation(world, self.source, jit=self.options.jit)
        controller = sim.controller
        agent = getattr(controller, "base", controller)
        assert isinstance(agent, AgentController)
        agent.all_robots = self.all_robots
        agent.max_speed = self.max_speed
        agent.action = np.zeros(self._action_size)
        self.sim, self.agent = sim, agent
        self.state = sim.state
        self.dt = sim.dt
        self.builder.bind(sim.state)
        self.error = None
        self.done = False
        self.episode += 1
        metrics = sim.metrics
        state = sim.state
        fences = state.robot_fence
        packed = pack(self.builder, self.weights, self.observers, state.m, sim.dt)
        self.terms = packed[K_TERMS:K_TERMS + N_TERMS]
        self._static = (state.kinematics, fences.points, fences.gaps, metrics.floats,
                        metrics.ints, packed)
        self._settle_kernel = getattr(settle, "_call", settle)   # a compiled kernel, direct
        scratch = np.zeros((len(self.observers), self.builder.size), dtype=np.float32)
        self._settle(scratch, 0.0)
        self.terms[:] = 0.0
        self.terminated = sim.goal_reached
        self.truncated = False

    def _settle(self, out: np.ndarray, seconds: float) -> float:
        sim = self.sim
        assert sim is not None
        flags = (GOAL_FLAG if sim.goal_reached else 0) | (
            FAULT_FLAG if self.error is not None else 0)
        return float(self._settle_kernel(out, sim.state.t, seconds, flags, *self._static))

    def act(self, action: Any) -> None:
        """The action the next steps' commands come from ([-1, 1], clipped, times
        ``max_speed``; see :func:`~herdphys.envs.agent.action_commands`)."""
        agent = self.agent
        assert agent is not None
        a = np.asarray(action, dtype=np.float64)
        if a.ndim != 1:
            a = a.reshape(-1)
        if a.shape[0] != self._action_size:
            raise UsageError(f"herdphys env: an action has {a.size} numbers; this environment "
                             f"takes {self._action_size}")
        agent.action = a

    def advance(self, out: np.ndarray) -> float:
        """Run ``action_repeat`` steps (fewer at the goal or the duration), observe into
        ``out`` (float32) and return the step's reward; :attr:`terms` gets its unweighted
        terms (see :class:`~herdphys.envs.options.RewardWeights`). Sets :attr:`terminated`
        (at the goal, or on a simulation fault: the episode cannot go on) and
        :attr:`truncated` (at the world's duration)."""
        sim = self.sim
        assert sim is not None
        state = self.state
        before = state.step
        agent = self.agent
        assert agent is not None
        logged = self._logged                   # the action, kept for copies (inlined: hot)
        if logged == self._log.shape[0]:
            self._grow_log()
        self._log[logged] = agent.action
        self._logged = logged + 1
        try:
            if self.repeat == 1:
                sim.step()
            else:
                for _ in range(self.repeat):
                    sim.step()
                    if sim.goal_reached or state.step >= self.max_steps:
                        break
        except SimulationError as exc:
            if isinstance(exc, ControllerError) and isinstance(exc.error, ActionNotFinite):
                self._logged -= 1             # refused before anything moved
                raise UsageError(f"herdphys env: {exc.error}") from None
            self.error = exc
        fault = self.error is not None
        goal = sim.goal_reached
        flags = (GOAL_FLAG if goal else 0) | (FAULT_FLAG if fault else 0)
        reward = self._settle_kernel(out, state.t, (state.step - before) * self.dt, flags,
                                     *self._static)
        self.cycles += 1
        self.terminated = terminated = goal or fault
        self.truncated = truncated = not terminated and (
            state.step >= self.max_steps or self.cycles == self.max_cycles)
        self.done = done = terminated or truncated
        if done:
            self.last_metrics = self.metrics()
        return reward  # type: ignore[no-any-return]

    def _grow_log(self) -> None:
        log = self._log
        grown = np.zeros((max(1024, 2 * log.shape[0]), self._action_size))
        grown[:self._logged] = log[:self._logged]
        self._log = grown

    def info(self) -> dict[str, Any]:
        """One step's info: the same keys, with numeric leaves typed by numpy, at the reset,
        every step and the end (learners' buffers type infos from the reset's). ``t``
        (simulation seconds, float64), ``world_seed`` (the episode's world seed, int64: exact),
        ``world_seed_parts`` (the same seed as three int64 numbers below 2**24, high to low,
        so that it stays exact in a buffer that stores every info leaf as float32, as TorchRL's
        PettingZoo wrapper does) and ``reward_terms`` (the step's unweighted reward terms,
        float64 in ``TERM_NAMES`` order, all 0 at the reset; a dict of them would cost a tenth
        of the environment's overhead)."""
        return {"t": np.float64(self.state.t), "world_seed": self._seed64,
                "world_seed_parts": self._seed_parts.copy(), "reward_terms": self.terms.copy()}

    def info_v0(self) -> dict[str, Any]:
        """``herdphys/Herding-v0``'s info, in the plain Python types it always had: ``t``
        (float), ``world_seed`` (int) and ``reward_terms`` (a list of floats), the same keys
        at the reset and every step."""
        return {"t": float(self.state.t), "world_seed": self.seed,
                "reward_terms": self.terms.tolist()}

    def metrics(self) -> dict[str, Any]:
        """The run's metrics so far, as ``metrics.json`` has them (``end_reason`` is
        ``running`` before the episode ends)."""
        sim = self.sim
        assert sim is not None
        if self.error is None:
            sim.finish()
        # An episode cut short by max_cycles was stopped from outside, as by an observer.
        stopped = self.truncated and sim.state.step < self.max_steps
        return run_metrics(sim, end_reason(sim, self.error, stopped=stopped), self.error)
