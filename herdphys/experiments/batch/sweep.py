"""Parameter sweeps: every combination of grid values times every seed, one run each.

From code::

    from herdphys.experiments.batch.sweep import run_sweep

    result = run_sweep("worlds/paper-fixed-gain.yaml",
                       {"controller.k_L": [1, 2, 3, 5, 8], "physics.collisions": [False, True]},
                       seeds=50, out="sweeps/gain", workers=2)
    result.rows      # one dict per run (grid values, seed, metrics), in canonical order
    result.summary   # one dict per combination (n, mean, std, 95% interval per metric)

The sweep folder holds ``sweep.json`` (the arguments), ``results.csv`` (one row per run, written
as runs finish), ``summary.csv`` (written when every run is done) and, with ``keep_runs``,
``runs/<combo>-seed<k>/`` run folders. Started again with the same arguments, a sweep runs only
what ``results.csv`` lacks, and ends with the same file as a sweep that was never interrupted.
A run that fails (a simulation fault, any exception) is a row with its error, not a stopped
sweep. See :mod:`herdphys.experiments.batch.plan` for the seeds,
:mod:`herdphys.experiments.batch.results` for the columns and
:mod:`herdphys.experiments.batch.executors` for where runs execute.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from herdphys.experiments.batch.columns import TIMING
from herdphys.experiments.batch.executors import Executor, check_executor_spec
from herdphys.experiments.batch.plan import Axis, GridInput, RunSpec, SweepPlan, plan_sweep
from herdphys.experiments.batch.results import (
    TEXT_COLUMNS,
    ResultsFile,
    Row,
    make_row,
    parse_cell,
    read_csv,
    summary_rows,
    write_summary,
)
from herdphys.experiments.batch.runner import executor_for, run_tasks
from herdphys.io.out_folder import check_out_folder, make_out_folder, refuse_fewer_seeds
from herdphys.io.record import write_json
from herdphys.schema.errors import UsageError
from herdphys.schema.version import __version__

SWEEP_FILE = "sweep.json"
RESULTS_FILE = "results.csv"
SUMMARY_FILE = "summary.csv"
RUNS_DIR = "runs"
FORMAT = 1


@dataclass(frozen=True)
class RunOutcome:
    """What a run sends back: its metrics (no trajectory), or the error that stopped it."""

    metrics: dict[str, Any] | None
    error: str | None


RunFunction = Callable[[RunSpec], RunOutcome]


def run_one(run: RunSpec) -> RunOutcome:
    """Run one world to its end; any failure becomes the outcome's error (one line)."""
    from herdphys.run import run_world

    try:
        result = run_world(run.world, run.source, out=run.out, force=True,
                           record=run.out is not None)
    except Exception as exc:
        return RunOutcome(None, error_text(exc))
    if result.interrupted:
        raise KeyboardInterrupt
    if result.error is not None:
        return RunOutcome(None, error_text(result.error))
    return RunOutcome(result.metrics, None)


def error_text(exc: BaseException) -> str:
    from herdphys.schema.errors import HerdphysError

    text = " ".join(str(exc).split())
    if isinstance(exc, HerdphysError) and text:
        return text
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


@dataclass
class SweepResult:
    """A sweep's rows and summary (values parsed back from the CSV text) and its numbers."""

    plan: SweepPlan
    out: Path | None
    rows: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    ran: int
    """Runs done by this call (the others were already in ``results.csv``)."""
    failed: int
    """Failed rows in the whole sweep."""
    elapsed_s: float
    executor: str
    text_rows: list[Row] = field(default_factory=list, repr=False)

    @property
    def complete(self) -> bool:
        return len(self.rows) == self.plan.size

    @property
    def runs_per_second(self) -> float | None:
        return self.ran / self.elapsed_s if self.ran and self.elapsed_s > 0 else None


def run_sweep(
    world: str | Path,
    grid: GridInput | Sequence[Axis] = (),
    seeds: int = 1,
    *,
    out: str | Path | None = None,
    overrides: Sequence[str] = (),
    base_seed: int | None = None,
    executor: str | Executor | None = None,
    workers: int | None = None,
    keep_runs: bool = False,
    force: bool = False,
    retry_failed: bool = False,
    progress: bool = False,
    run: RunFunction = run_one,
    plan: SweepPlan | None = None,
    log: Callable[[str], None] | None = None,
) -> SweepResult:
    """Run a sweep (or what is left of it in ``out``) and return its rows and summary.

    ``executor`` is ``"processes"`` (the default, ``workers`` processes, all cores unless
    given; one worker runs in this process), ``"serial"``, ``"dask-local"``,
    ``"dask://HOST:PORT"`` or an :class:`Executor` (left open afterwards). ``out=None`` keeps
    everything in memory. ``run`` is called on each :class:`RunSpec` and must be picklable for a
    pool or Dask. ``plan`` is a :func:`plan_sweep` result to run instead of planning anew
    (``world``, ``grid``, ``seeds``, ``overrides`` and ``base_seed`` are then ignored). ``log``
    gets warnings (rows of ``results.csv`` dropped on resume). On Ctrl-C the finished rows are
    saved and :class:`SweepInterrupted` (a KeyboardInterrupt) is raised.
    """
    if plan is None:
        plan = plan_sweep(world, grid, seeds, overrides, base_seed)
    folder = Path(out) if out is not None else None
    if keep_runs and folder is None:
        raise UsageError("--keep-runs needs an --out folder to keep the runs in")
    if isinstance(executor, str) or executor is None:
        check_executor_spec(executor)
    if folder is not None:
        check_sweep_folder(folder, plan, force)
    results = ResultsFile(folder / RESULTS_FILE if folder else None, plan)
    if folder is not None and not force:
        results.load(retry_failed)
    for warning in results.warnings:
        if log is not None:
            log(f"{folder}: {warning}")
    runs_dir = (folder / RUNS_DIR).resolve() if keep_runs and folder else None
    todo = [r for r in plan.runs(runs_dir) if r.key not in results]
    start = time.perf_counter()   # runs/s counts the workers' start-up too
    description = "-"
    bar = None
    ran = 0

    def each(task: RunSpec, value: RunOutcome) -> None:
        nonlocal ran
        if not isinstance(value, RunOutcome):
            raise TypeError(f"the run function returned {type(value).__name__}, "
                            "not a RunOutcome")
        row = make_row(task, plan.keys, value.metrics, value.error)
        results.add(row)
        ran += 1
        if bar is not None:
            bar.update(row["status"] == "failed")

    try:
        # Start the workers before the folder changes: a cluster out of reach changes nothing.
        with executor_for(executor, workers) if todo else contextlib.nullcontext() as ex:
            description = ex.description if ex is not None else "-"
            if folder is not None:
                write_sweep_folder(folder, plan, force)
                if todo:
                    (folder / SUMMARY_FILE).unlink(missing_ok=True)
                if todo and runs_dir is not None:
                    runs_dir.mkdir(parents=True, exist_ok=True)
            results.open()
            bar = _RunBar(plan.size, plan.size - len(todo), results.failed) if progress \
                else None
            if ex is not None:
                run_tasks(run, todo, executor=ex, each=each,
                          failed=lambda _task, error: RunOutcome(None, error_text(error)))
    except KeyboardInterrupt:
        raise SweepInterrupted(len(results.rows), plan.size, folder) from None
    finally:
        elapsed = time.perf_counter() - start
        if bar is not None:
            bar.close()
        results.close()
    text_rows = results.sorted_rows()
    header, summary = summary_rows(plan, text_rows)
    if folder is not None:
        write_summary(folder / SUMMARY_FILE, header, summary)
    return SweepResult(
        plan=plan, out=folder, rows=[typed_row(r, plan.keys) for r in text_rows],
        summary=[typed_row(r, plan.keys) for r in summary], ran=ran, failed=results.failed,
        elapsed_s=elapsed, executor=description, text_rows=text_rows)


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: the finished rows are saved; the same call again goes on."""

    def __init__(self, done: int, total: int, out: Path | None) -> None:
        super().__init__(f"{done} of {total} runs done")
        self.done = done
        self.total = total
        self.out = out


class _RunBar:
    """tqdm over runs: done of total, failed, time left."""

    def __init__(self, total: int, done: int, failed: int) -> None:
        from tqdm import tqdm

        self.failed = failed
        self.bar = tqdm(total=total, initial=done, unit="run", desc="sweep",
                        dynamic_ncols=True, smoothing=0.05)
        self.bar.set_postfix(failed=failed)

    def update(self, failed: bool) -> None:
        if failed:
            self.failed += 1
            self.bar.set_postfix(failed=self.failed, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def typed_row(row: Row, keys: Sequence[str]) -> dict[str, Any]:
    """Cells back to values: grid values as YAML, text columns as text, the rest as numbers."""
    import yaml

    out: dict[str, Any] = {}
    for name, text in row.items():
        if name in keys:
            out[name] = yaml.safe_load(text)
        elif name in TEXT_COLUMNS:
            out[name] = text or None
        else:
            out[name] = parse_cell(text)
    return out


def sweep_arguments(plan: SweepPlan) -> dict[str, Any]:
    """What ``sweep.json`` records: the arguments that decide the runs' results."""
    return {
        "herdphys_sweep": FORMAT,
        "world": plan.world_path,
        "world_sha256": plan.world_sha256,
        "set": list(plan.overrides),
        "grid": [[axis.key, list(axis.values)] for axis in plan.axes],
        "seed": plan.base_seed,
        "seeds": len(plan.seeds),
        "herdphys_version": __version__,
    }


IDENTITY = ("world_sha256", "set", "grid", "seed")


def grid_grows(old: Any, new: list[list[Any]]) -> bool:
    """Whether the grid ``new`` keeps every combination of ``old`` and adds some: the same
    keys in the same order, each with every value it had. A combination's runs depend only on
    its values and the seeds, so the old runs stay the new sweep's (a comparison's variants
    are checked to set the same keys first)."""
    if not isinstance(old, list) or len(old) != len(new):
        return False
    return all(isinstance(o, list) and len(o) == 2 and o[0] == n[0]
               and isinstance(o[1], list) and set(map(str, o[1])) <= set(map(str, n[1]))
               for o, n in zip(old, new, strict=True))


def check_sweep_folder(folder: Path, plan: SweepPlan, force: bool) -> None:
    """Refuse a folder that holds another sweep (or is not a sweep folder) unless ``force``."""
    if not check_out_folder(folder, force, SWEEP_FILE) or force:
        return
    meta = folder / SWEEP_FILE
    args = sweep_arguments(plan)
    try:
        old = json.loads(meta.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UsageError(f"--out {folder}: cannot read {SWEEP_FILE} ({exc}); use --force "
                         "to start over") from None
    for name in IDENTITY:
        if old.get(name) != args[name] and not (
                name == "grid" and grid_grows(old.get(name), args[name])):
            what = "the world file has changed" if name == "world_sha256" else (
                f"{'--' + name if name != 'set' else '--set'} was "
                f"{json.dumps(old.get(name))}, now {json.dumps(args[name])}")
            raise UsageError(f"--out {folder} holds a sweep with other arguments ({what}); "
                             "give the same arguments to resume it, another --out, or "
                             "--force to start over")
    refuse_fewer_seeds(folder, int(old.get("seeds", 0)), int(args["seeds"]), "sweep")


def write_sweep_folder(folder: Path, plan: SweepPlan, force: bool) -> None:
    """Create the folder and write ``sweep.json``; ``force`` first discards the old sweep."""
    if force:
        for name in (RESULTS_FILE, SUMMARY_FILE, SWEEP_FILE):
            (folder / name).unlink(missing_ok=True)
        if (folder / RUNS_DIR).is_dir():
            shutil.rmtree(folder / RUNS_DIR)
    make_out_folder(folder)
    write_json(folder / SWEEP_FILE, sweep_arguments(plan))


def load_results(folder: str | Path) -> list[dict[str, str]]:
    """``results.csv`` of a sweep folder as rows of text cells (see also ``pandas.read_csv``)."""
    return read_csv(Path(folder) / RESULTS_FILE)


def comparable(rows: Sequence[Row]) -> list[Row]:
    """Rows without the timing columns: what must be identical across executors and resumes."""
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def run_sweeps(plans: Mapping[str, SweepPlan], *, executor: Executor, what: str,
               out: Path | None = None, folder_of: Callable[[str], str] = str,
               force: bool = False, progress: bool = False,
               log: Callable[[str], None] | None = None) -> dict[str, SweepResult]:
    """A study's planned sweeps one after the other; with ``out``, each in
    ``out/sweeps/<folder_of(name)>/`` (so a stopped study resumes where it stopped)."""
    results = {}
    for name, plan in plans.items():
        if log is not None:
            log(f"{what}: {name} ({plan.size} runs)")
        folder = out / "sweeps" / folder_of(name) if out is not None else None
        results[name] = run_sweep(plan.world_path, plan=plan, out=folder, executor=executor,
                                  force=force, progress=progress)
    return results
