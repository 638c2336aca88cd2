"""The collision-aware study: every method on the paper's map, point masses against bodies.

Each study sweep is an ordinary :func:`~herdphys.experiments.batch.sweep.run_sweep` over
``physics.collisions = false, true`` (and, for Methods 1 and 2, the gain), so the study gets the
sweep's seeds (the same seeds for every combination: paper and contact mode are compared on
the same herd starts and noise), its 95% intervals and its ``results.csv`` / ``summary.csv``.
The one difference is the run function, :func:`measured_run`: it records each run in memory
and adds the numbers of :mod:`herdphys.experiments.paper.trajectory_metrics` (the leader's
slowdown at the turns, the herd's shape, the closest approach to danger) to its metrics.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.batch.executors import Executor
from herdphys.experiments.batch.plan import RunSpec, SweepPlan, plan_sweep
from herdphys.experiments.batch.sweep import RunOutcome, SweepResult, error_text, run_sweep
from herdphys.experiments.paper.methods import (
    ADAPTIVE_GAIN,
    FENCED_LANE,
    FIELD_A,
    FIELD_WEST,
    FIXED_GAIN,
    MODES,
)

COLLISIONS = "physics.collisions"
FIXED_KEY = "controller.k_L"
ALPHA_KEY = "controller.alpha"


@dataclass(frozen=True)
class StudySweep:
    """One sweep of the study: a world, its gain values (if any), both modes."""

    name: str
    """Its folder under ``sweeps/`` and its key in the results."""
    label: str
    world: str
    gain_key: str | None = None
    gains: tuple[float, ...] = ()

    def grid(self) -> dict[str, list[Any]]:
        grid: dict[str, list[Any]] = {}
        if self.gain_key is not None:
            grid[self.gain_key] = [number(g) for g in self.gains]
        grid[COLLISIONS] = [False, True]
        return grid


@dataclass(frozen=True)
class TableRow:
    """A row of the study table: a sweep, at one gain (None: the sweep has no gain axis)."""

    label: str
    sweep: str
    gain: float | None = None


def number(value: float) -> float | int:
    """3.0 -> 3: grid values as a person writes them (``controller.k_L=3`` in results.csv)."""
    return int(value) if float(value).is_integer() else float(value)


def study_sweeps(fixed_gains: Sequence[float], alphas: Sequence[float]) -> tuple[StudySweep, ...]:
    return (
        StudySweep("method1", "Method 1 (fixed gain)", FIXED_GAIN, FIXED_KEY, tuple(fixed_gains)),
        StudySweep("method2", "Method 2 (adaptive gain)", ADAPTIVE_GAIN, ALPHA_KEY,
                   tuple(alphas)),
        StudySweep("method3-A", "Method 3 (potential field), from A", FIELD_A),
        StudySweep("method3-west", "Method 3 (potential field), from the west", FIELD_WEST),
        StudySweep("fenced-lane", "Method 1, k_L = 8, fenced lane", FENCED_LANE),
    )


def table_rows(low_gain: float, high_gain: float, alpha: float) -> tuple[TableRow, ...]:
    return (
        TableRow(f"Method 1, k_L = {low_gain:g}", "method1", low_gain),
        TableRow(f"Method 1, k_L = {high_gain:g}", "method1", high_gain),
        TableRow(f"Method 2, alpha = {alpha:g}", "method2", alpha),
        TableRow("Method 3, from A", "method3-A"),
        TableRow("Method 3, from west", "method3-west"),
        TableRow("Method 1, k_L = 8, fenced lane", "fenced-lane"),
    )


def measured_run(run: RunSpec) -> RunOutcome:
    """Run one world, recorded in memory, and add the trajectory's numbers to its metrics."""
    from herdphys.experiments.paper.trajectory_metrics import trajectory_metrics
    from herdphys.run import run_world

    try:
        result = run_world(run.world, run.source, out=run.out, force=True, record=True)
    except Exception as exc:
        return RunOutcome(None, error_text(exc))
    if result.interrupted:
        raise KeyboardInterrupt
    if result.error is not None or result.recorder is None:
        return RunOutcome(None, error_text(result.error or RuntimeError("nothing recorded")))
    metrics = dict(result.metrics)
    metrics.update(trajectory_metrics(run.world, result.recorder.arrays(), result.metrics))
    return RunOutcome(metrics, None)


@dataclass
class Study:
    """The study's sweeps, by name, and lookups into them by gain and mode."""

    sweeps: dict[str, StudySweep]
    results: dict[str, SweepResult]

    def _matches(self, name: str, row: dict[str, Any], gain: float | None, mode: str) -> bool:
        sweep = self.sweeps[name]
        if row[COLLISIONS] != (mode == "contact"):
            return False
        return sweep.gain_key is None or gain is None or float(row[sweep.gain_key]) == gain

    def summary(self, name: str, mode: str, gain: float | None = None) -> dict[str, Any]:
        """The summary row (n, mean, std, 95% interval per metric) of one combination."""
        if mode not in MODES:
            raise ValueError(f"mode {mode!r}")
        for row in self.results[name].summary:
            if self._matches(name, row, gain, mode):
                return row
        raise KeyError(f"{name}: no combination with gain {gain} in {mode} mode")

    def runs(self, name: str, mode: str, gain: float | None = None) -> list[dict[str, Any]]:
        """The ok runs of one combination, in seed order."""
        return [row for row in self.results[name].rows
                if row["status"] == "ok" and self._matches(name, row, gain, mode)]

    def gains(self, name: str) -> tuple[float, ...]:
        return self.sweeps[name].gains

    @property
    def seeds(self) -> tuple[int, ...]:
        return next(iter(self.results.values())).plan.seeds

    @property
    def base_seed(self) -> int:
        return next(iter(self.results.values())).plan.base_seed

    @property
    def failed(self) -> int:
        return sum(r.failed for r in self.results.values())


def plan_study(worlds: Path, sweeps: Sequence[StudySweep], seeds: int,
               base_seed: int | None = None) -> dict[str, SweepPlan]:
    """Every study sweep expanded and validated (a bad world fails here, before any run)."""
    return {s.name: plan_sweep(worlds / s.world, s.grid(), seeds, (), base_seed)
            for s in sweeps}


def run_study(sweeps: Sequence[StudySweep], plans: Mapping[str, SweepPlan], *,
              executor: Executor, out: Path | None = None, force: bool = False,
              progress: bool = False, log: Callable[[str], None] | None = None) -> Study:
    """Run every planned study sweep on ``executor``; with ``out``, each in ``out/<name>/``."""
    results = {}
    for sweep in sweeps:
        if log is not None:
            log(f"study: {sweep.label}")
        results[sweep.name] = run_sweep(
            sweep.world, plan=plans[sweep.name],
            out=out / sweep.name if out is not None else None,
            executor=executor, force=force, progress=progress, run=measured_run)
    return Study({s.name: s for s in sweeps}, results)
