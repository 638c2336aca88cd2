"""The collision-aware layer study: every method with and without each layer, where bodies
matter.

On each study world (``crossing.yaml``: robots start behind the herd; ``gate.yaml``: the herd
through a gate into a pen; ``paper-fenced-lane.yaml``: the paper's map with the path fenced
in), all in contact mode, one sweep runs every (method, layers) combination on the same seeds.
The combinations are one grid axis over the whole ``controller`` section, so the runs of a
method with and without a layer share their herd start and noise: they are compared **paired
by seed**, each layer's effect being the mean of its per-seed differences from the bare method,
with a 95% t interval. Everything runs through :func:`~herdphys.experiments.sweep.run_sweep`,
so ``--executor dask://HOST:PORT`` spreads it over a cluster and an interrupted study resumes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.executors import Executor
from herdphys.experiments.plan import Axis, SweepPlan, plan_sweep
from herdphys.experiments.stats import row_number, summarize, summarize_proportion
from herdphys.experiments.sweep import SweepResult, run_sweeps

WORLDS = ("crossing.yaml", "gate.yaml", "paper-fenced-lane.yaml")
METHODS: dict[str, str] = {
    "Method 1": "{method: fixed_gain, k_L: 3.0}",
    "Method 2": "{method: adaptive_gain, alpha: 10.0}",
    "Method 3": "{method: potential_field, k_L: 3.0}",
}
LAYER_SETS: dict[str, tuple[str, ...]] = {
    "none": (),
    "gentle": ("gentle",),
    "unblock": ("unblock",),
    "slide": ("slide",),
    "all three": ("unblock", "slide", "gentle"),
}
METRICS: tuple[tuple[str, str, str], ...] = (
    ("robot_cow_strikes", "strikes", ""),
    ("robot_cow_contacts", "robot-cow contacts", ""),
    ("robot_cow_impulse_max", "hardest impact", " N s"),
    ("robot_cow_impulse_total", "push on cows", " N s"),
    ("robot_fence_contacts", "robot-fence contacts", ""),
    ("cow_fence_seconds", "cow-fence contact", " cow s"),
    ("leader_blocked_seconds", "leader blocked", " s"),
    ("formation_error_mean", "formation error", " m"),
    ("time_to_goal", "time to goal", " s"),
    ("danger_entries", "danger entries", ""),
)
"""What the study compares: (metrics.json key, label, unit)."""
CONTROLLER = "controller"


def controller_value(method: str, layers: Sequence[str]) -> str:
    """The ``controller`` section of one combination, as the YAML a grid value is."""
    base = METHODS[method].rstrip("}")
    return f"{base}, collision_aware: [{', '.join(layers)}]}}"


def study_axis(methods: Sequence[str] = tuple(METHODS),
               layer_sets: Sequence[str] = tuple(LAYER_SETS)) -> Axis:
    values = tuple(controller_value(m, LAYER_SETS[s]) for m in methods for s in layer_sets)
    return Axis(CONTROLLER, values)


@dataclass(frozen=True)
class StudySettings:
    seeds: int = 20
    base_seed: int | None = None
    methods: tuple[str, ...] = tuple(METHODS)
    layer_sets: tuple[str, ...] = tuple(LAYER_SETS)
    duration: float | None = None
    """Cap on each run's duration (s): ``--quick`` keeps runs short."""


def plan_layer_study(worlds: Path, settings: StudySettings,
                     names: Sequence[str] = WORLDS) -> dict[str, SweepPlan]:
    """One validated sweep per study world (a bad world fails here, before any run)."""
    overrides = ["physics.collisions=true"]
    if settings.duration is not None:
        overrides.append(f"time.duration={settings.duration:g}")
    axis = study_axis(settings.methods, settings.layer_sets)
    return {Path(name).stem: plan_sweep(worlds / name, [axis], settings.seeds, overrides,
                                        settings.base_seed)
            for name in names}


def run_layer_study(plans: Mapping[str, SweepPlan], *, executor: Executor,
                    out: Path | None = None, force: bool = False, progress: bool = False,
                    log: Callable[[str], None] | None = None) -> dict[str, SweepResult]:
    """Run every planned sweep; with ``out``, each in ``out/sweeps/<world>/``."""
    return run_sweeps(plans, executor=executor, what="layer study", out=out,
                      force=force, progress=progress, log=log)


def analyse(results: Mapping[str, SweepResult], settings: StudySettings) -> dict[str, Any]:
    """Per world, method and layer set: each metric's mean and its paired difference from the
    bare method, with 95% intervals, and the share of runs that reached the goal."""
    out: dict[str, Any] = {"seeds": settings.seeds, "worlds": {}}
    for world, result in results.items():
        rows = [r for r in result.rows if r["status"] == "ok"]
        by: dict[tuple[str, int], Mapping[str, Any]] = {}
        combos = result.plan.combos
        for r in rows:   # keyed by the grid value's text (the rows hold it parsed)
            by[(combos[int(r["combo"])].values[0], int(r["seed_index"]))] = r
        failed = [r for r in result.rows if r["status"] != "ok"]
        world_out: dict[str, Any] = {"failed_runs": len(failed), "methods": {}}
        for method in settings.methods:
            bare = controller_value(method, ())
            method_out: dict[str, Any] = {}
            for name in settings.layer_sets:
                value = controller_value(method, LAYER_SETS[name])
                seeds = sorted(k for (v, k) in by if v == value)
                entry: dict[str, Any] = {
                    "runs": len(seeds),
                    "reached_goal": summarize_proportion(
                        [bool(by[(value, k)]["reached_goal"]) for k in seeds]).as_json(),
                    "metrics": {},
                }
                for key, _, _ in METRICS:
                    values = [row_number(by[(value, k)], key) for k in seeds]
                    mean = summarize([v for v in values if v is not None])
                    diffs = []
                    for k, v in zip(seeds, values, strict=True):
                        base = row_number(by[(bare, k)], key) if (bare, k) in by else None
                        if v is not None and base is not None:
                            diffs.append(v - base)
                    entry["metrics"][key] = {
                        "mean": mean.as_json(),
                        "paired_difference": (summarize(diffs).as_json()
                                              if name != "none" else None),
                    }
                method_out[name] = entry
            world_out["methods"][method] = method_out
        out["worlds"][world] = world_out
    return out


def _fmt(x: float | None, digits: int = 1) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:.{digits}f}"


def _digits(key: str) -> int:
    return 2 if key in ("robot_cow_impulse_max", "formation_error_mean") else (
        0 if key in ("time_to_goal", "cow_fence_seconds") else 1)


def render(report: Mapping[str, Any], command: str) -> str:
    """``report.md``: per world and method, each layer set's means and paired differences."""
    lines = [
        "# Collision-aware layers: what each buys and what it costs",
        "",
        f"Contact mode, {report['seeds']} seeds per combination, paired by seed. Each cell is "
        "the mean over the seeds; under it, for a layer, the mean per-seed difference from "
        "the bare method with its 95% interval (a difference whose interval excludes 0 is "
        "the layer's doing, not the seeds').",
        "",
        f"    {command}",
        "",
    ]
    for world, w in report["worlds"].items():
        lines += [f"## {world}", ""]
        if w["failed_runs"]:
            lines += [f"{w['failed_runs']} runs failed (see the sweep's results.csv).", ""]
        for method, per_layer in w["methods"].items():
            lines += [f"### {method}", ""]
            header = ["layers", "goal reached", *(
                f"{label} ({unit.strip()})" if unit else label for _, label, unit in METRICS)]
            lines.append("| " + " | ".join(header) + " |")
            lines.append("|" + "---|" * len(header))
            for name, entry in per_layer.items():
                share = entry["reached_goal"]["mean"]
                cells = [name, f"{_fmt(None if share is None else 100 * share, 0)}%"]
                for key, _, _ in METRICS:
                    m = entry["metrics"][key]
                    text = _fmt(m["mean"]["mean"], _digits(key))
                    d = m["paired_difference"]
                    if d is not None and d["mean"] is not None:
                        text += (f"<br>{d['mean']:+.{_digits(key)}f} "
                                 f"[{_fmt(d['low'], _digits(key))}, "
                                 f"{_fmt(d['high'], _digits(key))}]")
                    cells.append(text)
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
    return "\n".join(lines) + "\n"
