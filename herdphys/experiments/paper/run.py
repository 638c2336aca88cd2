"""The paper in one call: its figures regenerated from simulation, the numbers behind them and
the collision-aware study, into one folder (``herdphys paper --out DIR``).

Stages, all on one executor (the workers start once):

1. the calibration of section V.A (Figs. 5-7), paper mode;
2. one recorded run per controller figure (Figs. 4, 10, 13), in paper and contact mode, on seed
   index 0 (the same seed as the first run of the study's sweeps, so a figure is a row of the
   table);
3. the study (:mod:`herdphys.experiments.paper.study`): every method over the seeds in both modes,
   and the gain sweeps of Methods 1 and 2;
4. the figures, then the findings (:mod:`herdphys.experiments.paper.findings`) and the report
   (:mod:`herdphys.experiments.paper.report`).

The folder::

    DIR/report.md, report.json     written last: a folder with report.md is a finished run
    DIR/figures/                   fig1_pair_force.png ... study_tradeoff.png (and SVGs)
    DIR/calibration/               calibration.json, separation.csv
    DIR/runs/<figure run>/         run folders (world.yaml, metrics.json, trajectory.npz)
    DIR/sweeps/<study sweep>/      sweep folders (sweep.json, results.csv, summary.csv)
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from herdphys.experiments.batch.executors import Executor
from herdphys.experiments.batch.plan import SweepPlan, derive_seed
from herdphys.experiments.batch.runner import run_tasks
from herdphys.experiments.paper.methods import (
    ADAPTIVE_GAIN,
    CALIBRATION,
    FIELD_A,
    FIELD_WEST,
    FIXED_GAIN,
    MODES,
    collisions_override,
)
from herdphys.experiments.paper.study import StudySweep
from herdphys.schema.errors import HerdphysError, UsageError
from herdphys.schema.world import World

FULL_GAINS = (1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 15, 20)
FULL_ALPHAS = (2, 3, 5, 8, 10, 15, 20, 30)
QUICK_GAINS = (3, 5, 8, 10)
QUICK_ALPHAS = (3, 10, 20)
FULL_SEEDS, QUICK_SEEDS = 20, 3
FULL_CALIBRATION_RUNS, QUICK_CALIBRATION_RUNS = 10, 5
REPORT_MD, REPORT_JSON = "report.md", "report.json"
FIGURES, CALIBRATION_DIR, RUNS, SWEEPS = "figures", "calibration", "runs", "sweeps"
FORMAT = 1


class StudyFailed(HerdphysError):
    """Some study runs failed (a simulation fault): the report would miss their numbers."""

    exit_code = 1


@dataclass(frozen=True)
class PaperSettings:
    """What a paper run runs: seeds, gains, the calibration's size, the figures' gains."""

    quick: bool
    seeds: int
    base_seed: int | None
    fixed_gains: tuple[float, ...]
    alphas: tuple[float, ...]
    calibration_runs: int
    calibration_leaders: tuple[int, ...] = tuple(range(1, 9))
    low_gain: float = 3.0
    high_gain: float = 10.0
    low_alpha: float = 3.0
    high_alpha: float = 20.0
    compare_at: float = 10.0
    """Method 2's alpha and Method 1's k_L compared in Fig. 10's numbers."""

    @classmethod
    def choose(cls, quick: bool, seeds: int | None = None,
               base_seed: int | None = None) -> PaperSettings:
        """The full run (20 seeds, 12 gains, 8 alphas) or the quick one (3 seeds, 4 and 3)."""
        if seeds is not None and seeds < 2:
            raise UsageError(f"--seeds {seeds}: must be >= 2 (an interval needs two runs)")
        if base_seed is not None and base_seed < 0:
            raise UsageError(f"--seed {base_seed}: must be >= 0")
        if quick:
            return cls(True, seeds or QUICK_SEEDS, base_seed, QUICK_GAINS, QUICK_ALPHAS,
                       QUICK_CALIBRATION_RUNS)
        return cls(False, seeds or FULL_SEEDS, base_seed, FULL_GAINS, FULL_ALPHAS,
                   FULL_CALIBRATION_RUNS)

    def __post_init__(self) -> None:
        for value, grid, what in ((self.low_gain, self.fixed_gains, "k_L"),
                                  (self.high_gain, self.fixed_gains, "k_L"),
                                  (self.compare_at, self.fixed_gains, "k_L"),
                                  (self.low_alpha, self.alphas, "alpha"),
                                  (self.high_alpha, self.alphas, "alpha"),
                                  (self.compare_at, self.alphas, "alpha")):
            if value not in grid:
                raise ValueError(f"{what} = {value:g} is shown but not swept")


@dataclass(frozen=True)
class FigureRun:
    """One recorded run behind a controller figure."""

    name: str
    figure: str
    mode: str
    world: World = field(repr=False)
    out: Path | None = None
    """Its run folder (set when the output folder is known)."""


def figure_runs(worlds: Path, settings: PaperSettings) -> list[FigureRun]:
    """The runs of Figs. 4, 10 and 13, in both modes, on seed index 0."""
    from herdphys.io.loading import load_world

    specs = [
        ("fig4", f"kL{settings.low_gain:g}", FIXED_GAIN, f"controller.k_L={settings.low_gain:g}"),
        ("fig4", f"kL{settings.high_gain:g}", FIXED_GAIN,
         f"controller.k_L={settings.high_gain:g}"),
        ("fig10", f"alpha{settings.low_alpha:g}", ADAPTIVE_GAIN,
         f"controller.alpha={settings.low_alpha:g}"),
        ("fig10", f"alpha{settings.high_alpha:g}", ADAPTIVE_GAIN,
         f"controller.alpha={settings.high_alpha:g}"),
        ("fig13", "A", FIELD_A, None),
        ("fig13", "west", FIELD_WEST, None),
    ]
    out = []
    for mode in MODES:
        for figure, tag, world_file, override in specs:
            overrides = [collisions_override(mode), *([override] if override else [])]
            world = load_world(worlds / world_file, overrides)
            base = world.seed if settings.base_seed is None else settings.base_seed
            world = world.model_copy(update={"seed": derive_seed(base, 0)})
            name = f"{figure}-{tag}-{mode}"
            out.append(FigureRun(name, figure, mode, world))
    return out


def record_figure_run(task: FigureRun) -> dict[str, Any]:
    """Run and write one figure run's folder (a worker process calls this)."""
    from herdphys.run import run_world

    result = run_world(task.world, task.name, out=task.out, force=True, record=True)
    if result.interrupted:
        raise KeyboardInterrupt
    if result.error is not None:
        raise result.error
    return result.metrics


def calibration_worlds(worlds: Path, settings: PaperSettings) -> dict[int, World]:
    """The calibration world with n leaders held still, paper mode, for each n."""
    from herdphys.io.loading import load_world

    fixed = ["controller={method: hold}", collisions_override("paper")]
    return {n: load_world(worlds / CALIBRATION, [*fixed, f"robots.count={n}"],
                          settings.base_seed)
            for n in settings.calibration_leaders}


Log = Callable[[str], None]


@dataclass
class Stages:
    """Wall time per stage, for the report (and a reader deciding between --quick and not)."""

    seconds: dict[str, float] = field(default_factory=dict)
    _start: float = field(default_factory=time.perf_counter)

    def done(self, name: str) -> None:
        now = time.perf_counter()
        self.seconds[name] = round(now - self._start, 2)
        self._start = now


@dataclass(frozen=True)
class PaperPlan:
    """Everything a paper run will run, loaded and validated before anything is written."""

    settings: PaperSettings
    worlds: Path
    calibration: dict[int, World]
    figure_runs: tuple[FigureRun, ...]
    sweeps: tuple[StudySweep, ...]
    sweep_plans: dict[str, SweepPlan]
    fixed: World
    """Method 1's world: the map, the bound and the herd model of Figs. 1 and 4."""
    field_world: World
    """Method 3's world from A: the field of Fig. 12."""

    @property
    def size(self) -> int:
        """How many runs (calibration, figure runs, study)."""
        return (len(self.calibration) * self.settings.calibration_runs + len(self.figure_runs)
                + sum(p.size for p in self.sweep_plans.values()))


def plan_paper(settings: PaperSettings, worlds: Path) -> PaperPlan:
    """Load every world and expand every sweep: a bad world file fails here, in one line."""
    from herdphys.experiments.paper.study import plan_study, study_sweeps
    from herdphys.io.loading import load_world

    sweeps = study_sweeps(settings.fixed_gains, settings.alphas)
    return PaperPlan(
        settings, worlds, calibration_worlds(worlds, settings),
        tuple(figure_runs(worlds, settings)), sweeps,
        plan_study(worlds, sweeps, settings.seeds, settings.base_seed),
        load_world(worlds / FIXED_GAIN), load_world(worlds / FIELD_A))


def run_paper(plan: PaperPlan, out: Path, executor: Executor, *, progress: bool = False,
              log: Log | None = None) -> dict[str, Any]:
    """Every stage into ``out`` (already checked by the caller); returns the report's data.

    ``report.md`` and ``report.json`` are not written here: :func:`write_report` does that,
    last.
    """
    from herdphys.experiments.paper import findings
    from herdphys.experiments.paper.calibration import calibrate, curves_csv
    from herdphys.experiments.paper.calibration_plots import write_figures
    from herdphys.experiments.paper.study import run_study, table_rows
    from herdphys.io.record import atomic_write_text, write_json
    from herdphys.schema.version import __version__

    settings = plan.settings
    say = log or (lambda text: None)
    started = time.perf_counter()
    stages = Stages()
    figures = out / FIGURES
    for sub in (FIGURES, CALIBRATION_DIR, RUNS, SWEEPS):
        (out / sub).mkdir(parents=True, exist_ok=True)

    say(f"calibration: {len(plan.calibration)} numbers of leaders x "
        f"{settings.calibration_runs} runs")
    bar = _bar(len(plan.calibration) * settings.calibration_runs, "calibrate", progress)
    try:
        cal = calibrate(plan.calibration, settings.calibration_runs, executor=executor,
                        progress=lambda _: bar.update(1) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    atomic_write_text(out / CALIBRATION_DIR / "separation.csv", curves_csv(cal))
    write_json(out / CALIBRATION_DIR / "calibration.json", cal.to_json())
    written = {"calibration": [str(p.relative_to(out)) for p in write_figures(cal, figures)]}
    stages.done("calibration")

    tasks = [replace(t, out=out / RUNS / t.name) for t in plan.figure_runs]
    say(f"figure runs: {len(tasks)} recorded runs")
    bar = _bar(len(tasks), "figure runs", progress)
    try:
        run_tasks(record_figure_run, tasks, executor=executor,
                  each=lambda _task, _value: bar.update(1) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    stages.done("figure_runs")

    total = sum(p.size for p in plan.sweep_plans.values())
    say(f"study: {len(plan.sweeps)} sweeps, {total} runs ({settings.seeds} seeds)")
    study = run_study(plan.sweeps, plan.sweep_plans, executor=executor, out=out / SWEEPS,
                      force=True, progress=progress, log=say)
    if study.failed:
        raise StudyFailed(f"{study.failed} study run(s) failed; see the error column of "
                          f"{out / SWEEPS}/*/results.csv")
    stages.done("study")

    say("figures")
    fixed, field_world = plan.fixed, plan.field_world
    written.update(draw_figures(tasks, study, settings, fixed, field_world, figures, out))
    stages.done("figures")

    rows = table_rows(settings.low_gain, settings.high_gain, settings.compare_at)
    report: dict[str, Any] = {
        "herdphys_paper": FORMAT,
        "herdphys_version": __version__,
        "settings": asdict(settings),
        "seeds": settings.seeds,
        "base_seed": study.base_seed,
        "seed_list": list(study.seeds),
        "executor": getattr(executor, "description", "?"),
        "figures": written,
        "findings": {
            "fig1": findings.fig1(fixed),
            "calibration": findings.calibration(cal),
            "fig4": findings.fig4(study, fixed, settings.low_gain, settings.high_gain),
            "fig10": findings.fig10(study, settings.low_alpha, settings.high_alpha,
                                    settings.compare_at),
            "fig12": findings.fig12(field_world),
            "fig13": findings.fig13(study, field_world),
        },
        "study": {
            "table": findings.study_table(study, rows),
            "contact_minus_paper": findings.paired_differences(study, rows),
            "method1": findings.gain_curves(study, "method1"),
            "method2": findings.gain_curves(study, "method2"),
            "sweeps": {s.name: {"label": s.label, "world": s.world,
                                "folder": f"{SWEEPS}/{s.name}"} for s in plan.sweeps},
        },
    }
    stages.done("findings")
    report["stages_s"] = stages.seconds
    report["elapsed_s"] = round(time.perf_counter() - started, 1)
    return report


def draw_figures(tasks: list[FigureRun], study: Any, settings: PaperSettings, fixed: World,
                 field_world: World, figures: Path, out: Path) -> dict[str, list[str]]:
    """Every figure but the calibration's; returns the files per figure, relative to out."""
    from herdphys.experiments.paper import findings, study_plots
    from herdphys.render.plots import (
        Run,
        comparison_figure,
        field_figure,
        overlay_figure,
        pair_force_figure,
        save_figure,
        timeseries_figure,
    )

    runs = {}
    for t in tasks:
        assert t.out is not None, "run_paper gives every figure run its folder"
        runs[t.name] = _load_run(t.out, t.name)
    written: dict[str, list[str]] = {}

    def save(key: str, fig: Any, name: str) -> None:
        paths = save_figure(fig, figures, name)
        written.setdefault(key, []).extend(str(p.relative_to(out)) for p in paths)

    save("fig1", pair_force_figure(fixed), "fig1_pair_force")
    for mode in MODES:
        save("fig4", comparison_figure([runs[f"fig4-kL{settings.low_gain:g}-{mode}"],
                                        runs[f"fig4-kL{settings.high_gain:g}-{mode}"]]),
             f"fig4_method1_{mode}")
        save("fig10", comparison_figure([runs[f"fig10-alpha{settings.low_alpha:g}-{mode}"],
                                         runs[f"fig10-alpha{settings.high_alpha:g}-{mode}"]]),
             f"fig10_method2_{mode}")
        a, west = runs[f"fig13-A-{mode}"], runs[f"fig13-west-{mode}"]
        pathless = Run("from A", a.world.model_copy(update={"path": None}), a.traj, a.metrics)
        save("fig13", overlay_figure([pathless, Run("from the west", west.world, west.traj,
                                                    west.metrics)]),
             f"fig13_method3_{mode}")
    high = runs[f"fig10-alpha{settings.high_alpha:g}-paper"]
    save("fig10", timeseries_figure(high.world, high.traj), "fig10_gain_timeseries")
    save("fig12", field_figure(field_world), "fig12_field")
    seeds = len(study.seeds)
    bound = fixed.path.bound if fixed.path is not None else None
    m1, m2 = findings.gain_curves(study, "method1"), findings.gain_curves(study, "method2")
    save("study", study_plots.gain_figure(m1, "Method 1 (fixed gain) on the paper map",
                                          bound, findings.PAPER_KL_LIMIT, seeds),
         "study_method1_gain")
    save("study", study_plots.gain_figure(m2, "Method 2 (adaptive gain) on the paper map",
                                          bound, None, seeds), "study_method2_gain")
    save("study", study_plots.tradeoff_figure(m1, m2, bound, seeds), "study_tradeoff")
    return written


def _load_run(folder: Path, name: str) -> Any:
    from herdphys.io.loading import load_world
    from herdphys.io.record import load_trajectory
    from herdphys.render.plots import Run

    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    return Run(name, load_world(folder / "world.yaml"), load_trajectory(folder), metrics)


def _bar(total: int, desc: str, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc=desc, dynamic_ncols=True, leave=False)


def write_report(out: Path, report: dict[str, Any], command: str) -> None:
    """``report.json``, then ``report.md`` (last: its presence marks a finished run)."""
    from herdphys.experiments.paper.report import render
    from herdphys.io.record import atomic_write_text, write_json

    report = {**report, "command": command}
    write_json(out / REPORT_JSON, report)
    atomic_write_text(out / REPORT_MD, render(report))


def clear_report(out: Path) -> None:
    """Remove the finished-run markers first, so a run stopped halfway never looks complete."""
    for name in (REPORT_MD, REPORT_JSON):
        (out / name).unlink(missing_ok=True)
