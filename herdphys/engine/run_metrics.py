"""A run's metrics: one instance of every registered reporter, and the buffers the compiled
:func:`~herdphys.engine.metrics.observe` updates each step, read by name.

The simulation builds one :class:`Metrics` per run, calls ``observe(*metrics.kernel_args)`` and
:meth:`Metrics.watch` after each step, and the run's contract (:mod:`herdphys.run.contract`)
asks :meth:`Metrics.results` for ``metrics.json``. Nothing here is computed per step in
Python unless a registered reporter asks for it (overrides ``observe``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from herdphys.engine.contacts import N_EVENTS
from herdphys.engine.metrics import (
    FAR_AWAY,
    FAR_OUTSIDE,
    MAX_COW_SPEED,
    NOT_FINITE,
    PARAM,
    SHIPPED,
    TOO_FAST,
    Tally,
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
from herdphys.model.perception import Perception
from herdphys.model.robots import Formation
from herdphys.model.state import SimState
from herdphys.schema.errors import SimulationError
from herdphys.schema.registry import RegistrationError
from herdphys.schema.world import World


@dataclass(frozen=True)
class Limits:
    """Where a state stops being physical (:mod:`herdphys.engine.metrics` says why), computed
    once per run."""

    robot_speed: float
    """m/s: ten times the drive's top speed, or the map's diagonal per step if that is more."""
    x_lo: float
    x_hi: float
    y_lo: float
    y_hi: float

    @classmethod
    def of(cls, world: World, geometry: MapGeometry) -> Limits:
        diagonal = float(np.hypot(geometry.width, geometry.height))
        far = FAR_OUTSIDE * max(geometry.width, geometry.height)
        return cls(max(10.0 * world.robots.drive.max_speed, diagonal / world.time.dt),
                   -far, geometry.width + far, -far, geometry.height + far)

    def fault(self, status: int, state: SimState) -> SimulationError:
        """The error naming the first body that made :func:`observe` return ``status``."""
        pos, vel = state.positions, state.velocities
        speed = np.hypot(vel[:, 0], vel[:, 1])
        if status == NOT_FINITE:
            bad = ~(np.isfinite(pos).all(axis=1) & np.isfinite(vel).all(axis=1))
            what = "has a non-finite state"
        elif status == TOO_FAST:
            limits = np.full(len(speed), self.robot_speed)
            limits[: state.m] = MAX_COW_SPEED
            bad = speed > limits
            what = "moves faster than any body can"
        else:
            assert status == FAR_AWAY
            bad = ((pos[:, 0] < self.x_lo) | (pos[:, 0] > self.x_hi)
                   | (pos[:, 1] < self.y_lo) | (pos[:, 1] > self.y_hi))
            what = f"is more than {FAR_OUTSIDE:g} map sizes outside the map"
        i = int(np.flatnonzero(bad)[0])
        who = f"cow {i}" if i < state.m else f"robot {i - state.m}"
        p, v = pos[i], vel[i]
        return SimulationError(
            state.step,
            f"{who} {what} (position ({p[0]:.6g}, {p[1]:.6g}) m, velocity ({v[0]:.6g}, "
            f"{v[1]:.6g}) m/s, speed {speed[i]:.6g} m/s)",
        )


RUNNING_FACTOR = 3.0
"""``metrics.running_speed``'s default is this many times the herd model's walking speed: a
cow three times as fast as it walks has left a walk (cattle walk at about 1 m/s and trot from
about 2.5; docs/welfare.md)."""


def running_speed(world: World, walking_speed: float) -> float:
    """The speed (m/s) above which a cow counts as running (``metrics.running_speed``)."""
    given = world.metrics.running_speed
    return float(given) if given is not None else RUNNING_FACTOR * walking_speed


def reporter_classes() -> list[type[Reporter]]:
    """Every registered metric in ``metrics.json``'s order: the shipped ones, then the rest
    by name."""
    shipped = {r.name for r in SHIPPED}
    return [*SHIPPED, *(metric_class(name) for name in METRICS.names() if name not in shipped)]


class Metrics(Tally):
    """A run's metrics: the :class:`~herdphys.engine.metrics.Tally` the compiled observe
    updates, one instance of every registered reporter, and what the simulation calls.

    Built by the simulation with the run's world, state, controller telemetry (values and
    names), formation and contact events (None where nothing touches).
    """

    def __init__(self, world: World, state: SimState, telemetry: np.ndarray,
                 telemetry_names: tuple[str, ...], formation: Formation,
                 events: np.ndarray | None, contact: bool,
                 perception: Perception | None = None, walking_speed: float = 0.0) -> None:
        super().__init__(world, state, telemetry_names, formation.rigid, contact)
        geometry = state.geometry
        self.limits = Limits.of(world, geometry)
        self.perception = perception if perception is not None else Perception(world)
        self.running_speed = running_speed(world, walking_speed)
        """m/s: ``metrics.running_speed``, or three times the herd model's walking speed."""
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
        if goal is not None and goal.observed_by_kernel:  # else the simulation asks the goal
            params[PARAM.goal_x], params[PARAM.goal_y] = goal.center
            params[PARAM.goal_r] = goal.radius
        else:
            params[PARAM.goal_r] = -1.0
        params[PARAM.cow_r] = world.herd.radius if self.contact else -1.0
        params[PARAM.cow_v2] = MAX_COW_SPEED ** 2
        params[PARAM.robot_v2] = limits.robot_speed * limits.robot_speed   # inf past a double
        params[PARAM.x_lo], params[PARAM.x_hi] = limits.x_lo, limits.x_hi
        params[PARAM.y_lo], params[PARAM.y_hi] = limits.y_lo, limits.y_hi
        params[PARAM.dt] = self.dt
        params[PARAM.rigid] = 1.0 if self.rigid else 0.0
        params[PARAM.run_v2] = self.running_speed ** 2
        perception = self.perception
        params[PARAM.flight_r] = -1.0 if perception.members else perception.radius
        params[PARAM.map_w], params[PARAM.map_h] = geometry.width, geometry.height
        params[PARAM.blind_cos] = perception.blind_cos
        regions, state = geometry.regions, self.state
        return (
            state.positions, state.velocities, state.m,
            path.points if path is not None else np.zeros((0, 2)),
            path.cum if path is not None else np.zeros(0),
            regions.kinds, regions.circles, regions.verts, regions.offsets,
            params, self.marks, self.ints, self.floats, telemetry,
            formation.offsets, state.robot_flags, state.commands,
            events if events is not None else np.zeros(N_EVENTS),
            perception.evader, perception.radii, perception.heading,
        )

    # What the simulation calls.

    def fault(self, status: int) -> SimulationError:
        """The error for a state :func:`observe` found not physical."""
        return self.limits.fault(status, self.state)

    def start(self) -> None:
        """After the start state is observed: zero what accumulates over steps (the start
        state is observed, not counted) and reset every reporter."""
        self.clear_sums()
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
