"""What a sweep will run: the grid, the seeds, and one validated world per combination.

A grid is an ordered list of axes, each a world key and its values as YAML text, exactly as
``--set KEY=VALUE`` reads them. The combinations are the axes' product, the first axis
varying slowest. Every combination is loaded and validated (and its bodies placed once) before
any run starts, so a bad key or value stops the sweep at once with one line naming it.

Seeds. Run ``k`` of every combination uses the seed

    SeedSequence(base, spawn_key=(k,)).generate_state(1, dtype=uint64)[0] >> 1

(the ``k``-th child of ``SeedSequence(base).spawn(...)``, cut to 63 bits so that every CSV
reader keeps it as an integer), ``base`` being ``--seed`` or the world's own seed. The seed does
not depend on the combination, so the combinations are compared on the same seeds (paired
runs), and it does not depend on how many seeds there are, so a sweep can be given more seeds
later. Any run can be repeated alone with
``python -m herdphys WORLD --set KEY=VALUE ... --seed SEED``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import pickle
import shlex
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from herdphys.io.loading import SET_SOURCE, parse_world, read_world_file
from herdphys.io.plugins import Plugin, install
from herdphys.io.plugins import loaded as loaded_plugins
from herdphys.schema.errors import Problem, UsageError, WorldError
from herdphys.schema.paths import find_world
from herdphys.schema.world import World

GRID_SOURCE = "--grid"

GridInput = Mapping[str, Sequence[Any]] | Sequence[tuple[str, Sequence[Any]]]
"""A grid from code: ``{"controller.k_L": [1, 2, 3]}``; a str value is YAML text, as on the
command line, any other value is written as YAML (``True`` -> ``true``)."""


@dataclass(frozen=True)
class Axis:
    """One grid key and its values (YAML text, in the order given)."""

    key: str
    values: tuple[str, ...]


@dataclass(frozen=True)
class Combo:
    """One combination of grid values; ``index`` is its place in the product."""

    index: int
    values: tuple[str, ...]
    assignments: tuple[str, ...]
    world: World = field(repr=False)

    @property
    def label(self) -> str:
        """``c007``: the combination's name in run folder names."""
        return f"c{self.index:03d}"


@dataclass(frozen=True)
class RunSpec:
    """One run: a combination and a seed. Picklable, so it can travel to another process or
    machine: the plugins it needs travel with it and are imported there before its world is
    read (see :mod:`herdphys.io.plugins`)."""

    combo: int
    values: tuple[str, ...]
    seed_index: int
    seed: int
    world: World = field(repr=False)
    source: str = "<world>"
    out: Path | None = None
    """Run folder to write (``--keep-runs``), or None for metrics only."""
    plugins: tuple[Plugin, ...] = ()

    @property
    def key(self) -> tuple[tuple[str, ...], int]:
        return self.values, self.seed_index

    def __reduce__(self) -> str | tuple[Any, ...]:
        if not self.plugins:
            return super().__reduce__()
        bare = dataclasses.replace(self, plugins=())
        return _with_plugins, (self.plugins, pickle.dumps(bare))


def _with_plugins(shipped: tuple[Plugin, ...], run: bytes) -> RunSpec:
    """Unpickle a run after importing its plugins (its world may name their classes)."""
    install(shipped)
    out: RunSpec = pickle.loads(run)
    return dataclasses.replace(out, plugins=shipped)


@dataclass(frozen=True)
class SweepPlan:
    """Everything a sweep runs, in the canonical order (combination, then seed index)."""

    world_path: str
    world_sha256: str
    overrides: tuple[str, ...]
    axes: tuple[Axis, ...]
    base_seed: int
    seeds: tuple[int, ...]
    combos: tuple[Combo, ...]
    metric_columns: tuple[str, ...] = ()
    """The metric columns the runs will fill, in the order the runs report them."""
    plugins: tuple[Plugin, ...] = ()
    """The plugins loaded when the sweep was planned, shipped with every run."""

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(axis.key for axis in self.axes)

    @property
    def size(self) -> int:
        return len(self.combos) * len(self.seeds)

    def runs(self, runs_dir: Path | None = None) -> list[RunSpec]:
        """Every run; with ``runs_dir`` each writes its folder ``<combo>-seed<k>`` there."""
        out: list[RunSpec] = []
        for combo in self.combos:
            for k, seed in enumerate(self.seeds):
                folder = runs_dir / f"{combo.label}-seed{k}" if runs_dir is not None else None
                out.append(RunSpec(combo.index, combo.values, k, seed,
                                   combo.world.model_copy(update={"seed": seed}),
                                   self.world_path, folder, self.plugins))
        return out

    def command(self, run: RunSpec) -> str:
        """The command line that repeats one run on its own, with a ``--plugin`` for each
        plugin the run needs that its world file does not name itself."""
        sets = [*self.overrides, *self.combos[run.combo].assignments]
        named = set(run.world.plugins)
        plugins = [p.ref for p in self.plugins if p.ref not in named]
        parts = ["python", "-m", "herdphys", self.world_path,
                 *(part for ref in plugins for part in ("--plugin", shown_path(ref))),
                 *(part for s in sets for part in ("--set", s)),
                 "--seed", str(run.seed), "--headless"]
        return shlex.join(parts)


def shown_path(ref: str) -> str:
    """A path as a command line shows it: relative to the current folder when it lies inside
    it (a module name, or a path outside, as it is)."""
    path = Path(ref)
    if not path.is_absolute():
        return ref
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return ref


def derive_seed(base: int, index: int) -> int:
    """The seed of run ``index`` (documented in the module docstring)."""
    state = np.random.SeedSequence(base, spawn_key=(index,)).generate_state(1, dtype=np.uint64)
    return int(state[0]) >> 1


def parse_grid_option(text: str) -> Axis:
    """``KEY=V1,V2,...`` from the command line; commas inside [] {} or quotes do not split."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise UsageError(f"--grid {text}: expected KEY=VALUE1,VALUE2,...")
    return make_axis(key, split_values(values, key))


def split_values(text: str, key: str) -> list[str]:
    items: list[str] = []
    depth = 0
    quote = ""
    current = ""
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(current)
            current = ""
            continue
        current += ch
    items.append(current)
    return items


def make_axis(key: str, values: Iterable[Any]) -> Axis:
    texts = [_as_yaml_text(v) for v in values]
    if not texts:
        raise UsageError(f"--grid {key}: needs at least one value")
    for text in texts:
        if not text:
            raise UsageError(f"--grid {key}: empty value (values are separated by commas)")
    seen: set[str] = set()
    for text in texts:
        if text in seen:
            raise UsageError(f"--grid {key}: value {text} is given twice")
        seen.add(text)
    return Axis(key, tuple(texts))


def normalize_grid(grid: GridInput | Sequence[Axis]) -> tuple[Axis, ...]:
    """Axes from a mapping, a list of (key, values) pairs, or Axis objects; keys checked."""
    items: Iterable[Any] = grid.items() if isinstance(grid, Mapping) else grid
    axes = tuple(item if isinstance(item, Axis) else make_axis(item[0], item[1])
                 for item in items)
    seen: set[str] = set()
    for axis in axes:
        if axis.key in seen:
            raise UsageError(f"--grid {axis.key}: key is given twice")
        if axis.key == "seed":
            raise UsageError("--grid seed: seeds come from --seeds (how many) and --seed (base)")
        seen.add(axis.key)
    return axes


def plan_sweep(world_path: str | Path, grid: GridInput | Sequence[Axis] = (), seeds: int = 1,
               overrides: Sequence[str] = (), base_seed: int | None = None) -> SweepPlan:
    """Expand and validate a sweep: raises WorldError or UsageError before anything runs. A
    missing ``worlds/NAME.yaml`` is the shipped world of that name, as :func:`load_world`
    and the command line find it."""
    world_path = find_world(str(world_path))
    axes = normalize_grid(grid)
    check_seeds(seeds, base_seed)
    set_keys = {text.partition("=")[0].strip() for text in overrides}
    for axis in axes:
        if axis.key in set_keys:
            raise UsageError(f"--grid {axis.key}: the key is also given with --set")
    raw = read_world_file(world_path)
    digest = hashlib.sha256(Path(world_path).read_bytes()).hexdigest()
    combos = [(tuple(values), tuple(f"{axis.key}={value}" for axis, value
                                    in zip(axes, values, strict=True)))
              for values in itertools.product(*(axis.values for axis in axes))]

    def explain(exc: WorldError, values: tuple[str, ...] | None) -> WorldError:
        return exc if values is None else _grid_error(exc, axes, values)

    return plan_world_sweep(raw, str(world_path), digest, Path(world_path).parent, overrides, axes,
                      combos, seeds, base_seed, explain)


def check_seeds(seeds: int, base_seed: int | None) -> None:
    """``--seeds`` and ``--seed`` as a sweep takes them (a usage error otherwise)."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise UsageError(f"--seeds {seeds}: must be a whole number >= 1")
    if base_seed is not None and base_seed < 0:
        raise UsageError(f"--seed {base_seed}: must be >= 0")


Explain = Callable[[WorldError, "tuple[str, ...] | None"], WorldError]
"""Says where a world's problems come from: given the error and the combination's values
(None for the world with the common overrides only), the error to raise."""


def plan_world_sweep(raw: dict[str, Any], source: str, digest: str, folder: Path,
               overrides: Sequence[str], axes: Sequence[Axis],
               combos: Sequence[tuple[tuple[str, ...], tuple[str, ...]]], seeds: int,
               base_seed: int | None, explain: Explain, every_problem: bool = False
               ) -> SweepPlan:
    """One world's runs: each combination (its axis values and the ``--set`` assignments
    that make it) on the same seeds, every combination validated and probed first.

    :func:`plan_sweep` gives it a grid's product (and stops at the first combination with a
    problem); a comparison its variants (``every_problem``: each variant's problems, once)."""
    check_seeds(seeds, base_seed)
    try:
        base = parse_world(raw, source, overrides, base=folder)
    except WorldError as exc:
        raise explain(exc, None) from None
    base_seed = base.seed if base_seed is None else base_seed
    seed_list = tuple(derive_seed(base_seed, k) for k in range(seeds))
    planned: list[Combo] = []
    columns: list[str] = []
    problems: list[Problem] = []
    for index, (values, assignments) in enumerate(combos):
        try:
            world = parse_world(raw, source, [*overrides, *assignments], seed_list[0],
                                base=folder)
            merge_in_order(columns, _probe(world, source))
        except WorldError as exc:
            if not every_problem:
                raise explain(exc, values) from None
            problems += [p for p in explain(exc, values).problems if p not in problems]
            continue
        planned.append(Combo(index, tuple(values), tuple(assignments), world))
    if problems:
        raise WorldError.of(problems)
    return SweepPlan(source, digest, tuple(overrides), tuple(axes), base_seed, seed_list,
                     tuple(planned), tuple(columns), loaded_plugins())


def merge_in_order(merged: list[str], names: Sequence[str]) -> None:
    """Add the names ``merged`` lacks, each right after the name it follows in ``names``
    (contact mode's ``danger.D1.touches`` goes next to ``danger.D1.closest_approach``)."""
    at = 0
    for name in names:
        if name in merged:
            at = merged.index(name) + 1
        else:
            merged.insert(at, name)
            at += 1


def _probe(world: World, source: str) -> list[str]:
    """Run one step: placing the herd can still reject a world (a crowded start), and the
    metrics a run reports (hence the columns of ``results.csv``) depend only on the world."""
    from herdphys.experiments.batch.columns import metric_columns
    from herdphys.run import run_world

    one_step = world.model_copy(update={
        "time": world.time.model_copy(update={"duration": world.time.dt})})
    try:
        return metric_columns(run_world(one_step, source, record=False).metrics)
    except WorldError:
        raise
    except Exception:
        return []   # a fault is the runs' outcome, recorded as failed rows, not bad input


def _grid_error(exc: WorldError, axes: Sequence[Axis], values: Sequence[str]) -> WorldError:
    """Say which grid key and value each problem comes from, a line each."""
    if not axes:
        return exc
    return WorldError.of([_grid_problem(p, axes, values) for p in exc.problems])


def _grid_problem(problem: Problem, axes: Sequence[Axis], values: Sequence[str]) -> Problem:
    key = problem.key or ""
    for axis, value in zip(axes, values, strict=True):
        related = (key == axis.key or key.startswith((axis.key + ".", axis.key + "["))
                   or axis.key.startswith((key + ".", key + "[")))
        if problem.source == SET_SOURCE and related:
            return Problem(GRID_SOURCE, key, f"{problem.message} (value {value})")
    combination = ", ".join(f"{a.key}={v}" for a, v in zip(axes, values, strict=True))
    return Problem(problem.source, problem.key,
                   f"{problem.message} (with --grid {combination})")


def _as_yaml_text(value: Any) -> str:
    if isinstance(value, str):
        return value.strip()
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000).strip()
    return text.removesuffix("...").strip()
