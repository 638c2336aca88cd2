"""A comparison planned: every world's sweep, one combination per variant, validated first.

Each world of a :class:`~herdphys.experiments.compare.variants.CompareSpec` becomes one sweep
(:func:`~herdphys.experiments.batch.plan.plan_world_sweep`) whose combinations are the
variants: variant ``v`` on world ``w`` is ``w`` with the comparison's ``set``, the world
entry's own ``set``, a ``--quick`` cut and ``v``'s partial world applied, in that order, as
``--set`` applies them.
Every variant of a world runs on the same seeds (the world's seed, or the file's ``seed``, is
their base, as a sweep's), so a variant and the baseline are compared seed by seed.

Every combination is loaded and validated before anything runs; a problem names where it
comes from: ``variants.yaml: variants.gentle: controller.collision_aware[0].name: unknown
layer ...`` for a variant's key, the world file for a key of its own that a variant made wrong.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from herdphys.experiments.batch.columns import TIMING
from herdphys.experiments.batch.plan import (
    Axis,
    SweepPlan,
    check_seeds,
    plan_world_sweep,
    shown_path,
)
from herdphys.experiments.batch.results import TEXT_COLUMNS
from herdphys.experiments.compare.variants import (
    CompareSpec,
    Variant,
    WorldSource,
    did_you_mean,
    yaml_text,
)
from herdphys.io import plugins
from herdphys.io.loading import SET_SOURCE, parse_world, read_world_file, read_yaml
from herdphys.schema.errors import Problem, UsageError, WorldError
from herdphys.schema.version import __version__

VARIANT_KEY = "variant"
"""The sweeps' one axis: the variant's name (its ``--set`` assignments make the world)."""
MAPS_DIR = "maps"
DEFAULT_METRICS = (
    "reached_goal", "time_to_goal", "danger_entries", "max_path_deviation",
    "robot_cow_strikes", "robot_cow_impulse_max", "cow_fence_seconds",
    "leader_blocked_seconds", "formation_error_mean", "cows_left_behind",
)
"""What a comparison reports when its file names no ``metrics`` (those its worlds have)."""
FORMAT = 1


@dataclass(frozen=True)
class QuickCut:
    """What ``--quick`` cut from the comparison the file describes, in words for the report."""

    seeds: int
    full_seeds: int
    duration: float | None
    longest: float
    """The longest duration a kept world asks for without the cut (s)."""
    worlds: tuple[str, ...]
    all_worlds: int

    def describe(self) -> str:
        parts = [f"{self.seeds} seed{'s' if self.seeds != 1 else ''} instead of "
                 f"{self.full_seeds}"]
        if self.duration is not None and self.longest > self.duration:
            parts.append(f"every run cut at {self.duration:g} s (the worlds ask for up to "
                         f"{self.longest:g} s), so a run that needs longer ends before its "
                         "goal and counts as not reaching it")
        if len(self.worlds) < self.all_worlds:
            parts.append(f"{len(self.worlds)} of the {self.all_worlds} worlds "
                         f"({', '.join(self.worlds)})")
        return "--quick: " + "; ".join(parts)


@dataclass(frozen=True)
class PlannedWorld:
    source: WorldSource
    plan: SweepPlan
    duration: float
    """Each run's duration (s), after any cut."""

    @property
    def name(self) -> str:
        return self.source.name


@dataclass(frozen=True)
class ComparePlan:
    """Everything a comparison runs, validated."""

    spec: CompareSpec
    worlds: tuple[PlannedWorld, ...]
    metrics: tuple[str, ...]
    seeds: int
    quick: QuickCut | None = None
    base_seed: int | None = None
    """The base seed given (the file's ``seed`` or ``--seed``); None: each world's own."""

    @property
    def variants(self) -> tuple[str, ...]:
        return self.spec.variant_names

    @property
    def baseline(self) -> str:
        return self.spec.baseline

    @property
    def contrasts(self) -> tuple[tuple[str, str], ...]:
        """The file's pairs ``(variant, against)``, paired as with the baseline."""
        return self.spec.contrasts

    @property
    def size(self) -> int:
        return sum(w.plan.size for w in self.worlds)

    def first_command(self) -> str:
        """The command line that runs the comparison's first run alone, as printed (a
        generated map is written first, as ``map random`` writes it)."""
        world = self.worlds[0]
        plan = world.plan
        run = plan.runs()[0]
        if world.source.made_by is not None and not Path(plan.world_path).is_file():
            file = f"{world.name}.yaml"
            shown = dataclasses.replace(plan, world_path=file)
            return f"{world.source.made_by} --out {file} && {shown.command(run)}"
        shown = dataclasses.replace(plan, world_path=shown_path(plan.world_path))
        return shown.command(run)

    def identity(self) -> dict[str, Any]:
        """What ``compare.json`` records: what decides the runs' numbers (a folder holding
        another comparison is refused), and how many seeds."""
        return {
            "herdphys_compare": FORMAT,
            "variants_file": str(self.spec.path) if self.spec.path is not None else None,
            "worlds": [{"name": w.name, "file": w.plan.world_path, "sha256": w.plan.world_sha256,
                        "set": list(w.plan.overrides)} for w in self.worlds],
            "variants": {c.values[0]: list(c.assignments) for c in self.worlds[0].plan.combos},
            "seed": self.base_seed,
            "seeds": self.seeds,
            "quick": self.quick.describe() if self.quick is not None else None,
            "herdphys_version": __version__,
        }


IDENTITY = ("worlds", "variants", "seed")


def plan_compare(spec: CompareSpec, *, quick: bool = False, seeds: int | None = None,
                 base_seed: int | None = None, out: Path | None = None) -> ComparePlan:
    """Plan every world's sweep (``--quick`` cuts as the file's ``quick`` says; ``seeds`` and
    ``base_seed`` override the file's). Raises WorldError or UsageError before anything runs;
    a generated map's world file is ``out/maps/NAME.yaml``."""
    cut = spec.quick if quick else None
    n = seeds if seeds is not None else (cut.seeds if cut is not None else spec.seeds)
    base_seed = base_seed if base_seed is not None else spec.base_seed
    check_seeds(n, base_seed)
    sources = spec.worlds
    if cut is not None and cut.worlds is not None:
        sources = tuple(w for w in sources if w.name in cut.worlds)
    planned = []
    longest = 0.0
    for source in sources:
        world, full = _plan_one(spec, source, n, base_seed,
                                cut.duration if cut is not None else None, out)
        planned.append(world)
        longest = max(longest, full)
    metrics = _metrics(spec, planned)
    quick_cut = None
    if cut is not None:
        quick_cut = QuickCut(n, spec.seeds, cut.duration, longest,
                             tuple(w.name for w in planned), len(spec.worlds))
    return ComparePlan(spec, tuple(planned), metrics, n, quick_cut, base_seed)


def _plan_one(spec: CompareSpec, source: WorldSource, seeds: int, base_seed: int | None,
              cut: float | None, out: Path | None) -> tuple[PlannedWorld, float]:
    """One world's sweep, and the duration its runs have without a cut."""
    if source.text is not None:
        path = (out / MAPS_DIR / source.path.name).absolute() if out is not None else \
            source.path.absolute()
        raw = read_yaml(source.text, str(path))
        digest = hashlib.sha256(source.text.encode()).hexdigest()
    else:
        path = source.path
        raw = read_world_file(path)
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    name = str(path)
    folder = path.parent
    common = [*spec.common.assignments, *source.partial.assignments]
    places = spec.places
    groups = [(places.common(), spec.common.assignments),
              (f"{source.where}.set", source.partial.assignments)]

    def explain(exc: WorldError, values: tuple[str, ...] | None) -> WorldError:
        variant = spec.variant(values[0]) if values else None
        mine = groups if variant is None else [
            (places.variant(variant.name), combos[variant.name]), *groups]
        return WorldError.of([_explain(p, mine, variant, raw) for p in exc.problems])

    combos = {v.name: _assignments(v, raw, folder, spec, source) for v in spec.variants}
    try:
        world = parse_world(raw, name, common, base=folder)
    except WorldError as exc:
        raise explain(exc, None) from None
    full = world.time.duration
    if cut is not None and full > cut:
        quick = f"time.duration={cut:g}"
        common.append(quick)
        groups.append(("--quick", (quick,)))
    plan = plan_world_sweep(raw, name, digest, folder, common, (Axis(VARIANT_KEY, tuple(combos)),),
                      [((v,), a) for v, a in combos.items()], seeds, base_seed, explain,
                      every_problem=True)
    duration = min(full, cut) if cut is not None else full
    return PlannedWorld(source, plan, duration), full


def _assignments(variant: Variant, raw: dict[str, Any], folder: Path, spec: CompareSpec,
                 source: WorldSource) -> tuple[str, ...]:
    """A variant's ``--set`` assignments on one world: its partial world's, and ``plugins``
    with the world's own plugins first when the comparison adds any."""
    added = [*spec.common.plugins, *source.partial.plugins, *variant.partial.plugins]
    if not added:
        return variant.partial.assignments
    own = raw.get("plugins") or []
    refs = [plugins.resolve(r, folder) for r in own if isinstance(r, str)] if \
        isinstance(own, list) else []
    merged = list(dict.fromkeys([*refs, *added]))
    return (*variant.partial.assignments, f"plugins={yaml_text(merged)}")


def _in_world(raw: dict[str, Any], key: str | None) -> bool:
    """Whether the world file has ``key`` (``a.b[2].c``): if not, a problem at it is about
    a key the comparison added (an unknown key a variant brought, say)."""
    if key is None:
        return True
    node: Any = raw
    for token in key.replace("[", ".").replace("]", "").split("."):
        if isinstance(node, dict) and token in node:
            node = node[token]
        elif isinstance(node, list) and token.isdigit() and int(token) < len(node):
            node = node[int(token)]
        else:
            return False
    return True


def _related(key: str | None, assigned: str) -> bool:
    if key is None:
        return False
    return (key == assigned or key.startswith((assigned + ".", assigned + "["))
            or assigned.startswith((key + ".", key + "[")))


def _explain(problem: Problem, groups: Sequence[tuple[str, Sequence[str]]],
             variant: Variant | None, raw: dict[str, Any]) -> Problem:
    """Name the place a problem comes from: the variant (or the ``set``) whose assignment
    it is about; a problem of the world file's own keys says which variant made it."""
    if problem.source == SET_SOURCE or not _in_world(raw, problem.key):
        for place, assignments in groups:
            if any(_related(problem.key, a.partition("=")[0]) for a in assignments):
                return Problem(place, problem.key, problem.message)
        if problem.source == SET_SOURCE:
            return Problem(groups[0][0], problem.key, problem.message)
    if variant is not None:
        return Problem(problem.source, problem.key,
                       f"{problem.message} (with variant {variant.name})")
    return problem


def _metrics(spec: CompareSpec, worlds: Sequence[PlannedWorld]) -> tuple[str, ...]:
    """The metrics compared: the file's, checked against what the runs report, or the
    default set (those of it the worlds have)."""
    columns: list[str] = []
    for world in worlds:
        columns += [c for c in world.plan.metric_columns if c not in columns]
    if spec.metrics is None:
        own = plugin_telemetry()
        return (*(m for m in DEFAULT_METRICS if m in columns),
                *(c for c in columns if c in own))
    probed = all(w.plan.metric_columns for w in worlds)
    known = [c for c in columns if c not in TEXT_COLUMNS and c != "seed"] + list(TIMING)
    problems = []
    for i, metric in enumerate(spec.metrics):
        if metric in TEXT_COLUMNS:
            problems.append(Problem(spec.places.metric(i), None,
                                    f"'{metric}' is text, not a number"))
        elif metric not in known and probed:
            problems.append(Problem(spec.places.metric(i), None,
                                    f"unknown metric '{metric}'{did_you_mean(metric, known)}; "
                                    "the runs report: " + ", ".join(known[:12]) + ", ..."))
    if len(set(spec.metrics)) != len(spec.metrics):
        problems.append(Problem(spec.places.metric(0), None, "a metric is named twice"))
    if problems:
        raise WorldError.of(problems)
    return spec.metrics


def plugin_telemetry() -> frozenset[str]:
    """The telemetry means (``mean_<value>``; a layer's ``mean_<layer>_<value>``) of the
    controllers and layers that plugins registered: by default a comparison of a layer of
    one's own reports what the layer says it did, beside the standard set."""
    from herdphys.controllers.base import CONTROLLERS, LAYERS

    def ours(build: Any) -> bool:
        return str(getattr(build, "__module__", "herdphys.")).startswith("herdphys.")

    names = {f"mean_{t}" for r in CONTROLLERS.registered() if not ours(r.build)
             for t in r.build.telemetry_names}
    names |= {f"mean_{r.name}_{t}" for r in LAYERS.registered() if not ours(r.build)
              for t in r.build.telemetry_names}
    return frozenset(names)


def check_seed_options(seeds: int | None, base_seed: int | None) -> None:
    """``--seeds`` and ``--seed`` from the command line (before anything is read)."""
    if seeds is not None and seeds < 1:
        raise UsageError(f"--seeds {seeds}: must be >= 1")
    if base_seed is not None and base_seed < 0:
        raise UsageError(f"--seed {base_seed}: must be >= 0")

