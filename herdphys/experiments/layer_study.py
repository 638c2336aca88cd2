"""The collision-aware layer study: every method with and without each layer, where bodies
matter.

The study is a variants file that ships with herdphys, ``studies/layers.yaml``
(``herdphys compare layers`` runs it as any comparison): on each study world
(``crossing.yaml``: robots start behind the herd; ``gate.yaml``: the herd through a gate into
a pen; ``paper-fenced-lane.yaml``: the paper's map with the path fenced in; ``yard-pen.yaml``
and ``yard-race.yaml``: a pen filled through a 6 m gate, and along a 4 m race), all in contact
mode, each method is a world entry and each layer set a variant, so a method's runs with and
without a layer share their herd start and noise: they are compared **paired by seed**, each
layer's effect being the mean of its per-seed differences from the bare method, with a 95% t
interval. The layer sets come from the file, and ``layer-study --plugin my_layer.py`` adds a
variant for each layer the plugin registers, so a layer of one's own is measured as the
shipped ones are. This module turns the comparison's runs into the study's own report
(a table per world and method); everything runs through the sweep machinery, so
``--executor dask://HOST:PORT`` spreads it over a cluster and an interrupted study resumes.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.compare_plan import ComparePlan, plan_compare
from herdphys.experiments.paired import value
from herdphys.experiments.results import Row
from herdphys.experiments.stats import summarize, summarize_proportion
from herdphys.experiments.variants import (
    CompareSpec,
    Partial,
    Variant,
    load_variants,
    shipped_studies,
)

STUDY = "layers.yaml"
BARE = "none"
"""The variant without layers: the baseline of every layer set."""
METHOD_LABELS = {"fixed_gain": "Method 1", "adaptive_gain": "Method 2",
                 "potential_field": "Method 3"}
METRICS: tuple[tuple[str, str, str], ...] = (
    ("robot_cow_strikes", "strikes", ""),
    ("robot_cow_strikes_commanded", "strikes commanded", ""),
    ("robot_cow_contacts", "robot-cow contacts", ""),
    ("robot_cow_impulse_max", "hardest impact", " N s"),
    ("robot_cow_impulse_total", "push on cows", " N s"),
    ("robot_fence_contacts", "robot-fence contacts", ""),
    ("cow_fence_seconds", "cow-fence contact", " cow s"),
    ("leader_blocked_seconds", "leader blocked", " s"),
    ("formation_error_mean", "formation error", " m"),
    ("time_to_goal", "time to goal", " s"),
    ("cows_in_goal", "cows in goal", ""),
    ("danger_entries", "danger entries", ""),
)
"""What the study's report shows: (metrics.json key, label, unit)."""


@dataclass(frozen=True)
class StudySettings:
    seeds: int | None = 20
    """Seeds per combination (None: the file's, or with ``quick`` the file's quick ones)."""
    base_seed: int | None = None
    quick: bool = False
    """Cut as the file's ``quick:`` says (3 seeds, runs of 1500 s, Method 1 only)."""
    methods: tuple[str, ...] | None = None
    """Only these methods (``Method 1``, ...); None: all the file has."""
    layer_sets: tuple[str, ...] | None = None
    """Only these variants (the bare one is always kept); None: all."""
    worlds: tuple[str, ...] | None = None
    """Only these world files (``crossing``, ...); None: all."""
    duration: float | None = None
    """Cap on each run's duration (s), beyond what ``quick`` does."""


def method_of(plan_world_method: str) -> str:
    return METHOD_LABELS.get(plan_world_method, plan_world_method)


def plugin_layers() -> list[str]:
    """The layers the plugins loaded in this process define (``--plugin my_layer.py``)."""
    from herdphys.io.plugins import loaded
    from herdphys.schema.world import LayerSpec

    names: list[str] = []
    for plugin in loaded():
        module = sys.modules.get(plugin.module)
        for obj in vars(module).values() if module is not None else ():
            if (isinstance(obj, type) and issubclass(obj, LayerSpec) and obj is not LayerSpec
                    and obj.__module__ == plugin.module and "name" in obj.model_fields):
                name = obj.model_fields["name"].default
                if isinstance(name, str) and name not in names:
                    names.append(name)
    return names


def with_layers(spec: CompareSpec, layers: Sequence[str]) -> CompareSpec:
    """The study with a variant for each of ``layers`` alone (those it has not already)."""
    have = set(spec.variant_names)
    extra = tuple(Variant(name, Partial((f"controller.collision_aware=[{name}]",)))
                  for name in layers if name not in have)
    return dataclasses.replace(spec, variants=(*spec.variants, *extra)) if extra else spec


def study_spec(settings: StudySettings, world_dir: Path | None = None,
               layers: Sequence[str] = ()) -> CompareSpec:
    """The shipped study file, with ``layers`` added and cut to the settings."""
    spec = with_layers(load_variants(shipped_studies() / STUDY, world_dir), layers)
    if settings.methods is not None:
        spec = dataclasses.replace(spec, worlds=tuple(
            w for w in spec.worlds if _method_of_entry(w.partial.assignments)
            in settings.methods))
    if settings.worlds is not None:
        spec = dataclasses.replace(spec, worlds=tuple(
            w for w in spec.worlds if w.path.stem in settings.worlds))
    if settings.layer_sets is not None:
        keep = {BARE, *settings.layer_sets}
        spec = dataclasses.replace(spec, variants=tuple(
            v for v in spec.variants if v.name in keep))
    if settings.duration is not None:
        common = spec.common
        spec = dataclasses.replace(spec, common=Partial(
            (*common.assignments, f"time.duration={settings.duration:g}"), common.plugins))
    return spec


def _method_of_entry(assignments: Sequence[str]) -> str | None:
    for text in assignments:
        key, _, value = text.partition("=")
        if key == "controller.method":
            return method_of(value)
    return None


def plan_layer_study(settings: StudySettings, world_dir: Path | None = None,
                     layers: Sequence[str] = (), out: Path | None = None) -> ComparePlan:
    """The study planned and validated (a bad world fails here, before any run)."""
    return plan_compare(study_spec(settings, world_dir, layers), quick=settings.quick,
                        seeds=None if settings.quick else settings.seeds,
                        base_seed=settings.base_seed, out=out)


def analyse(plan: ComparePlan, rows: Mapping[str, Sequence[Row]]) -> dict[str, Any]:
    """Per world, method and layer set: each metric's mean and its paired difference from the
    bare method, with 95% intervals, and the share of runs that reached the goal."""
    out: dict[str, Any] = {"seeds": plan.seeds, "worlds": {}}
    if plan.quick is not None:
        out["quick"] = plan.quick.describe()
    for world in plan.worlds:
        stem = Path(world.plan.world_path).stem
        method = method_of(world.plan.combos[0].world.controller.method)
        world_rows = rows[world.name]
        by = {(r["variant"], int(r["seed_index"])): r for r in world_rows if r["status"] == "ok"}
        entry_world = out["worlds"].setdefault(stem, {"failed_runs": 0, "methods": {}})
        entry_world["failed_runs"] += sum(1 for r in world_rows if r["status"] != "ok")
        method_out: dict[str, Any] = {}
        for name in plan.variants:
            seeds = sorted(k for (v, k) in by if v == name)
            entry: dict[str, Any] = {
                "runs": len(seeds),
                "reached_goal": summarize_proportion(
                    [value(by[(name, k)], "reached_goal") == 1.0 for k in seeds]).as_json(),
                "metrics": {},
            }
            for key, _, _ in METRICS:
                values = [value(by[(name, k)], key) for k in seeds]
                mean = summarize([v for v in values if v is not None])
                diffs = []
                for k, v in zip(seeds, values, strict=True):
                    base = value(by[(BARE, k)], key) if (BARE, k) in by else None
                    if v is not None and base is not None:
                        diffs.append(v - base)
                entry["metrics"][key] = {
                    "mean": mean.as_json(),
                    "paired_difference": (summarize(diffs).as_json()
                                          if name != BARE else None),
                }
            method_out[name] = entry
        entry_world["methods"][method] = method_out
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
    ]
    if report.get("quick"):
        lines += [f"**{report['quick']}.**", ""]
    lines += [f"    {command}", "",
              "The comparison's own report, with every run and paired difference, is "
              "compare.md (runs.csv, paired.csv, figures/).", ""]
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
