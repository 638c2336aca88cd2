"""The realistic-robot study: the paper's three methods with ideal points and with unicycles,
with and without a strip of mud across the path, in both modes.

The study is a variants file that ships with herdphys, ``studies/robots.yaml``
(``herdphys compare robots`` runs it as any comparison): each method's world on the paper map
(:mod:`herdphys.experiments.methods`) in paper mode and in contact mode is a world entry, and
the variants are ``DYNAMICS, GROUND``: holonomic or unicycle robots, on open ground or with the
mud, on the same seeds. The unicycles have the schema's default limits (2 m/s, 0.5 rad/s,
0.5 m/s^2, 0.5 rad/s^2, forward only) and a 2 m x 1.2 m box footprint (a quad bike's); the mud
lies across the path's northward leg between D1 and D2, where Method 3's herd passes too, and
slows robots to a tenth of their top speed and the herd to half its drift.

Within a mode, each combination is compared with the paper's own robots on open ground
(holonomic, no mud) **paired by seed**: the mean of the per-seed differences with a 95% t
interval, so that an effect whose interval excludes 0 is the robots' or the mud's doing, not
the seeds'. This module turns the comparison's runs into the study's own report (with the
unicycle-against-holonomic contrast on each ground); everything runs through the sweep
machinery: ``--executor dask://HOST:PORT`` spreads it over a cluster and an interrupted study
resumes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.compare_plan import ComparePlan, plan_compare
from herdphys.experiments.layer_study import method_of
from herdphys.experiments.paired import value
from herdphys.experiments.results import Row
from herdphys.experiments.stats import summarize, summarize_proportion
from herdphys.experiments.variants import CompareSpec, Partial, load_variants, shipped_studies

STUDY = "robots.yaml"
METHODS = ("Method 1", "Method 2", "Method 3")
"""The study's methods (Method 1 at k_L = 3, Method 2 at alpha = 10, Method 3 from A: the
paper's worlds as shipped)."""
DYNAMICS = ("holonomic", "unicycle")
GROUNDS = ("open", "mud")
MODES = ("paper", "contact")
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
"""What the study's report shows: (metrics.json key, label, unit)."""
CONTACT_ONLY = frozenset({"robot_cow_strikes", "leader_blocked_seconds"})
BASELINE = ("holonomic", "open")


@dataclass(frozen=True)
class StudySettings:
    seeds: int | None = 20
    """Seeds per combination (None: the file's, or with ``quick`` the file's quick ones)."""
    base_seed: int | None = None
    methods: tuple[str, ...] = METHODS
    quick: bool = False
    duration: float | None = None
    """Cap on each run's duration (s)."""


def study_spec(settings: StudySettings, world_dir: Path | None = None) -> CompareSpec:
    """The shipped study file, cut to the settings' methods (world names ``methodN-MODE``)."""
    spec = load_variants(shipped_studies() / STUDY, world_dir)
    prefixes = tuple(m.lower().replace(" ", "") + "-" for m in settings.methods)
    spec = dataclasses.replace(spec, worlds=tuple(
        w for w in spec.worlds if w.name.startswith(prefixes)))
    if settings.duration is not None:
        common = spec.common
        spec = dataclasses.replace(spec, common=Partial(
            (*common.assignments, f"time.duration={settings.duration:g}"), common.plugins))
    return spec


def plan_robot_study(settings: StudySettings, world_dir: Path | None = None,
                     out: Path | None = None) -> ComparePlan:
    """The study planned and validated (a bad world fails here, before any run)."""
    return plan_compare(study_spec(settings, world_dir), quick=settings.quick,
                        seeds=None if settings.quick else settings.seeds,
                        base_seed=settings.base_seed, out=out)


def analyse(plan: ComparePlan, rows: Mapping[str, Sequence[Row]]) -> dict[str, Any]:
    """Per method, mode and (dynamics, ground): each metric's mean and its paired difference
    from holonomic robots on open ground, with 95% intervals, and the share that reached B."""
    out: dict[str, Any] = {"seeds": plan.seeds, "methods": {}}
    if plan.quick is not None:
        out["quick"] = plan.quick.describe()
    by_method: dict[str, dict[tuple[str, str, str, int], Row]] = {}
    failed: dict[str, int] = {}
    for world in plan.worlds:
        combo_world = world.plan.combos[0].world
        method = method_of(combo_world.controller.method)
        mode = combo_world.mode
        by = by_method.setdefault(method, {})
        failed[method] = failed.get(method, 0)
        for r in rows[world.name]:
            if r["status"] != "ok":
                failed[method] += 1
                continue
            dynamics, _, ground = r["variant"].partition(", ")
            by[(mode, dynamics, ground, int(r["seed_index"]))] = r
    for method, by in by_method.items():
        method_out: dict[str, Any] = {"failed_runs": failed[method], "modes": {},
                                      "unicycle_cost": {}}
        for mode in MODES:
            mode_out: dict[str, Any] = {}
            for dynamics in DYNAMICS:
                for ground in GROUNDS:
                    seeds = sorted(k for (m, d, g, k) in by
                                   if (m, d, g) == (mode, dynamics, ground))
                    chosen = [by[(mode, dynamics, ground, k)] for k in seeds]
                    entry: dict[str, Any] = {
                        "runs": len(chosen),
                        "reached_goal": summarize_proportion(
                            [value(r, "reached_goal") == 1.0 for r in chosen]).as_json(),
                        "metrics": {},
                    }
                    for key, _, _ in METRICS:
                        values = [value(r, key) for r in chosen]
                        diffs = []
                        for k, v in zip(seeds, values, strict=True):
                            base = by.get((mode, *BASELINE, k))
                            b = value(base, key) if base is not None else None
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
                        v, b = value(row, key), value(other, key)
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
    ]
    if report.get("quick"):
        lines += [f"**{report['quick']}.**", ""]
    lines += [f"    {command}", "",
              "The comparison's own report, with every run and paired difference, is "
              "compare.md (runs.csv, paired.csv, figures/).", ""]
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
