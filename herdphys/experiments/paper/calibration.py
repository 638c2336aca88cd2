"""The herd-prediction calibration of section V.A (Figs. 5-7): how fast a herd closes on n leaders.

For each number of leaders ``n`` and each seed: the leaders are held still (controller ``hold``),
the 30 cows start at random in the world's start disc, and the separation between the herd
centre and the leaders (their centroid) is sampled every ``output.record_every`` steps until it
falls to ``stop_distance`` (the paper's ~20 m) or the world's duration ends. The approach speed
of a run is minus the least-squares slope of separation against time over its linear part:
from ``warmup`` (the herd starts at rest and needs ~5 velocity time constants, ``5 dt / (1 -
a)`` = 71 s, to reach its walking speed) to the stop. Per ``n`` the speeds are averaged over
the seeds, and ``v_n = slope * n + intercept`` is fitted to the means (Fig. 7).

Seeds: run ``k`` of every ``n`` uses :func:`herdphys.experiments.batch.plan.derive_seed` of the
world's seed and ``k``, as a sweep does, so the same starts are used for every ``n``.

For comparison, a herd far from stationary leaders walks at ``n theta1 / (m (1 - a))``
(0.0106 n m/s for 30 cows): the pair force tends to theta1 at long range, the herd averages it
over its m members, and damping a turns a steady push into a speed. Closer in, the repulsive
``theta2 / r`` term slows it, which is why a fit over 100 m -> 20 m lands a little lower.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.experiments.batch.executors import Executor
from herdphys.experiments.batch.plan import derive_seed
from herdphys.experiments.batch.runner import Kept, run_tasks
from herdphys.experiments.batch.stats import t_quantile_975
from herdphys.model.prediction import PAPER_INTERCEPT, PAPER_SLOPE
from herdphys.schema.errors import UsageError
from herdphys.schema.world import World

STOP_DISTANCE = 20.0
"""Separation (m) at which a run stops: the paper's "until the followers got close (~20m)"."""
DEFAULT_LEADERS = tuple(range(1, 9))
"""The numbers of leaders the paper fits its line to (Fig. 7: n = 1 to 8)."""
DEFAULT_RUNS = 5


@dataclass(frozen=True)
class Task:
    """One calibration run: the world (already with n robots, mode and seed) and its place."""

    n: int
    seed_index: int
    world: World
    stop_distance: float
    warmup: float


@dataclass(frozen=True)
class Curve:
    """One run's separation over time, and the approach speed fitted to it."""

    n: int
    seed_index: int
    seed: int
    t: np.ndarray
    separation: np.ndarray
    reached_stop: bool
    speed: float
    """Minus the slope of separation over time on the linear part (m/s)."""
    fit_points: int


def warmup_time(world: World) -> float:
    """How long (s) the herd takes to reach its walking speed from rest: 5 / (1 - a) steps."""
    return 5.0 * world.time.dt / (1.0 - world.herd.model.damping)


def separation_curve(task: Task) -> Curve:
    """Run one calibration world to the stop distance and fit its approach speed."""
    world = task.world
    sim = Simulation(world)
    state = sim.state
    every = world.output.record_every
    times = [state.t]
    seps = [_separation(state.herd_center, state.robots)]
    if seps[0] <= task.stop_distance:
        raise UsageError(f"{world.name}: the herd starts {seps[0]:.1f} m from the leaders, "
                         f"within the stop distance {task.stop_distance:g} m; start it farther "
                         "away")
    reached = False
    max_steps = world.max_steps
    while state.step < max_steps:
        sim.step()
        sep = _separation(state.herd_center, state.robots)
        if sep <= task.stop_distance:
            reached = True
        if reached or state.step % every == 0 or state.step == max_steps:
            times.append(state.t)
            seps.append(sep)
        if reached:
            break
    t = np.array(times)
    s = np.array(seps)
    speed, points = fit_speed(t, s, task.warmup)
    return Curve(task.n, task.seed_index, world.seed, t, s, reached, speed, points)


def _separation(center: np.ndarray, robots: np.ndarray) -> float:
    leaders = robots.mean(axis=0)
    return math.hypot(float(center[0] - leaders[0]), float(center[1] - leaders[1]))


def fit_speed(t: np.ndarray, separation: np.ndarray, warmup: float) -> tuple[float, int]:
    """Minus the least-squares slope of separation(t) for t >= warmup; (speed, points used).

    With fewer than 3 samples after the warm-up (a very fast herd), all samples are used.
    """
    use = t >= warmup
    if np.count_nonzero(use) < 3:
        use = np.ones_like(t, dtype=bool)
    slope, _, _ = fit_line(t[use], separation[use])
    return -slope, int(np.count_nonzero(use))


def fit_line(x: np.ndarray | Sequence[float], y: np.ndarray | Sequence[float]
             ) -> tuple[float, float, float]:
    """Least-squares ``y = slope x + intercept``; returns (slope, intercept, r2)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(x) < 2 or np.ptp(x) == 0.0:
        raise ValueError("a line fit needs at least two distinct x values")
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    total = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(residual ** 2)) / total if total > 0.0 else 1.0
    return float(slope), float(intercept), r2


@dataclass
class Calibration:
    """All curves of a calibration and the fit of v_n over n."""

    world: str
    mode: str
    cows: int
    leaders: tuple[int, ...]
    seeds: tuple[int, ...]
    stop_distance: float
    warmup: float
    curves: list[Curve] = field(default_factory=list)
    theta1: float = 0.0
    damping: float = 0.0

    def speeds(self, n: int) -> np.ndarray:
        return np.array([c.speed for c in self.curves if c.n == n])

    def per_n(self) -> list[dict[str, Any]]:
        out = []
        for n in self.leaders:
            speeds = self.speeds(n)
            runs = [c for c in self.curves if c.n == n]
            out.append({
                "n": n,
                "speed": float(speeds.mean()),
                "speed_std": float(speeds.std(ddof=1)) if len(speeds) > 1 else 0.0,
                "speeds": [float(v) for v in speeds],
                "seeds": [c.seed for c in runs],
                "reached_stop": [c.reached_stop for c in runs],
                "time_to_stop": [float(c.t[-1]) if c.reached_stop else None for c in runs],
            })
        return out

    def fit(self) -> tuple[float, float, float]:
        """(slope, intercept, r2) of the per-n mean speeds against n."""
        means = [float(self.speeds(n).mean()) for n in self.leaders]
        return fit_line(self.leaders, means)

    def slope_interval(self) -> tuple[float, float] | None:
        """The 95% interval of the fitted slope, or None when the runs cannot give one.

        Every run's speed is a point (n, v); their scatter about the line sets the slope's
        standard error, and Student's t with ``runs - 2`` degrees of freedom the interval. With
        the same runs for every n this line is the fit of the means (:meth:`fit`). Two runs in
        all are two points on a line, with no scatter left to measure: no interval."""
        x = np.array([c.n for c in self.curves], dtype=float)
        y = np.array([c.speed for c in self.curves], dtype=float)
        df = len(x) - 2
        if df < 1 or np.ptp(x) == 0.0:
            return None
        slope, intercept = np.polyfit(x, y, 1)
        residual = y - (slope * x + intercept)
        se = math.sqrt(float(residual @ residual) / df / float(np.sum((x - x.mean()) ** 2)))
        half = t_quantile_975(df) * se
        return float(slope - half), float(slope + half)

    def unfinished(self) -> list[Curve]:
        """Runs that ended (at the world's duration) before reaching the stop distance."""
        return [c for c in self.curves if not c.reached_stop]

    def to_json(self) -> dict[str, Any]:
        from herdphys.schema.version import __version__

        slope, intercept, r2 = self.fit()
        far_field = self.theta1 / (self.cows * (1.0 - self.damping))
        return {
            "slope": slope,
            "intercept": intercept,
            "r2": r2,
            "mode": self.mode,
            "world": self.world,
            "cows": self.cows,
            "leaders": list(self.leaders),
            "runs_per_n": len(self.seeds),
            "seeds": list(self.seeds),
            "stop_distance": self.stop_distance,
            "warmup": self.warmup,
            "per_n": self.per_n(),
            "paper": {"slope": PAPER_SLOPE, "intercept": PAPER_INTERCEPT},
            "slope_vs_paper": slope / PAPER_SLOPE - 1.0,
            "slope_interval": self.slope_interval(),
            "far_field_slope": far_field,
            "herdphys_version": __version__,
        }


def plan_tasks(worlds: dict[int, World], runs: int, stop_distance: float) -> list[Task]:
    """One task per (n, seed index), n in the order given, from worlds with n robots each."""
    tasks = []
    for n, world in worlds.items():
        warmup = warmup_time(world)
        for k in range(runs):
            seeded = world.model_copy(update={"seed": derive_seed(world.seed, k)})
            tasks.append(Task(n, k, seeded, stop_distance, warmup))
    return tasks


def task_key(task: Task) -> str:
    """A task's name in a :class:`~herdphys.experiments.batch.runner.Kept` file."""
    return Kept.key((task.n, task.seed_index))


def calibrate(worlds: dict[int, World], runs: int = DEFAULT_RUNS,
              stop_distance: float = STOP_DISTANCE, workers: int | None = None,
              progress: Callable[[Curve], None] | None = None,
              executor: str | Executor | None = None,
              kept: Kept[Curve] | None = None) -> Calibration:
    """Run every (n, seed) and collect the curves, in (n, seed) order whatever the executor,
    so the fit (and ``calibration.json``) is the same bits on any of them.

    ``worlds`` maps each n to its calibration world (n robots, leaders held, mode set).
    ``executor``: ``processes`` (the default, ``workers`` of them), ``serial``, ``dask-local``,
    ``dask://HOST:PORT``, or an :class:`Executor` to run on and leave open (a caller running
    several experiments starts its workers once). ``kept`` holds the curves an interrupted
    calibration finished (they are not run again) and gets each new one as it finishes.
    """
    if not worlds:
        raise ValueError("no numbers of leaders to calibrate")
    first = next(iter(worlds.values()))
    tasks = plan_tasks(worlds, runs, stop_distance)
    done = {} if kept is None else {k: c for t in tasks
                                    if (c := kept.get(k := task_key(t))) is not None}
    todo = [t for t in tasks if task_key(t) not in done]

    def each(task: Task, curve: Curve) -> None:
        if kept is not None:
            kept.add(task_key(task), curve)
        if progress is not None:
            progress(curve)

    for task, curve in zip(todo, run_tasks(separation_curve, todo, executor=executor,
                                           workers=workers, each=each), strict=True):
        done[task_key(task)] = curve
    ordered = [done[task_key(t)] for t in tasks]
    return Calibration(
        world=first.name,
        mode=first.mode,
        cows=first.herd.size,
        leaders=tuple(worlds),
        seeds=tuple(t.world.seed for t in tasks[:runs]),
        stop_distance=stop_distance,
        warmup=warmup_time(first),
        curves=ordered,
        theta1=first.herd.model.theta1,
        damping=first.herd.model.damping,
    )


def curve_data(curve: Curve) -> dict[str, Any]:
    """A curve as JSON data, exactly (every float as its shortest repr)."""
    return {"n": curve.n, "seed_index": curve.seed_index, "seed": curve.seed,
            "t": curve.t.tolist(), "separation": curve.separation.tolist(),
            "reached_stop": curve.reached_stop, "speed": curve.speed,
            "fit_points": curve.fit_points}


def curve_from(data: dict[str, Any]) -> Curve:
    """The curve :func:`curve_data` wrote, the same bits."""
    return Curve(int(data["n"]), int(data["seed_index"]), int(data["seed"]),
                 np.array(data["t"], dtype=float), np.array(data["separation"], dtype=float),
                 bool(data["reached_stop"]), float(data["speed"]), int(data["fit_points"]))


def kept_curves(path: Path, worlds: dict[int, World], runs: int,
                stop_distance: float) -> Kept[Curve]:
    """The file that keeps a calibration's finished curves, named by what decides them (the
    worlds, the runs per n and the stop distance), so another calibration's is refused."""
    worlds_text = json.dumps([[n, w.model_dump(mode="json")] for n, w in worlds.items()],
                             sort_keys=True)
    identity = {"herdphys_calibration_runs": 1, "runs": runs, "stop_distance": stop_distance,
                "worlds_sha256": hashlib.sha256(worlds_text.encode()).hexdigest()}
    return Kept(path, identity, curve_data, curve_from)


def curves_csv(calibration: Calibration) -> str:
    """The separation curves in long form: ``n,seed_index,seed,t,separation`` per sample."""
    lines = ["n,seed_index,seed,t,separation"]
    for c in calibration.curves:
        for t, s in zip(c.t, c.separation, strict=True):
            lines.append(f"{c.n},{c.seed_index},{c.seed},{t:g},{s:.6f}")
    return "\n".join(lines) + "\n"
