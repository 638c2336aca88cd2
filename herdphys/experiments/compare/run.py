"""``herdphys compare``: is a variant better than the baseline, on which worlds, by how much,
how sure.

A planned comparison (:mod:`herdphys.experiments.compare.plan`) runs as one sweep per world
through :func:`~herdphys.experiments.batch.sweep.run_sweeps` (so it resumes, runs on the local pool
or Dask, ships plugins to the workers and records a failed run as a failed row), into
``DIR/sweeps/<world>/``. Then, from those rows:

* ``DIR/runs.csv``: one row per run: ``world``, ``variant``, ``seed_index``, ``seed``,
  ``status``, every metric (the controller's and its layers' telemetry means too), ``error``
  and the timing columns;
* ``DIR/paired.csv``: one row per world, variant and metric, and a pooled row with world
  ``all`` (:mod:`herdphys.experiments.compare.paired` says what each column is);
* ``DIR/contrasts.csv``, when the file names ``contrasts``: the same for each pair of
  variants it names, with the column ``against`` (the other side of the pair);
* ``DIR/figures/<metric>.png``: each variant's paired difference with its interval, a row per
  world (:mod:`herdphys.experiments.compare.plots`);
* ``DIR/report.md``, written last: what holds everywhere, then a table per world
  (:mod:`herdphys.experiments.compare.report`).

``DIR/compare.json`` records what decides the runs. A folder holding another comparison, or
anything but a comparison, is refused unless ``force``; while runs are missing the folder has
no ``runs.csv``, ``paired.csv`` or ``report.md``, so it never looks finished when it is not.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from herdphys.experiments.batch.columns import TIMING
from herdphys.experiments.batch.executors import Executor
from herdphys.experiments.batch.plan import merge_in_order
from herdphys.experiments.batch.results import Row, format_cell, write_summary
from herdphys.experiments.batch.runner import executor_for
from herdphys.experiments.batch.sweep import RunFunction, SweepResult, run_one, run_sweep
from herdphys.experiments.compare.paired import (
    COLUMNS,
    CONTRAST_COLUMNS,
    Pair,
    Paired,
    paired,
    pairs_of,
)
from herdphys.experiments.compare.plan import (
    IDENTITY,
    MAPS_DIR,
    VARIANT_KEY,
    ComparePlan,
)
from herdphys.experiments.compare.variants import ALL
from herdphys.io.out_folder import check_out_folder, make_out_folder, refuse_fewer_seeds
from herdphys.io.record import atomic_write_text, write_json
from herdphys.schema.errors import UsageError

COMPARE_FILE = "compare.json"
RUNS_FILE = "runs.csv"
PAIRED_FILE = "paired.csv"
CONTRASTS_FILE = "contrasts.csv"
REPORT_FILE = "report.md"
FIGURES_DIR = "figures"
SWEEPS_DIR = "sweeps"
OUTPUTS = (RUNS_FILE, PAIRED_FILE, CONTRASTS_FILE, REPORT_FILE, "compare.md", "report.json")
"""Written when every run is done (the last two by the study commands): taken away while
runs are missing."""
FOLDERS = (FIGURES_DIR, SWEEPS_DIR, MAPS_DIR)


@dataclass
class CompareResult:
    plan: ComparePlan
    out: Path | None
    results: dict[str, SweepResult]
    """Each world's sweep, by world name."""
    paired: list[Paired]
    ran: int
    failed: int
    elapsed_s: float
    executor: str
    contrasts: list[Paired] = field(default_factory=list)
    """The file's contrasts, each pair of variants paired (empty when it has none)."""

    @property
    def runs_per_second(self) -> float | None:
        return self.ran / self.elapsed_s if self.ran and self.elapsed_s > 0 else None


def folder_names(plan: ComparePlan) -> dict[str, str]:
    """Each world's sweep folder name: its name, in characters every file system takes."""
    out: dict[str, str] = {}
    for world in plan.worlds:
        base = re.sub(r"[^A-Za-z0-9._-]+", "-", world.name).strip("-.") or "world"
        name, k = base, 2
        while name in out.values():
            name, k = f"{base}-{k}", k + 1
        out[world.name] = name
    return out


def check_compare_folder(folder: Path, plan: ComparePlan, force: bool) -> None:
    """Refuse a folder that holds another comparison (or is not a comparison's) unless
    ``force``: before anything is written."""
    if not check_out_folder(folder, force, COMPARE_FILE) or force:
        return
    meta = folder / COMPARE_FILE
    try:
        old = json.loads(meta.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UsageError(f"--out {folder}: cannot read {COMPARE_FILE} ({exc}); use --force "
                         "to start over") from None
    new = plan.identity()
    for name in (*IDENTITY, "quick"):
        what = (variants_dropped(old.get(name), new[name]) if name == "variants"
                else None if old.get(name) == new[name] else
                {"worlds": "the worlds or their files differ", "seed": "the base seed differs",
                 "quick": "one is --quick and the other not, or they cut differently"}[name])
        if what is not None:
            raise UsageError(f"--out {folder} holds another comparison ({what}); give the same "
                             "file and options to resume it, another --out, or --force to "
                             "start over")
    refuse_fewer_seeds(folder, int(old.get("seeds", 0)), int(new["seeds"]), "comparison")


def variants_dropped(old: Any, new: dict[str, list[str]]) -> str | None:
    """Why the variants ``new`` cannot take over a folder of the variants ``old``, or None:
    variants may be added (only their runs are new), but every variant the folder ran must
    still be there and set the same keys, or its runs would mean something else."""
    if not isinstance(old, dict):
        return "the variants differ"
    for name, assignments in old.items():
        if name not in new:
            return f"variant {name} is gone"
        if new[name] != assignments:
            return f"variant {name} sets other keys"
    return None


def prepare_folder(folder: Path, plan: ComparePlan, force: bool) -> None:
    """Create the folder (``force``: emptied of a comparison's files first), take away the
    outputs of an earlier finish, write ``compare.json`` and the generated maps."""
    if force:
        (folder / COMPARE_FILE).unlink(missing_ok=True)
        for name in (SWEEPS_DIR, MAPS_DIR):
            if (folder / name).is_dir():
                shutil.rmtree(folder / name)
    make_out_folder(folder)
    for name in OUTPUTS:
        (folder / name).unlink(missing_ok=True)
    if (folder / FIGURES_DIR).is_dir():
        shutil.rmtree(folder / FIGURES_DIR)
    write_json(folder / COMPARE_FILE, plan.identity())
    for world in plan.worlds:
        if world.source.text is not None:
            path = Path(world.plan.world_path)
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, world.source.text)


def run_compare(plan: ComparePlan, out: Path | None, *, executor: str | Executor | None = None,
                workers: int | None = None, force: bool = False, progress: bool = False,
                log: Callable[[str], None] | None = None, run: RunFunction = run_one,
                command: str = "", report_name: str = REPORT_FILE,
                figures: bool = True) -> CompareResult:
    """Run (or resume) every world's sweep and write the outputs (``out=None``: in memory).
    ``report_name`` is the report's file name (``report.md`` unless told).
    """
    from herdphys.experiments.compare.report import render

    if out is not None:
        check_compare_folder(out, plan, force)
        prepare_folder(out, plan, force)
    folders = folder_names(plan)
    results: dict[str, SweepResult] = {}
    start = time.perf_counter()
    with executor_for(executor, workers) as ex:
        for world in plan.worlds:
            if log is not None:
                log(f"compare: {world.name} ({world.plan.size} runs)")
            folder = out / SWEEPS_DIR / folders[world.name] if out is not None else None
            results[world.name] = run_sweep(world.plan.world_path, plan=world.plan, out=folder,
                                            executor=ex, progress=progress, run=run, log=log)
    elapsed = time.perf_counter() - start
    table = paired_table(plan, results)
    contrasts = paired_table(plan, results, plan.contrasts) if plan.contrasts else []
    result = CompareResult(plan, out, results, table, sum(r.ran for r in results.values()),
                           sum(r.failed for r in results.values()), elapsed, ex.description,
                           contrasts)
    if out is not None:
        write_runs(out / RUNS_FILE, plan, results)
        write_paired(out / PAIRED_FILE, table)
        if contrasts:
            write_paired(out / CONTRASTS_FILE, contrasts, CONTRAST_COLUMNS)
        if figures:
            from herdphys.experiments.compare.plots import write_figures

            write_figures(out / FIGURES_DIR, plan, table)
        rows = {name: r.text_rows for name, r in results.items()}
        atomic_write_text(out / report_name, render(plan, table, rows, command,
                                                    figures=FIGURES_DIR if figures else None,
                                                    contrasts=contrasts))
    return result


def paired_table(plan: ComparePlan, results: dict[str, SweepResult],
                 sides: Sequence[tuple[str, str]] | None = None) -> list[Paired]:
    """Every (world, variant, metric) against the baseline, world by world, then pooled;
    with ``sides``, each ``(variant, against)`` pair instead (the file's contrasts)."""
    if sides is None:
        sides = [(v, plan.baseline) for v in plan.variants if v != plan.baseline]
    out: list[Paired] = []
    pooled: dict[tuple[str, str, str], list[Pair]] = {}
    for world in plan.worlds:
        rows = results[world.name].text_rows
        for variant, against in sides:
            for metric in plan.metrics:
                pairs = pairs_of(rows, world.name, against, variant, metric, key=VARIANT_KEY)
                pooled.setdefault((variant, against, metric), []).extend(pairs)
                out.append(paired(world.name, variant, metric, pairs, against))
    for variant, against in sides:
        for metric in plan.metrics:
            out.append(paired(ALL, variant, metric, pooled.get((variant, against, metric), []),
                              against))
    return out


def runs_header(plan: ComparePlan, results: dict[str, SweepResult]) -> list[str]:
    """``runs.csv``'s columns: who the run is, then every metric any world reports."""
    metrics: list[str] = []
    lead = ("combo", VARIANT_KEY, "seed_index", "seed", "status", "world", "error", *TIMING)
    for world in plan.worlds:
        rows = results[world.name].text_rows
        merge_in_order(metrics, [name for name in (rows[0] if rows else
                                                   world.plan.metric_columns)
                                 if name not in lead])
    return ["world", VARIANT_KEY, "seed_index", "seed", "status", *metrics, "error", *TIMING]


def write_runs(path: Path, plan: ComparePlan, results: dict[str, SweepResult]) -> None:
    header = runs_header(plan, results)
    rows: list[Row] = []
    for world in plan.worlds:
        for row in results[world.name].text_rows:
            rows.append({**{k: v for k, v in row.items() if k != "combo"},
                         "world": world.name})
    write_summary(path, header, rows)


def write_paired(path: Path, table: list[Paired], columns: Sequence[str] = COLUMNS) -> None:
    rows = [{name: format_cell(getattr(p, name)) for name in columns} for p in table]
    write_summary(path, columns, rows)


def read_paired(path: Path) -> list[dict[str, Any]]:
    """``paired.csv`` as rows of values (numbers parsed back), for scripts and tests."""
    from herdphys.experiments.batch.results import parse_cell, read_csv

    return [{k: (v if k in ("world", "variant", "against", "metric", "worst_world", "better")
                 else parse_cell(v)) for k, v in row.items()} for row in read_csv(path)]
