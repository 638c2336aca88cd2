"""The metric interface: a :class:`Reporter` measures one key of ``metrics.json`` over a run.

Mesa declares a model's reporters by name; herdphys does the same with classes. Subclass
:class:`Reporter`, give it a ``name`` (and a ``unit`` and a ``meaning``), and register it::

    @register_metric
    class MeanCowSpeed(Reporter):
        name = "mean_cow_speed"
        unit = "m/s"
        ...

Every run then builds one instance (with no arguments) and calls, in this order:

* ``reset(state)`` once, after the start state is observed and before the first step;
* ``observe(state)`` after every step, once the bodies moved and the shipped metrics observed
  the new state (a reporter that does not override it is never called per step: the shipped
  ones read what the compiled observe accumulated, :mod:`herdphys.engine.metrics`);
* ``result()`` when ``metrics.json`` is written (possibly more than once: an environment asks
  for its metrics so far). It returns a JSON value: a bool, int, float, str, None, or a dict or
  list of them; numpy numbers become Python numbers and a float that is not finite ``null``.

A registered metric is in every later run of the process, in ``metrics.json`` after the
shipped ones (by name), and so in each sweep's rows. A plugin file registers it, as it
registers controllers (``plugins:`` in a world, ``--plugin`` on a command: see
docs/controllers.md, "Metrics"). A name taken already is an error naming the file that took it;
so is a key the run's header writes (:data:`RESERVED`).

What ``state`` (a :class:`MetricState`) gives a reporter: ``sim``, the
:class:`~herdphys.model.state.SimState` after the step (positions, velocities, commands, robot
flags, contacts, ...; views: read them, copy what you keep, never write them), the shortcuts
``cows``, ``cow_velocities``, ``robots``, ``robot_velocities`` and ``herd_center`` into it,
``t`` (s) and ``step``, ``dt`` (s), ``world`` (the validated world), ``geometry`` (the map's
built geometry) and ``metrics``, the shipped metrics' running values by name
(``deviation_now``, ``lead_now``, ``formation_error_now``, ``counts``, ``entries``,
``min_cow_distance``, ``time_to_goal``: :class:`RunningMetrics`).
"""

from __future__ import annotations

import math
import traceback
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal, Protocol, TypeVar

import numpy as np

from herdphys.schema.errors import HerdphysError, SimulationError
from herdphys.schema.registry import RegistrationError, Registry

if TYPE_CHECKING:
    from herdphys.model.mapgeometry import MapGeometry
    from herdphys.model.state import SimState
    from herdphys.schema.world import World

R = TypeVar("R", bound="type[Reporter]")

RESERVED = frozenset({"world", "method", "mode", "seed", "cows", "robots", "wall_time_s",
                      "steps_per_second", "complete", "end_reason", "error",
                      "herdphys_version"})
"""Keys of ``metrics.json`` the run itself writes (:mod:`herdphys.run.contract`): no metric
may take them."""


class RunningMetrics(Protocol):
    """The shipped metrics' running values a reporter may read
    (:class:`herdphys.engine.metrics.Tally` has them, and more)."""

    counts: np.ndarray
    """(k,) cows inside each danger region now."""
    entries: np.ndarray
    """(k,) entries into each danger region so far."""
    min_cow_distance: float
    time_to_goal: float | None

    @property
    def deviation_now(self) -> float:
        """The herd centre's distance from the path now (m)."""

    @property
    def lead_now(self) -> float:
        """How far the leader is ahead of the herd along the path now (m)."""

    @property
    def formation_error_now(self) -> float:
        """The followers' mean distance from their formation slots now (m)."""


class MetricState:
    """What a reporter reads each step (see the module's docs)."""

    def __init__(self, sim: SimState, world: World, metrics: RunningMetrics) -> None:
        self.sim = sim
        self.world = world
        self.dt: float = world.time.dt
        self.geometry: MapGeometry = sim.geometry
        self.metrics = metrics

    @property
    def t(self) -> float:
        return self.sim.t

    @property
    def step(self) -> int:
        return self.sim.step

    @property
    def cows(self) -> np.ndarray:
        return self.sim.cows

    @property
    def cow_velocities(self) -> np.ndarray:
        return self.sim.cow_velocities

    @property
    def robots(self) -> np.ndarray:
        return self.sim.robots

    @property
    def robot_velocities(self) -> np.ndarray:
        return self.sim.robot_velocities

    @property
    def herd_center(self) -> np.ndarray:
        return self.sim.herd_center


Better = Literal["lower", "higher"] | None
"""Which way a metric is better (:attr:`Reporter.better`)."""


class Reporter:
    """One key of ``metrics.json``, measured over a run (see the module's docs)."""

    name: ClassVar[str]
    """The key in ``metrics.json`` (letters, digits and underscores)."""
    unit: ClassVar[str] = ""
    """Its unit, for people (``m``, ``s``, ``cow s``; empty for counts and shares)."""
    meaning: ClassVar[str] = ""
    """One line saying what it measures."""
    label: ClassVar[str | None] = None
    """Its name in the terminal's summary (None: the name with spaces)."""
    terminal: ClassVar[bool] = True
    """Whether the terminal's summary shows it on a line of its own (when it has a value)."""
    elsewhere: ClassVar[str] = ""
    """Where the summary shows a metric it gives no line of its own (``terminal = False``),
    such as ``on the steps' line``: no metric is in ``metrics.json`` alone without a reason."""
    headline: ClassVar[bool] = False
    """Shown in the terminal's summary even without a value (as ``-``)."""
    contact_only: ClassVar[bool] = False
    """Only contact mode can make it non-zero (the terminal hides it in paper mode)."""
    better: ClassVar[Better] = None
    """Which way is better when two runs are compared: ``"lower"``, ``"higher"``, or None for
    neither (a matter of taste, such as the lead distance). ``compare`` marks a clear
    difference ✓ or ✗ by it and writes it in ``paired.csv``, for a plugin's metric too."""
    better_within: ClassVar[Mapping[str, Better]] = {}
    """For a metric whose value is a mapping (``danger``: a region's ``entries``, ...): which
    way each leaf key is better, by the leaf's name."""
    unit_within: ClassVar[Mapping[str, str]] = {}
    """For a metric whose value is a mapping: each leaf key's unit, by the leaf's name."""

    def reset(self, state: MetricState) -> None:
        """Start measuring: ``state`` is the run's start state."""

    def observe(self, state: MetricState) -> None:
        """Take in one step's state."""

    def result(self) -> Any:
        """The value ``metrics.json`` reports (may be asked for more than once)."""
        raise NotImplementedError(f"{type(self).__name__} must define result()")

    @classmethod
    def observes_steps(cls) -> bool:
        """Whether the run must call :meth:`observe` every step (it is overridden)."""
        return cls.observe is not Reporter.observe

    @classmethod
    def terminal_rows(cls, metrics: Mapping[str, Any]) -> list[tuple[str, str]]:
        """The lines (label, text) the terminal's summary shows for this metric."""
        value = metrics.get(cls.name)
        if not cls.terminal or (value is None and not cls.headline):
            return []
        return [(cls.label or cls.name.replace("_", " "), format_value(value, cls.unit))]


@dataclass(frozen=True)
class Described:
    """What a key of ``metrics.json`` (or a flattened leaf, ``danger.D1.entries``) declares of
    itself through its reporter: what the comparison's tables, figures and report show."""

    key: str
    label: str
    """For people: the reporter's label (``robot-cow strikes``), else the key with spaces."""
    unit: str
    better: Better
    meaning: str


def describe(key: str) -> Described | None:
    """``key``'s declaration, from the reporter registered under its first part (a plugin's
    too; ``danger.D1.entries`` asks the ``danger`` reporter about ``entries``); None for a key
    no reporter owns (the run header's, a controller's telemetry mean)."""
    head, _, rest = key.partition(".")
    found = METRICS.get(head)
    if found is None:
        return None
    reporter = found.build
    if rest:
        leaf = rest.rpartition(".")[2]
        return Described(key, key.replace(".", " ").replace("_", " "),
                         reporter.unit_within.get(leaf, ""), reporter.better_within.get(leaf),
                         "")
    return Described(key, reporter.label or key.replace("_", " "), reporter.unit,
                     reporter.better, reporter.meaning)


METRICS: Registry[type[Reporter], type[Reporter]] = Registry("metric")
"""Every registered metric, shipped or from a plugin."""


def register_metric(reporter: R) -> R:
    """Report ``reporter`` in every run's ``metrics.json`` from now on (usable as a class
    decorator). Raises :class:`~herdphys.schema.registry.RegistrationError` for a name taken
    by another class or by the run's header."""
    if not (isinstance(reporter, type) and issubclass(reporter, Reporter)):
        raise RegistrationError(f"register_metric takes a Reporter subclass, got {reporter!r}")
    name = getattr(reporter, "name", None)
    if not isinstance(name, str) or not name.isidentifier():
        raise RegistrationError(f"{reporter.__name__}.name must be a key of letters, digits "
                                f"and underscores, got {name!r}")
    if name in RESERVED:
        raise RegistrationError(f"metric '{name}' ({reporter.__name__}): metrics.json's run "
                                "header writes that key")
    METRICS.add(name, reporter, reporter)
    return reporter


class UnknownMetric(HerdphysError):
    """A metric name nobody registered."""


def metric_class(name: str) -> type[Reporter]:
    """The reporter registered as ``name``; an error with "did you mean" if there is none."""
    found = METRICS.get(name)
    if found is None:
        raise UnknownMetric(METRICS.unknown(name))
    return found.build


class MetricError(SimulationError):
    """A reporter raised during a run: a fault, naming the metric and where it raised."""

    def __init__(self, step: int, name: str, during: str, error: Exception) -> None:
        frames = traceback.extract_tb(error.__traceback__)
        where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
        super().__init__(step, f"metric '{name}' raised in {during}(): "
                               f"{type(error).__name__}: {error}{where}")


def plain(value: Any) -> Any:
    """A reporter's result as JSON holds it: numpy numbers and arrays become Python ones, a
    float that is not finite ``None``."""
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def format_value(value: Any, unit: str = "") -> str:
    """A value for a person reading the terminal: ``-`` for none, yes/no, 3 decimals."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    suffix = f" {unit}" if unit else ""
    if isinstance(value, float):
        return f"{value:.3f}{suffix}" if abs(value) < 1000 else f"{value:.0f}{suffix}"
    return f"{value}{suffix}"
