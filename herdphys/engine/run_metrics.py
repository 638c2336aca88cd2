"""A run's metrics: one instance of every registered reporter, and the buffers the compiled
:func:`~herdphys.engine.metrics.observe` updates each step, read by name.

The simulation builds one :class:`Metrics` per run, calls ``observe(*metrics.kernel_args)`` and
:meth:`Metrics.watch` after each step, and the run's contract (:mod:`herdphys.run.contract`)
asks :meth:`Metrics.results` for ``metrics.json``. Nothing here is computed per step in
Python unless a registered reporter asks for it (overrides ``observe``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from herdphys.engine.contacts import N_EVENTS
from herdphys.engine.metrics import (
    FIRST_SUM,
    MARK,
    MAX_COW_SPEED,
    PARAM,
    ROW,
    SHIPPED,
    SLOT,
    TELEMETRY,
    Limits,
)
from herdphys.engine.reporter import (
    METRICS,
    MetricError,
    MetricState,
    Reporter,
    metric_class,
    plain,
)
from herdphys.model.mapgeometry import MapGeometry
from herdphys.model.robots import Formation
from herdphys.model.split import HerdSplit
from herdphys.model.state import SimState
from herdphys.schema.errors import SimulationError
from herdphys.schema.registry import RegistrationError
from herdphys.schema.world import World


def reporter_classes() -> list[type[Reporter]]:
    """Every registered metric in ``metrics.json``'s order: the shipped ones, then the rest
    by name."""
    shipped = {r.name for r in SHIPPED}
    return [*SHIPPED, *(metric_class(name) for name in METRICS.names() if name not in shipped)]


class Metrics:
    """A run's metrics: the buffers :func:`observe` updates, read by name, and one instance of
    every registered reporter.

    Built by the simulation with the run's world, state, controller telemetry (values and
    names), formation and contact events (None where nothing touches).
    """

    def __init__(self, world: World, state: SimState, telemetry: np.ndarray,
                 telemetry_names: tuple[str, ...], formation: Formation,
                 events: np.ndarray | None, contact: bool) -> None:
        geometry = state.geometry
        self.state = state
        self.danger_names = geometry.regions.names
        self.has_path = geometry.path is not None
        self.has_leader = state.n > 0
        self.followers = max(state.n - 1, 0)
        self.rigid = formation.rigid
        self.telemetry_names = telemetry_names
        self.dt = world.time.dt
        self.contact = contact
        k = len(self.danger_names)
        self.marks = np.zeros((len(MARK), state.m, k), dtype=np.uint8)
        self.ints = np.zeros((len(ROW), k), dtype=np.int64)
        t = len(telemetry_names)
        self.floats = np.zeros(TELEMETRY + t + k)
        self.floats[TELEMETRY + t:] = np.inf
        self.center = self.floats[SLOT.center_x:SLOT.center_y + 1]
        self.counts = self.ints[ROW.counts]
        self.entries = self.ints[ROW.entries]
        self.inside_steps = self.ints[ROW.inside_steps]
        self.touches = self.ints[ROW.touches]
        self.telemetry_sums = self.floats[TELEMETRY:TELEMETRY + t]
        self.closest_approach = self.floats[TELEMETRY + t:]
        self.min_cow_distance = math.inf
        self.time_to_goal: float | None = None
        self.split: HerdSplit | None = HerdSplit.from_world(world)
        """Whether the herd holds together (:mod:`herdphys.model.split`), observed every
        ``split_every`` steps: grouping the cows costs about a herd-force pass."""
        self.split_every = world.output.record_every
        self.limits = Limits.of(world, geometry)
        self.kernel_args = self._kernel_args(geometry, telemetry, formation, events, world)
        """:func:`observe`'s arguments (the simulation calls it with them every step)."""
        self.view = MetricState(state, world, self)
        self.reporters = [self._build(cls) for cls in reporter_classes()]
        self.watchers = tuple(r for r in self.reporters if r.observes_steps())
        """The reporters :meth:`watch` calls every step (plugins'; none of the shipped)."""
        means = {f"mean_{name}" for name in telemetry_names}
        clash = [r.name for r in self.reporters if r.name in means]
        if clash:
            raise RegistrationError(f"metric '{clash[0]}' has the name the controller's "
                                    "telemetry is averaged under")

    def _build(self, cls: type[Reporter]) -> Reporter:
        try:
            return cls()
        except Exception as exc:
            raise MetricError(self.state.step, cls.name, "__init__", exc) from exc

    def _kernel_args(self, geometry: MapGeometry, telemetry: np.ndarray, formation: Formation,
                     events: np.ndarray | None, world: World) -> tuple[Any, ...]:
        params = np.zeros(len(PARAM))
        path, goal, limits = geometry.path, geometry.goal, self.limits
        params[PARAM.bound] = path.bound if path is not None else np.inf
        if goal is not None:
            params[PARAM.goal_x], params[PARAM.goal_y] = goal.center
            params[PARAM.goal_r] = goal.radius
        else:
            params[PARAM.goal_r] = -1.0
        params[PARAM.cow_r] = world.herd.radius if self.contact else -1.0
        params[PARAM.cow_v2] = MAX_COW_SPEED ** 2
        params[PARAM.robot_v2] = limits.robot_speed ** 2
        params[PARAM.x_lo], params[PARAM.x_hi] = limits.x_lo, limits.x_hi
        params[PARAM.y_lo], params[PARAM.y_hi] = limits.y_lo, limits.y_hi
        params[PARAM.dt] = self.dt
        params[PARAM.rigid] = 1.0 if self.rigid else 0.0
        regions, state = geometry.regions, self.state
        return (
            state.positions, state.velocities, state.m,
            path.points if path is not None else np.zeros((0, 2)),
            path.cum if path is not None else np.zeros(0),
            regions.kinds, regions.circles, regions.verts, regions.offsets,
            params, self.marks, self.ints, self.floats, telemetry,
            formation.offsets, state.robot_flags, state.commands,
            events if events is not None else np.zeros(N_EVENTS),
        )

    # The running values, by name (the recorder's columns, a plugin's reads).

    @property
    def deviation_now(self) -> float:
        return float(self.floats[SLOT.deviation_now])

    @property
    def lead_now(self) -> float:
        return float(self.floats[SLOT.lead_now])

    @property
    def formation_error_now(self) -> float:
        return float(self.floats[SLOT.formation_error_now])

    @property
    def strikes_so_far(self) -> int:
        return int(self.floats[SLOT.robot_cow_strikes])

    @property
    def leader_blocked_so_far(self) -> float:
        return float(self.floats[SLOT.leader_blocked_seconds])

    @property
    def observed_steps(self) -> float:
        return max(float(self.floats[SLOT.observed_steps]), 1.0)

    # What the simulation calls.

    def fault(self, status: int) -> SimulationError:
        """The error for a state :func:`observe` found not physical."""
        return self.limits.fault(status, self.state)

    def start(self) -> None:
        """After the start state is observed: zero what accumulates over steps (the start
        state is observed, not counted) and reset every reporter."""
        self.ints[ROW.entries:] = 0
        self.floats[FIRST_SUM:TELEMETRY + len(self.telemetry_names)] = 0.0
        for reporter in self.reporters:
            try:
                reporter.reset(self.view)
            except Exception as exc:
                raise MetricError(self.state.step, reporter.name, "reset", exc) from exc

    def watch(self) -> None:
        """The step's state to every reporter that observes steps."""
        view = self.view
        for reporter in self.watchers:
            try:
                reporter.observe(view)
            except Exception as exc:
                raise MetricError(self.state.step, reporter.name, "observe", exc) from exc

    def see_herd(self, step: int, cows: np.ndarray) -> None:
        """The herd's grouping, every ``split_every`` steps (the simulation calls it)."""
        if self.split is not None and step % self.split_every == 0:
            self.split.observe(cows, self.split_every * self.dt)

    def see_closest_cows(self, distance: float) -> None:
        """The closest pair of cows of a state (the herd-force pass measures it)."""
        if distance < self.min_cow_distance:
            self.min_cow_distance = distance

    def reach_goal(self, t: float) -> None:
        if self.time_to_goal is None:
            self.time_to_goal = t

    def results(self) -> dict[str, Any]:
        """Every reporter's result by name, in order, then the telemetry means: the part of
        ``metrics.json`` between the run's header and its ending (:mod:`herdphys.run.contract`)."""
        out: dict[str, Any] = {}
        for reporter in self.reporters:
            try:
                out[reporter.name] = plain(reporter.result())
            except Exception as exc:
                raise MetricError(self.state.step, reporter.name, "result", exc) from exc
        for k, name in enumerate(self.telemetry_names):
            out[f"mean_{name}"] = float(self.telemetry_sums[k] / self.observed_steps)
        return out
