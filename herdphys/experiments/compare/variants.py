"""The variants file of ``herdphys compare``: which worlds, which seeds, which variants, and
the baseline they are compared with.

```yaml
worlds:                      # world files (worlds/NAME.yaml finds a shipped one), globs,
  - worlds/crossing.yaml     # a file with a partial world of its own, generated maps
  - {file: worlds/gate.yaml, name: gate-m3, set: {controller: {method: potential_field}}}
  - {random: {count: 20, seed: 100, fences: true}}
seeds: 20
baseline: bare
variants:                    # each a partial world, merged onto every world
  bare: {}
  gentle: {controller: {collision_aware: [gentle]}}
contrasts:                   # pairs of variants compared with each other, as with the baseline
  - {variant: gentle, against: bare}
```

A partial world merges as ``--set`` does, key by key: mappings merge, anything else (a list,
a number) replaces what the world had. ``plugins`` is the one list that adds to the world's
own. Paths in the file (world files, plugins, a calibration file) are read from the file's
folder. The file is read by one pydantic model (:class:`VariantsFile`); a bad key is one line
naming the file and the key, with the nearest known key. The partial worlds are checked as
worlds when the comparison is planned (:mod:`herdphys.experiments.compare.plan`), where a
problem names the file, the variant and the key.
"""

from __future__ import annotations

import difflib
import glob
import importlib.resources
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError

from herdphys.io import plugins
from herdphys.io.loading import read_yaml
from herdphys.io.overrides import apply_override
from herdphys.schema.errors import Problem, UsageError, WorldError
from herdphys.schema.paths import SHIPPED_PREFIXES, shipped_worlds
from herdphys.schema.world import MODE_HAS_CONTACTS

STUDIES_PACKAGE = "herdphys.experiments.compare"
STUDIES_FOLDER = "studies"
PATH_SUFFIXES = (".json", ".npz", ".yaml", ".yml", ".csv", ".py")
"""A relative text value with one of these endings (or a ``/``) that names a file beside the
variants file is that file's path (made absolute, so it means the same from any folder)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class RandomMaps(_Strict):
    """``{random: {...}}``: ``count`` generated maps, seeds ``seed`` to ``seed + count - 1``,
    each what ``herdphys map random --seed S`` with the same options writes."""

    count: int = Field(default=1, ge=1)
    seed: int = Field(default=0, ge=0)
    regions: int = Field(default=4, ge=0)
    fences: bool = False
    size: str = "600x400"
    method: Literal["fixed_gain", "adaptive_gain", "potential_field"] = "fixed_gain"
    cows: int = Field(default=30, ge=1)
    robots: int = Field(default=5, ge=1)
    bound: float = Field(default=30.0, gt=0)
    mode: Literal["paper", "contact"] | None = None


class RandomWorlds(_Strict):
    """Generated maps, optionally under a name of their own (``NAME-random-S``) and with a
    partial world of their own (merged before the variant), as a world file's entry: the same
    maps can then be compared under two herds, say."""

    random: RandomMaps
    name: str | None = Field(default=None, min_length=1)
    set: dict[str, Any] = {}


class WorldFile(_Strict):
    """A world file under a name of its own, with a partial world of its own (merged before
    the variant): the same file can then be compared under two methods, say."""

    file: str
    name: str | None = Field(default=None, min_length=1)
    set: dict[str, Any] = {}


def _entry_kind(value: Any) -> str:
    if isinstance(value, str):
        return "path"
    if isinstance(value, Mapping) and "random" in value:
        return "random"
    return "file"


WorldEntry = Annotated[
    Annotated[str, Tag("path")] | Annotated[WorldFile, Tag("file")]
    | Annotated[RandomWorlds, Tag("random")],
    Discriminator(_entry_kind)]


class Quick(_Strict):
    """What ``--quick`` cuts: the seeds, each run's duration (None: runs as long as the world
    says), and which worlds run (None: all)."""

    seeds: int = Field(default=3, ge=1)
    duration: float | None = Field(default=1500.0, gt=0)
    worlds: list[str] | None = None


class Contrast(_Strict):
    """Two variants paired with each other, seed by seed, as every variant is with the
    baseline: ``variant - against`` (the unicycle's cost on muddy ground, say, where the
    baseline is the holonomic robot on open ground)."""

    variant: str
    against: str


class VariantsFile(_Strict):
    """A variants file (see the module's docs)."""

    title: str | None = None
    worlds: list[WorldEntry] = Field(min_length=1)
    seeds: int = Field(default=20, ge=1)
    seed: int | None = Field(default=None, ge=0)
    """The base seed of every world's run seeds (default: each world's own ``seed``)."""
    set: dict[str, Any] = {}
    """A partial world merged onto every world, before its own and the variant's."""
    baseline: str
    variants: dict[str, dict[str, Any] | None] = Field(min_length=1)
    metrics: list[str] | None = None
    quick: Quick = Quick()
    contrasts: list[Contrast] = []


MODELS: dict[str, type[BaseModel]] = {
    "": VariantsFile, "worlds.file": WorldFile, "worlds.random": RandomWorlds,
    "worlds.random.random": RandomMaps, "quick": Quick, "contrasts": Contrast}
"""Which model's keys a location's unknown key is compared with (for "did you mean")."""


@dataclass(frozen=True)
class Places:
    """How messages name a place of the comparison: in a file (``variants.yaml: seeds``) or
    on the command line (``--variant gentle``)."""

    source: str
    inline: bool = False

    def key(self, key: str) -> str:
        return f"{self.source}: {key}" if not self.inline else key

    def variant(self, name: str) -> str:
        return f"--variant {name}" if self.inline else f"{self.source}: variants.{name}"

    def world(self, index: int, given: str) -> str:
        return f"--world {given}" if self.inline else f"{self.source}: worlds[{index}]"

    def world_set(self, index: int) -> str:
        return f"{self.source}: worlds[{index}].set"

    def common(self) -> str:
        return "--set" if self.inline else f"{self.source}: set"

    def baseline(self) -> str:
        return "--baseline" if self.inline else f"{self.source}: baseline"

    def metric(self, index: int) -> str:
        return "--metric" if self.inline else f"{self.source}: metrics[{index}]"


@dataclass(frozen=True)
class Partial:
    """A partial world as ``--set`` assignments, and the plugins it adds (absolute)."""

    assignments: tuple[str, ...] = ()
    plugins: tuple[str, ...] = ()


@dataclass(frozen=True)
class WorldSource:
    """One world of the comparison."""

    name: str
    """Its label in every table and its folder name (unique in the comparison)."""
    path: Path
    """The world file (absolute); for a generated map, the file it is written to."""
    where: str
    """How messages name the entry (``variants.yaml: worlds[2]``)."""
    partial: Partial = Partial()
    text: str | None = None
    """A generated map's YAML (its file is written with the comparison's outputs)."""
    made_by: str | None = None
    """The command that makes a generated map (``herdphys map random --seed 100 ...``)."""


@dataclass(frozen=True)
class Variant:
    name: str
    partial: Partial


@dataclass(frozen=True)
class CompareSpec:
    """A comparison as read: its worlds, variants and baseline, resolved and checked, not yet
    validated as worlds (that is :func:`~herdphys.experiments.compare.plan.plan_compare`)."""

    places: Places
    folder: Path
    worlds: tuple[WorldSource, ...]
    variants: tuple[Variant, ...]
    baseline: str
    seeds: int = 20
    base_seed: int | None = None
    common: Partial = Partial()
    metrics: tuple[str, ...] | None = None
    quick: Quick = field(default_factory=Quick)
    title: str | None = None
    path: Path | None = None
    """The variants file (None for a comparison given on the command line)."""
    contrasts: tuple[tuple[str, str], ...] = ()
    """Pairs ``(variant, against)`` compared with each other as with the baseline."""

    @property
    def variant_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variants)

    def variant(self, name: str) -> Variant:
        return next(v for v in self.variants if v.name == name)


# Finding a variants file ----------------------------------------------------------------------

def shipped_studies() -> Path:
    """The folder of the variants files that ship with herdphys (``compare layers``)."""
    folder = importlib.resources.files(STUDIES_PACKAGE) / STUDIES_FOLDER
    return folder if isinstance(folder, Path) else Path(str(folder))


def study_names() -> list[str]:
    return sorted(p.stem for p in shipped_studies().glob("*.yaml"))


def find_variants(given: str) -> Path:
    """``given`` if it is a file; a bare name (``layers``) is the shipped study of that name."""
    path = Path(given)
    if path.is_file() or path.parent != Path(".") or path.suffix not in ("", ".yaml"):
        return path
    shipped = shipped_studies() / f"{path.stem}.yaml"
    return shipped if shipped.is_file() else path


# Reading --------------------------------------------------------------------------------------

def load_variants(path: str | Path, world_dir: Path | None = None) -> CompareSpec:
    """Read and check a variants file; ``world_dir`` (a study's ``--worlds DIR``) takes the
    place of the shipped worlds for entries written ``worlds/NAME.yaml``."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        shipped = ", ".join(study_names())
        what = "is a folder" if path.is_dir() else "no such variants file"
        raise UsageError(f"{source}: {what} (the shipped ones: {shipped})")
    try:
        raw = read_yaml(path.read_text(encoding="utf-8"), source)
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{source}: cannot read: {exc}") from None
    if not isinstance(raw, dict):
        raise WorldError(source, None, "a variants file must be a mapping (worlds, seeds, "
                                       "baseline, variants, ...)")
    return build_spec(raw, Places(source), path.resolve().parent, path.resolve(), world_dir)


def inline_spec(worlds: Sequence[str], variants: Sequence[str], baseline: str | None,
                metrics: Sequence[str] = (), common: Sequence[str] = ()) -> CompareSpec:
    """A comparison from the command line: ``--world W``, ``--variant NAME=YAML``,
    ``--baseline NAME``, ``--set KEY=VALUE`` (a variants file's ``set``, one key at a time;
    paths from the current folder)."""
    places = Places("the command line", inline=True)
    if not worlds:
        raise UsageError("compare: give a variants file, or --world with --variant and "
                         "--baseline")
    if baseline is None:
        raise UsageError("--baseline: needed with --variant (which variant the others are "
                         "compared with)")
    parsed: dict[str, Any] = {}
    for text in variants:
        name, sep, value = text.partition("=")
        name = name.strip()
        if not sep or not name:
            raise UsageError(f"--variant {text}: expected NAME=YAML, e.g. "
                             "gentle='{controller: {collision_aware: [gentle]}}'")
        if name in parsed:
            raise UsageError(f"--variant {name}: given twice")
        partial = read_yaml(value, f"--variant {name}") if value.strip() else {}
        if partial is not None and not isinstance(partial, dict):
            raise UsageError(f"--variant {name}: must be a partial world (a mapping), e.g. "
                             "'{controller: {collision_aware: [gentle]}}'")
        parsed[name] = partial
    if not parsed:
        raise UsageError("--variant: give at least one, e.g. --variant bare='{}'")
    raw: dict[str, Any] = {"worlds": list(worlds), "baseline": baseline, "variants": parsed}
    if common:
        shared: dict[str, Any] = {}
        for assignment in common:
            apply_override(shared, assignment)
        raw["set"] = shared
    if metrics:
        raw["metrics"] = list(metrics)
    return build_spec(raw, places, Path.cwd(), None, None)


def build_spec(raw: dict[str, Any], places: Places, folder: Path, path: Path | None,
               world_dir: Path | None) -> CompareSpec:
    """The checked :class:`CompareSpec` of a raw variants mapping (every problem at once)."""
    try:
        model = VariantsFile.model_validate(raw)
    except ValidationError as exc:
        raise WorldError.of(schema_problems(exc, places)) from None
    problems: list[Problem] = []
    if model.baseline not in model.variants:
        names = list(model.variants)
        problems.append(Problem(places.baseline(), None,
                                f"'{model.baseline}' is not a variant"
                                f"{did_you_mean(model.baseline, names)}; the variants: "
                                f"{', '.join(names)}"))
    for name in model.variants:
        if not name.strip() or "\n" in name:
            problems.append(Problem(places.key("variants"), None,
                                    f"{name!r}: a variant needs a name on one line"))
    common = _partial(model.set, places.common(), folder, problems)
    variants = tuple(Variant(name, _partial(value or {}, places.variant(name), folder,
                                            problems))
                     for name, value in model.variants.items())
    worlds = _worlds(model, places, folder, world_dir, problems)
    names = [w.name for w in worlds]
    if model.quick.worlds is not None:
        for i, name in enumerate(model.quick.worlds):
            if name not in names:
                problems.append(Problem(places.key(f"quick.worlds[{i}]"), None,
                                        f"'{name}' is not a world of the comparison"
                                        f"{did_you_mean(name, names)}"))
    contrasts = _contrasts(model, places, problems)
    if problems:
        raise WorldError.of(problems)
    return CompareSpec(places, folder, tuple(worlds), variants, model.baseline, model.seeds,
                       model.seed, common, None if model.metrics is None else
                       tuple(model.metrics), model.quick, model.title, path, contrasts)


def _contrasts(model: VariantsFile, places: Places, problems: list[Problem]
               ) -> tuple[tuple[str, str], ...]:
    """The file's contrasts, each naming two different variants of the file, once each."""
    names = list(model.variants)
    out: list[tuple[str, str]] = []
    for i, contrast in enumerate(model.contrasts):
        pair = (contrast.variant, contrast.against)
        for key, name in zip(("variant", "against"), pair, strict=True):
            if name not in model.variants:
                problems.append(Problem(places.key(f"contrasts[{i}].{key}"), None,
                                        f"'{name}' is not a variant"
                                        f"{did_you_mean(name, names)}"))
        if pair[0] == pair[1]:
            problems.append(Problem(places.key(f"contrasts[{i}]"), None,
                                    f"'{pair[0]}' against itself: name two variants"))
        elif pair in out:
            problems.append(Problem(places.key(f"contrasts[{i}]"), None,
                                    f"'{pair[0]}' against '{pair[1]}' is given twice"))
        else:
            out.append(pair)
    return tuple(out)


def _worlds(model: VariantsFile, places: Places, folder: Path, world_dir: Path | None,
            problems: list[Problem]) -> list[WorldSource]:
    out: list[WorldSource] = []
    for i, entry in enumerate(model.worlds):
        if isinstance(entry, RandomWorlds):
            made = _random_worlds(entry.random, places.world(i, "random"), problems)
            partial = _partial(entry.set, places.world_set(i), folder, problems)
            for source in made:
                name = source.name if entry.name is None else f"{entry.name}-{source.name}"
                out.append(replace(source, name=name, path=Path(f"{name}.yaml"),
                                   partial=partial))
            continue
        given = entry if isinstance(entry, str) else entry.file
        where = places.world(i, given)
        files = world_files(given, folder, world_dir, where, problems)
        if isinstance(entry, WorldFile):
            partial = _partial(entry.set, places.world_set(i), folder, problems)
            if entry.name is not None and len(files) > 1:
                problems.append(Problem(where, None, f"name: '{entry.name}' names one world, "
                                        f"but '{given}' matches {len(files)} files"))
                continue
            out += [WorldSource(entry.name or f.stem, f, where, partial) for f in files]
        else:
            out += [WorldSource(f.stem, f, where) for f in files]
    seen: dict[str, str] = {}
    for world in out:
        if world.name == ALL:
            problems.append(Problem(world.where, None, f"'{ALL}' is the name of the pooled "
                                    "rows; give this world another name (name: ...)"))
        elif world.name in seen:
            problems.append(Problem(world.where, None, f"a second world named '{world.name}' "
                                    f"(the first: {seen[world.name]}); give one another name "
                                    "with {file: ..., name: ...}"))
        seen.setdefault(world.name, world.where)
    return out


ALL = "all"
"""The world name of the pooled rows of ``paired.csv``."""

GLOB_CHARACTERS = "*?["


def world_files(given: str, folder: Path, world_dir: Path | None, where: str,
                problems: list[Problem]) -> list[Path]:
    """The files a world entry names: a file or a glob from ``folder``; ``worlds/NAME.yaml``
    (or a glob so written) falls back on the shipped worlds, or on ``world_dir``."""
    text = given.strip()
    shipped_form = str(Path(text).parent) in SHIPPED_PREFIXES
    if world_dir is not None and shipped_form:
        folders = [world_dir]
    else:
        folders = [folder] + ([shipped_worlds()] if shipped_form else [])
    for base in folders:
        rel = Path(text).name if base is not folder else text
        full = Path(rel).expanduser()
        full = full if full.is_absolute() else base / full
        if any(c in text for c in GLOB_CHARACTERS):
            matches = sorted(Path(p) for p in glob.glob(str(full)) if Path(p).is_file())
            if matches:
                return [m.resolve() for m in matches]
        elif full.is_file():
            return [full.resolve()]
    known = sorted({p.name for base in folders for p in base.glob("*.yaml")})
    kind = "no world file matches" if any(c in text for c in GLOB_CHARACTERS) else \
        "no such world file"
    problems.append(Problem(where, None, f"{kind} '{given}'"
                            f"{did_you_mean(Path(text).name, known)}"
                            + (f" in {world_dir}" if world_dir is not None and shipped_form
                               else "")))
    return []


def _random_worlds(spec: RandomMaps, where: str, problems: list[Problem]) -> list[WorldSource]:
    """The generated maps of a ``{random: ...}`` entry: what ``map random`` writes."""
    from herdphys.io.maps import MapError, MapOptions, parse_size, random_map

    out: list[WorldSource] = []
    for k in range(spec.count):
        try:
            width, height = parse_size(spec.size)
            options = MapOptions(seed=spec.seed + k, regions=spec.regions, fences=spec.fences,
                                 width=width, height=height, method=spec.method,
                                 cows=spec.cows, robots=spec.robots, bound=spec.bound,
                                 contact=None if spec.mode is None
                                 else MODE_HAS_CONTACTS[spec.mode])
            made = random_map(options)
        except MapError as exc:
            problems.append(Problem(where, None, str(exc).replace("--", "random.")))
            return out
        name = made.world.name
        out.append(WorldSource(name, Path(f"{name}.yaml"), where, text=made.yaml(options),
                               made_by=options.command()))
    return out


def _partial(partial: Mapping[str, Any], where: str, folder: Path,
             problems: list[Problem]) -> Partial:
    """A partial world as ``--set`` assignments (mappings merge, the rest replaces), its
    plugins imported (named on screen first, as every plugin is)."""
    assignments: list[str] = []
    refs: list[str] = []

    def walk(node: Mapping[Any, Any], prefix: str) -> None:
        for key, value in node.items():
            if not isinstance(key, str) or not key or any(c in key for c in ".[]="):
                problems.append(Problem(where, prefix.rstrip(".") or None,
                                        f"{key!r}: a key must be a plain name"))
                continue
            if not prefix and key == "plugins":
                refs.extend(_plugins(value, where, folder, problems))
                continue
            if isinstance(value, Mapping) and value:
                walk(value, f"{prefix}{key}.")
            elif isinstance(value, Mapping):
                continue   # {} merges nothing
            else:
                assignments.append(f"{prefix}{key}={yaml_text(as_path(value, folder))}")

    walk(partial, "")
    return Partial(tuple(assignments), tuple(refs))


def _plugins(value: Any, where: str, folder: Path, problems: list[Problem]) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        problems.append(Problem(where, "plugins", "must be a list of Python files or module "
                                                  "names"))
        return []
    refs = []
    for i, ref in enumerate(value):
        try:
            refs.append(plugins.load(ref, folder, where=f"{where}: plugins[{i}]").ref)
        except plugins.PluginError as exc:
            problems.append(Problem(where, f"plugins[{i}]", str(exc).split(": ", 2)[-1]))
    return refs


def as_path(value: Any, folder: Path) -> Any:
    """A relative path to a file beside the variants file, made absolute (see
    :data:`PATH_SUFFIXES`); any other value as it is."""
    if not isinstance(value, str) or Path(value).is_absolute():
        return value
    if "/" not in value and not value.endswith(PATH_SUFFIXES):
        return value
    candidate = folder / value
    return str(candidate.resolve()) if candidate.is_file() else value


def yaml_text(value: Any) -> str:
    """A value as the YAML text of a ``--set`` (``[gentle]``, ``true``, ``3.0``)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000, sort_keys=False).strip()
    return text.removesuffix("...").strip()


# Messages -------------------------------------------------------------------------------------

def did_you_mean(word: str, known: Sequence[str]) -> str:
    close = difflib.get_close_matches(word, list(known), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


TAGS = {"path", "file", "random"}


def schema_problems(exc: ValidationError, places: Places) -> list[Problem]:
    """pydantic's errors as one line each, unknown keys first, with "did you mean" (and no
    "required" for the key an unknown key was probably meant to be)."""
    unknown: list[Problem] = []
    rest: list[tuple[str, Problem]] = []
    meant: set[str] = set()
    for error in exc.errors(include_url=False):
        loc = list(error["loc"])
        kind = ""
        if len(loc) >= 3 and loc[0] == "worlds" and loc[2] in TAGS:
            kind = str(loc.pop(2))
        text = _loc_text(loc)
        if error["type"] == "extra_forbidden":
            names = [str(t) for t in loc[:-1] if isinstance(t, str)]
            if kind:
                names.insert(1, kind)
            model = MODELS.get(".".join(names))
            known = list(model.model_fields) if model else []
            close = difflib.get_close_matches(str(loc[-1]), known, n=1, cutoff=0.6)
            if close:
                meant.add(_loc_text([*loc[:-1], close[0]]))
            unknown.append(Problem(places.key(text), None,
                                   f"unknown key '{loc[-1]}'{did_you_mean(str(loc[-1]), known)}"))
            continue
        rest.append((text, Problem(places.key(text) if text else places.source, None,
                                   _message(error, loc))))
    return [*unknown, *(p for text, p in rest if text not in meant)]


WORDS = {"int": "a whole number", "float": "a number", "bool": "true or false",
         "string": "text", "list": "a list", "dict": "a mapping"}


def _message(error: Mapping[str, Any], loc: Sequence[Any]) -> str:
    kind = str(error["type"])
    ctx = error.get("ctx") or {}
    got = f", got {_show(error.get('input'))}"
    if kind == "missing":
        return "required"
    if len(loc) == 2 and loc[0] == "worlds" and kind in ("model_type", "dict_type"):
        return ("must be a world file, {file: ..., name: ..., set: ...} or {random: ..., "
                "name: ..., set: ...}" + got)
    if len(loc) == 2 and loc[0] == "variants" and kind == "dict_type":
        return "must be a partial world (a mapping, {} for the world as it is)" + got
    if kind.endswith("_type") and kind.removesuffix("_type") in WORDS:
        return f"must be {WORDS[kind.removesuffix('_type')]}{got}"
    if kind == "model_type":
        return f"must be a mapping{got}"
    if kind in ("greater_than_equal", "greater_than"):
        sign, bound = (">=", ctx.get("ge")) if kind == "greater_than_equal" else (
            ">", ctx.get("gt"))
        return f"must be {sign} {bound}{got}"
    if kind == "too_short":
        return f"must not be empty{got}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected', 'one of the allowed values')}{got}"
    return str(error["msg"]).removeprefix("Value error, ")


def _show(value: Any) -> str:
    text = yaml_text(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _loc_text(loc: Sequence[Any]) -> str:
    out = ""
    for token in loc:
        out += f"[{token}]" if isinstance(token, int) else (f".{token}" if out else str(token))
    return out

