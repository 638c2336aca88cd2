"""The realistic-robot study: the paper's three methods with ideal points and with unicycles,
with and without a strip of mud across the path, in both modes.

For each method's world on the paper map (:mod:`herdphys.experiments.methods`), one sweep runs
the grid ``robots.dynamics`` (holonomic, unicycle) x ``terrain`` (none, mud) x
``physics.collisions`` (paper mode, contact mode) on the same seeds. The unicycles have the
schema's default limits (2 m/s, 0.5 rad/s, 0.5 m/s^2, 0.5 rad/s^2, forward only) and a 2 m x
1.2 m box footprint (a quad bike's); the mud (:data:`MUD`) lies across the path's northward
leg between D1 and D2, where Method 3's herd passes too, and slows robots to a tenth of their
top speed and the herd to half its drift.

Within a mode, each combination is compared with the paper's own robots on open ground
(holonomic, no mud) **paired by seed**: the mean of the per-seed differences with a 95% t
interval, so that an effect whose interval excludes 0 is the robots' or the mud's doing, not
the seeds'. Everything runs through :func:`~herdphys.experiments.sweep.run_sweep`: ``--executor
dask://HOST:PORT`` spreads it over a cluster and an interrupted study resumes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.executors import Executor
from herdphys.experiments.methods import ADAPTIVE_GAIN, FIELD_A, FIXED_GAIN
from herdphys.experiments.plan import Axis, SweepPlan, plan_sweep
from herdphys.experiments.stats import row_number, summarize, summarize_proportion
from herdphys.experiments.sweep import SweepResult, run_sweeps

METHODS: dict[str, str] = {
    "Method 1": FIXED_GAIN,
    "Method 2": ADAPTIVE_GAIN,
    "Method 3": FIELD_A,
}
"""Each method's world file in ``worlds/`` (Method 1 at k_L = 3, Method 2 at alpha = 10,
Method 3 from A), as shipped."""
MUD = ("[{name: mud, polygon: [[185, 140], [295, 140], [295, 175], [185, 175]], "
       "speed_factor: 0.1, cow_speed_factor: 0.5}]")
"""The study's mud (``worlds/paper-unicycle-mud.yaml`` has the same)."""
ROBOTS = ("robots.unicycle.shape=box", "robots.unicycle.length=2.0",
          "robots.unicycle.width=1.2")
"""The unicycles' footprint (holonomic robots ignore it)."""
DYNAMICS = ("holonomic", "unicycle")
GROUNDS: dict[str, str] = {"open": "[]", "mud": MUD}
MODES: dict[str, str] = {"paper": "false", "contact": "true"}
KEYS = ("robots.dynamics", "terrain", "physics.collisions")
METRICS: tuple[tuple[str, str, str], ...] = (
    ("time_to_goal", "time to goal", " s"),
    ("max_path_deviation", "max deviation", " m"),
    ("fraction_outside_bounds", "outside bounds", ""),
    ("danger_entries", "danger entries", ""),
    ("mean_lead_distance", "lead", " m"),
    ("tracking_error_mean", "tracking error", " m"),
    ("leader_speed_limited_seconds", "at speed limit", " s"),
    ("leader_turn_limited_seconds", "at turn limit", " s"),
    ("formation_error_mean", "formation error", " m"),
    ("robot_cow_strikes", "strikes", ""),
    ("leader_blocked_seconds", "leader blocked", " s"),
)
"""What the study compares: (metrics.json key, label, unit)."""
CONTACT_ONLY = frozenset({"robot_cow_strikes", "leader_blocked_seconds"})
BASELINE = ("holonomic", "open")


@dataclass(frozen=True)
class StudySettings:
    seeds: int = 20
    base_seed: int | None = None
    methods: tuple[str, ...] = tuple(METHODS)
    duration: float | None = None
    """Cap on each run's duration (s)."""


def study_axes() -> list[Axis]:
    return [Axis(KEYS[0], DYNAMICS), Axis(KEYS[1], tuple(GROUNDS.values())),
            Axis(KEYS[2], tuple(MODES.values()))]


def plan_robot_study(worlds: Path, settings: StudySettings) -> dict[str, SweepPlan]:
    """One validated sweep per method (a bad world fails here, before any run)."""
    overrides = list(ROBOTS)
    if settings.duration is not None:
        overrides.append(f"time.duration={settings.duration:g}")
    return {method: plan_sweep(worlds / METHODS[method], study_axes(), settings.seeds,
                               overrides, settings.base_seed)
            for method in settings.methods}


def run_robot_study(plans: Mapping[str, SweepPlan], *, executor: Executor,
                    out: Path | None = None, force: bool = False, progress: bool = False,
                    log: Callable[[str], None] | None = None) -> dict[str, SweepResult]:
    """Run every planned sweep; with ``out``, each in ``out/sweeps/<method>/``."""
    return run_sweeps(plans, executor=executor, what="robot study", out=out,
                      folder_of=lambda method: method.lower().replace(" ", "-"),
                      force=force, progress=progress, log=log)


def analyse(results: Mapping[str, SweepResult], settings: StudySettings) -> dict[str, Any]:
    """Per method, mode and (dynamics, ground): each metric's mean and its paired difference
    from holonomic robots on open ground, with 95% intervals, and the share that reached B."""
    ground_of = {text: name for name, text in GROUNDS.items()}
    mode_of = {text: name for name, text in MODES.items()}
    out: dict[str, Any] = {"seeds": settings.seeds, "methods": {}}
    for method, result in results.items():
        combos = result.plan.combos
        by: dict[tuple[str, str, str, int], Mapping[str, Any]] = {}
        for r in result.rows:
            if r["status"] != "ok":
                continue
            dynamics, ground, mode = combos[int(r["combo"])].values
            by[(mode_of[mode], dynamics, ground_of[ground], int(r["seed_index"]))] = r
        failed = sum(1 for r in result.rows if r["status"] != "ok")
        method_out: dict[str, Any] = {"failed_runs": failed, "modes": {}, "unicycle_cost": {}}
        for mode in MODES:
            mode_out: dict[str, Any] = {}
            for dynamics in DYNAMICS:
                for ground in GROUNDS:
                    seeds = sorted(k for (m, d, g, k) in by
                                   if (m, d, g) == (mode, dynamics, ground))
                    rows = [by[(mode, dynamics, ground, k)] for k in seeds]
                    entry: dict[str, Any] = {
                        "runs": len(rows),
                        "reached_goal": summarize_proportion(
                            [bool(r["reached_goal"]) for r in rows]).as_json(),
                        "metrics": {},
                    }
                    for key, _, _ in METRICS:
                        values = [row_number(r, key) for r in rows]
                        diffs = []
                        for k, v in zip(seeds, values, strict=True):
                            base = by.get((mode, *BASELINE, k))
                            b = row_number(base, key) if base is not None else None
                            if v is not None and b is not None:
                                diffs.append(v - b)
                        entry["metrics"][key] = {
                            "mean": summarize([v for v in values if v is not None]).as_json(),
                            "paired_difference": (None if (dynamics, ground) == BASELINE
                                                  else summarize(diffs).as_json()),
                        }
                    mode_out[f"{dynamics}, {ground}"] = entry
            method_out["modes"][mode] = mode_out
            for ground in GROUNDS:
                contrast: dict[str, Any] = {}
                for key, _, _ in METRICS:
                    diffs = []
                    for (m, d, g, k), row in by.items():
                        other = by.get((mode, "holonomic", ground, k))
                        if (m, d, g) != (mode, "unicycle", ground) or other is None:
                            continue
                        v, b = row_number(row, key), row_number(other, key)
                        if v is not None and b is not None:
                            diffs.append(v - b)
                    contrast[key] = summarize(diffs).as_json()
                method_out["unicycle_cost"][f"{mode}, {ground}"] = contrast
        out["methods"][method] = method_out
    return out


def _fmt(x: float | None, digits: int = 1) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:,.{digits}f}".replace(",", " ")


def _digits(key: str) -> int:
    if key in ("time_to_goal", "leader_speed_limited_seconds", "leader_turn_limited_seconds",
               "leader_blocked_seconds"):
        return 0
    if key in ("tracking_error_mean", "fraction_outside_bounds", "formation_error_mean"):
        return 3
    return 1


def cell(metric: Mapping[str, Any], key: str) -> str:
    """A table cell: the mean, and under it the paired difference with its 95% interval."""
    d = _digits(key)
    text = _fmt(metric["mean"]["mean"], d)
    diff = metric["paired_difference"]
    if diff is not None and diff["mean"] is not None:
        sign = "+" if diff["mean"] >= 0 else "−"
        text += (f"<br>{sign}{_fmt(abs(diff['mean']), d)} "
                 f"[{_fmt(diff['low'], d)}, {_fmt(diff['high'], d)}]")
    return text


COST_METRICS = ("time_to_goal", "max_path_deviation", "danger_entries", "tracking_error_mean",
                "robot_cow_strikes", "leader_blocked_seconds")
"""The columns of the unicycle-against-holonomic table."""


def _difference(d: Mapping[str, Any], key: str) -> str:
    if d["mean"] is None:
        return "–"
    digits = _digits(key)
    sign = "+" if d["mean"] >= 0 else "−"
    return (f"{sign}{_fmt(abs(d['mean']), digits)} [{_fmt(d['low'], digits)}, "
            f"{_fmt(d['high'], digits)}]")


def render(report: Mapping[str, Any], command: str) -> str:
    """``report.md``: per method and mode, each (dynamics, ground)'s means and paired
    differences from holonomic robots on open ground."""
    lines = [
        "# Realistic robots: unicycles, limits and mud",
        "",
        f"{report['seeds']} seeds per combination, paired by seed within a mode. Each cell is "
        "the mean over the seeds; under it, the mean per-seed difference from the paper's "
        "robots (holonomic) on open ground, with its 95% interval (an interval that excludes "
        "0 is the robots' or the mud's doing, not the seeds').",
        "",
        f"    {command}",
        "",
    ]
    for method, m in report["methods"].items():
        lines += [f"## {method}", ""]
        if m["failed_runs"]:
            lines += [f"{m['failed_runs']} runs failed (see the sweep's results.csv).", ""]
        labels = {key: (label, unit) for key, label, unit in METRICS}
        lines += ["What the unicycle costs on the same ground, paired by seed (unicycle minus "
                  "holonomic, 95% interval):", ""]
        header = ["mode, ground", *(
            f"{labels[k][0]} ({labels[k][1].strip()})" if labels[k][1].strip() else labels[k][0]
            for k in COST_METRICS)]
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        for name, contrast in m["unicycle_cost"].items():
            contact = name.startswith("contact")
            lines.append("| " + " | ".join([name, *(
                _difference(contrast[k], k) if contact or k not in CONTACT_ONLY else "–"
                for k in COST_METRICS)]) + " |")
        lines.append("")
        for mode, per_combo in m["modes"].items():
            keys = [k for k in METRICS if mode == "contact" or k[0] not in CONTACT_ONLY]
            lines += [f"### {mode} mode", ""]
            header = ["robots, ground", "reached B", *(
                f"{label} ({unit.strip()})" if unit.strip() else label for _, label, unit in keys)]
            lines.append("| " + " | ".join(header) + " |")
            lines.append("|" + "---|" * len(header))
            for name, entry in per_combo.items():
                share = entry["reached_goal"]["mean"]
                cells = [name, f"{_fmt(None if share is None else 100 * share, 0)}%"]
                cells += [cell(entry["metrics"][key], key) for key, _, _ in keys]
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
    return "\n".join(lines) + "\n"


def headline(report: Mapping[str, Any], metric: str = "time_to_goal"
             ) -> list[tuple[str, str, str, str]]:
    """(method, mode, combination, cell) of one metric for every method, mode and combination
    other than the baseline: the README's table."""
    rows = []
    for method, m in report["methods"].items():
        for mode, per_combo in m["modes"].items():
            for name, entry in per_combo.items():
                if name != ", ".join(BASELINE):
                    rows.append((method, mode, name, cell(entry["metrics"][metric], metric)))
    return rows


def methods_from(names: Sequence[str]) -> tuple[str, ...]:
    """The study's methods named ``Method 1``... or ``1``, ``2``, ``3``."""
    out = []
    for name in names:
        full = name if name in METHODS else f"Method {name}"
        if full not in METHODS:
            raise ValueError(f"{name!r}: expected one of 1, 2, 3")
        out.append(full)
    return tuple(out)
