"""Reading world files: YAML (safe), ``--set`` overrides, validation, and one-line errors.

Every problem becomes a :class:`~herdphys.schema.errors.WorldError` naming the file (or ``--set``)
and
the dotted key path, e.g. ``paper.yaml: herd.model.damping: must be in (0, 1]``, and an unknown
key comes with the nearest known one (``did you mean 'damping'?``).
"""

from __future__ import annotations

import difflib
import math
import re
import types
import typing
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from herdphys import controllers
from herdphys.io import plugins
from herdphys.schema.errors import Problem, WorldError
from herdphys.schema.limits import world_limits
from herdphys.schema.paths import FOLDERS
from herdphys.schema.world import FAR_OUTSIDE, Interval, World

SET_SOURCE = "--set"


class _UniqueKeyLoader(yaml.SafeLoader):
    """safe_load that rejects a key given twice in one mapping (YAML would keep the last)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False
                       ) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, typing.Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, "a key must be a name, not a list or mapping", key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"key '{key}' appears twice in one mapping", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 _construct_mapping)

# YAML 1.1 (PyYAML) reads 1e6 and 3E-2 as text; as in YAML 1.2 and JSON they are numbers here.
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


MAX_DEPTH = 32
"""Deepest nesting of lists and mappings a world may have (a world file needs about six)."""
MAX_VALUES = 2_000_000
"""Most values a world may hold once YAML aliases are expanded (each alias is a full copy)."""


def read_yaml(text: str, source: str) -> Any:
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise WorldError(source, None, f"{where}invalid YAML: {problem}") from None
    except RecursionError:
        raise WorldError(source, None, f"nested more than {MAX_DEPTH} levels deep") from None
    _check_shape(data, source)
    return data


def _check_shape(data: Any, source: str) -> None:
    """Refuse what YAML allows but a world never needs: an alias that contains itself, very
    deep nesting, or aliases that expand to millions of copies (each costs time to check)."""
    sizes: dict[int, int] = {}

    def size(value: Any, depth: int) -> int:
        if not isinstance(value, dict | list):
            return 1
        known = sizes.get(id(value))
        if known is not None:
            return known
        if depth >= MAX_DEPTH:
            raise WorldError(source, None, f"nested more than {MAX_DEPTH} levels deep (or an "
                                           "alias refers to a mapping or list it is inside)")
        items = value.values() if isinstance(value, dict) else value
        total = 1 + sum(size(item, depth + 1) for item in items)
        if total > MAX_VALUES:
            raise WorldError(source, None, f"holds more than {MAX_VALUES} values once its "
                                           "YAML aliases are expanded")
        sizes[id(value)] = total
        return total

    size(data, 0)


def read_world_file(path: str | FilePath) -> dict[str, Any]:
    source = str(path)
    try:
        text = FilePath(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise WorldError(source, None, "no such file") from None
    except IsADirectoryError:
        raise WorldError(source, None, "is a folder, not a world file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise WorldError(source, None, f"cannot read: {exc}") from None
    raw = read_yaml(text, source)
    if not isinstance(raw, dict):
        raise WorldError(source, None,
                         "a world file must be a mapping of sections (name, herd, ...)")
    return raw


def load_world(path: str | FilePath, overrides: Sequence[str] = (), seed: int | None = None,
               plan: bool = True) -> World:
    """Load, override (``key.path=value`` strings) and validate a world file.

    Paths inside the file (such as ``controller.prediction: calibration.json``) are read from
    the file's folder; paths given with ``--set`` from the current folder. ``plan=False``
    leaves a ``path.plan`` unplanned (no waypoints): for ``herdphys plan``."""
    raw = read_world_file(path)
    return parse_world(raw, str(path), overrides, seed, base=FilePath(path).parent, plan=plan)


def parse_world(raw: dict[str, Any], source: str, overrides: Sequence[str] = (),
                seed: int | None = None, base: str | FilePath | None = None, plan: bool = True
                ) -> World:
    """Validate a raw world mapping with overrides; ``base`` is the folder relative paths in
    it (plugins, a calibration file) are read from: the world file's folder (default: the
    current folder). ``plan=False`` leaves a ``path.plan`` unplanned."""
    raw = _deep_copy(raw)
    method_before = _method_of(raw)
    set_paths = [apply_override(raw, text) for text in overrides]
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise WorldError("--seed", None, "must be >= 0")
        raw["seed"] = seed
    _load_plugins(raw, source, None if base is None else FilePath(base))
    _switch_method(raw, method_before, set_paths)
    return validate_world(raw, source, set_paths, base, plan)


def _method_of(raw: dict[str, Any]) -> Any:
    controller = raw.get("controller")
    return controller.get("method", "hold") if isinstance(controller, dict) else None


def _switch_method(raw: dict[str, Any], before: Any, set_paths: Sequence[tuple[str | int, ...]]
                   ) -> None:
    """``--set controller.method=NEW``: the file's keys that NEW does not have go, so NEW's
    defaults apply; keys given with ``--set`` stay (and are validated as NEW's)."""
    controller = raw.get("controller")
    if ("controller", "method") not in set_paths or not isinstance(controller, dict):
        return
    after = controller.get("method", "hold")
    registration = _registered(controllers.CONTROLLERS, after)
    if after == before or registration is None:
        return
    fields = registration.spec.model_fields

    def given_with_set(key: str) -> bool:
        return any(path == ("controller",) or path[:2] == ("controller", key)
                   for path in set_paths)

    for key in list(controller):
        if key not in fields and not given_with_set(key):
            del controller[key]


def _load_plugins(raw: dict[str, Any], source: str, base: FilePath | None) -> None:
    """Import the world's plugins (before its controller is read) and record them resolved,
    so the resolved world.yaml finds them from anywhere."""
    refs = raw.get("plugins")
    if refs is None:
        return
    if not isinstance(refs, list) or not all(isinstance(r, str) and r for r in refs):
        raise WorldError(source, "plugins", "must be a list of Python files or module names")
    resolved = []
    for i, ref in enumerate(refs):
        try:
            resolved.append(plugins.load(ref, base, where=f"{source}: plugins[{i}]").ref)
        except plugins.PluginError as exc:
            raise WorldError(source, f"plugins[{i}]", str(exc).split(": ", 2)[-1]) from None
    raw["plugins"] = resolved


def apply_override(raw: dict[str, Any], assignment: str) -> tuple[str | int, ...]:
    """Apply ``key.path=value`` (value read as YAML) to a raw world; returns the key path."""
    key, sep, text = assignment.partition("=")
    if not sep or not key.strip():
        raise WorldError(SET_SOURCE, None, f"'{assignment}' is not of the form key.path=value")
    tokens = _parse_key(key.strip())
    value = read_yaml(text, f"{SET_SOURCE} {key}")
    node: Any = raw
    for depth, token in enumerate(tokens[:-1]):
        here = _format_loc(tokens[: depth + 1])
        nxt = tokens[depth + 1]
        if isinstance(token, int):
            if not isinstance(node, list) or not -len(node) <= token < len(node):
                raise WorldError(SET_SOURCE, here, "no such entry")
            node = node[token]
        else:
            if not isinstance(node, dict):
                raise WorldError(SET_SOURCE, here, "cannot set a key inside a value")
            if token not in node or node[token] is None:
                node[token] = [] if isinstance(nxt, int) else {}
            node = node[token]
    last = tokens[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or not -len(node) <= last < len(node):
            raise WorldError(SET_SOURCE, _format_loc(tokens), "no such entry")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise WorldError(SET_SOURCE, _format_loc(tokens), "cannot set a key inside a value")
        node[last] = value
    return tokens


_TOKEN = re.compile(r"([^.\[\]]+)|\[(-?\d+)\]")


def _parse_key(key: str) -> tuple[str | int, ...]:
    tokens: list[str | int] = []
    for part in key.split("."):
        if not part:
            raise WorldError(SET_SOURCE, key, "empty key in path")
        pos = 0
        for match in _TOKEN.finditer(part):
            if match.start() != pos:
                raise WorldError(SET_SOURCE, key, "cannot read this key path")
            name, index = match.groups()
            if index is not None:
                tokens.append(int(index))
            elif name.lstrip("-").isdigit():
                tokens.append(int(name))
            else:
                tokens.append(name)
            pos = match.end()
        if pos != len(part):
            raise WorldError(SET_SOURCE, key, "cannot read this key path")
    return tuple(tokens)


def validate_world(raw: dict[str, Any], source: str,
                   set_paths: Sequence[tuple[str | int, ...]] = (),
                   base: str | FilePath | None = None, plan: bool = True) -> World:
    """Validate a raw world mapping; every problem found goes into one WorldError. ``base``
    is where relative paths in it start (default: the current folder). A ``path.plan`` is then
    planned into waypoints (unless ``plan=False``)."""
    problems: list[Problem] = []

    def from_set(loc: tuple[str | int, ...]) -> bool:
        return any(loc[: len(p)] == p for p in set_paths)

    def add(loc: tuple[str | int, ...], message: str) -> None:
        label = SET_SOURCE if from_set(loc) else source
        problems.append(Problem(label, _format_loc(loc) or None, message))

    file_folder = FilePath.cwd() if base is None else FilePath(base)

    def folder_of(key: str) -> FilePath:
        """Where a relative path in controller key ``key`` starts."""
        return FilePath.cwd() if from_set(("controller", key)) else file_folder

    raw = dict(raw)
    controller_raw = raw.get("controller", {"method": "hold"})
    if controller_raw is None:
        controller_raw = {"method": "hold"}
    spec = _validate_controller(controller_raw, add, folder_of)
    # Without a valid controller the other sections are still checked, against a stand-in.
    raw["controller"] = spec if spec is not None else controllers.hold.HoldSpec()
    controller_problems = len(problems)
    world: World | None = None
    try:
        world = World.model_validate(raw)
    except ValidationError as exc:
        for loc, message in _problems(exc, World):
            add(loc, message)
    # In the order of a world file: the sections first, the controller (near its end) last.
    problems[:] = [*problems[controller_problems:], *problems[:controller_problems]]
    if world is not None and not problems:
        _check_consistency(world, add)
    if world is not None and not problems:
        # What the machine can give (room to place the herd, memory) once the world is sound.
        radius_set = any(p[:3] == ("herd", "start", "radius")[: len(p)] for p in set_paths)
        count_set = any(p[:2] == ("herd", "count")[: len(p)] for p in set_paths)
        limit = world_limits(world, count_was_set=count_set and not radius_set)
        if limit is not None:
            add(limit.key, limit.message)
    if problems:
        raise WorldError.of(problems)
    assert world is not None
    if plan and world.path is not None and world.path.plan is not None:

        def fail(loc: tuple[str | int, ...], message: str) -> WorldError:
            return WorldError(SET_SOURCE if from_set(loc) else source, _format_loc(loc),
                              message)

        world = planning_module().planned_world(world, plan_world_path(world, fail))
    return world


def planning_module() -> Any:
    """:mod:`herdphys.planning`, imported on first use (it loads shapely)."""
    import herdphys.planning

    return herdphys.planning


def plan_world_path(world: World, fail: Any) -> Any:
    """Plan ``world``'s ``path.plan``: a :class:`herdphys.planning.PlanResult`, or a
    WorldError at ``path.plan`` (from ``fail(loc, message)``) when there is no path."""
    planning = planning_module()
    try:
        return planning.plan_path(world)
    except planning.PlannerMissing as exc:
        raise fail(("path", "plan", "method"), f"rrt_star needs OMPL: {exc}") from None
    except planning.NoPath as exc:
        raise fail(("path", "plan"), str(exc)) from None


def plan_for(world: World, source: str, overrides: Sequence[str] = ()) -> Any:
    """:func:`plan_world_path` with errors naming ``source``, or ``--set`` where one of the
    ``overrides`` set the key, as the loader names them."""
    set_paths = [_parse_key(text.partition("=")[0].strip()) for text in overrides]

    def fail(loc: tuple[str | int, ...], message: str) -> WorldError:
        label = SET_SOURCE if any(loc[: len(p)] == p for p in set_paths) else source
        return WorldError(label, _format_loc(loc), message)

    return plan_world_path(world, fail)


def _validate_controller(raw: Any, add: Callable[[tuple[str | int, ...], str], None],
                         folder_of: Callable[[str], FilePath]) -> BaseModel | None:
    """The controller's spec, or None after adding its problems."""
    if not isinstance(raw, dict):
        add(("controller",), "must be a mapping with a method, e.g. {method: fixed_gain}")
        return None
    method = raw.get("method", "hold")
    registration = _registered(controllers.CONTROLLERS, method)
    if registration is None:
        known = sorted(controllers.CONTROLLERS)
        hint = _did_you_mean(str(method), known)
        add(("controller", "method"),
            f"unknown method {_show(method)}{hint}; known: {', '.join(known)} (a plugin "
            "adds more: --plugin FILE or plugins: in the world)")
        return None
    layers = _validate_layers(raw.get("collision_aware", []), add)
    if layers is None:
        return None
    spec_cls = registration.spec
    try:
        return spec_cls.model_validate({**raw, "method": method, "collision_aware": layers},
                                       context={FOLDERS: folder_of})
    except ValidationError as exc:
        for loc, message in _problems(exc, spec_cls):
            add(("controller", *loc), message)
        return None


def _registered(table: dict[str, Any], name: Any) -> Any:
    """The registration of ``name``, looking in installed packages' entry points if needed."""
    if not isinstance(name, str):
        return None
    if name not in table:
        plugins.load_entry_points()
    return table.get(name)


def _validate_layers(raw: Any, add: Callable[[tuple[str | int, ...], str], None]
                     ) -> list[BaseModel] | None:
    """``controller.collision_aware``: layer names or ``{name: ..., parameters}``, in order;
    None after adding the problems of any that is wrong."""
    where = ("controller", "collision_aware")
    if raw is None:
        return []
    if not isinstance(raw, list):
        add(where, "must be a list of layer names, e.g. [gentle, unblock]")
        return None
    out: list[BaseModel] = []
    ok = True
    for i, entry in enumerate(raw):
        entry = {"name": entry} if isinstance(entry, str) else entry
        if not isinstance(entry, dict) or "name" not in entry:
            add((*where, i), "must be a layer name or {name: ..., parameters}")
            ok = False
            continue
        registration = _registered(controllers.LAYERS, entry["name"])
        if registration is None:
            known = sorted(controllers.LAYERS)
            hint = _did_you_mean(str(entry["name"]), known)
            add((*where, i, "name"), f"unknown layer {_show(entry['name'])}{hint}; known: "
                                     f"{', '.join(known) or 'none'}")
            ok = False
            continue
        try:
            out.append(registration.spec.model_validate(entry))
        except ValidationError as exc:
            for loc, message in _problems(exc, registration.spec):
                add((*where, i, *loc), message)
            ok = False
    return out if ok else None


Loc = tuple[str | int, ...]


@dataclass(frozen=True)
class _Located:
    """A pydantic error with its location cleaned of pydantic's union-member tags."""

    loc: Loc
    error: Any
    union_at: Loc | None = None
    """Where a union of kinds (``'auto'`` or a number) is, if the error is one of its members'."""
    tag: str | None = None


def _problems(exc: ValidationError, root: type[BaseModel]) -> list[tuple[Loc, str]]:
    """Every problem of a validation error as (key path, message), in words a user reads.

    An unknown key comes before the rest, and a missing key that an unknown key was probably
    meant to be (``hered`` for ``herd``) is not reported twice. The errors of a union (such as
    ``substeps: auto | int``) become one message saying what is allowed.
    """
    located = [_locate(root, error) for error in exc.errors(include_url=False)]
    unions: dict[Loc, list[_Located]] = {}
    for item in located:
        if item.union_at is not None:
            unions.setdefault(item.union_at, []).append(item)
    out: list[tuple[Loc, str, str]] = []
    for item in located:
        if item.union_at is None:
            out.append((*_located_message(item, root), item.error["type"]))
            continue
        items = unions.pop(item.union_at, None)
        if items is None:
            continue   # the union's errors were reported with its first one
        at = item.union_at
        deepest = max(items, key=lambda x: len(x.loc))
        if len(deepest.loc) > len(at):   # one kind got further (a mapping's own keys): its words
            out += [(*_located_message(x, root), x.error["type"]) for x in items
                    if x.tag == deepest.tag]
        else:
            out.append((at, _union_message(root, at, items[0].error.get("input")), "union"))
    meant = set()
    for loc, _, kind in out:
        if kind == "extra_forbidden":
            model = _model_at(root, loc[:-1])
            close = _closest(str(loc[-1]), list(model.model_fields) if model else [])
            if close is not None:
                meant.add((*loc[:-1], close))
    unknown_kinds = ("extra_forbidden", "invalid_key")
    unknown = [(loc, message) for loc, message, kind in out if kind in unknown_kinds]
    rest = [(loc, message) for loc, message, kind in out
            if kind not in unknown_kinds and not (kind == "missing" and loc in meant)]
    return [*unknown, *rest]


def _locate(root: type[BaseModel], error: Any) -> _Located:
    """Drop pydantic's union-member tags (``function-after[...]``, ``literal['auto']``, a model's
    name) from an error's location: they name its internals, not the user's keys."""
    current: Any = root
    out: list[str | int] = []
    union_at: Loc | None = None
    tag: str | None = None
    for token in error["loc"]:
        members = _members(current)
        if isinstance(token, str) and len(members) > 1:
            models = [m for m in (_as_model(x) for x in members) if m is not None]
            if not any(token in m.model_fields for m in models):
                if union_at is None:
                    union_at, tag = tuple(out), token
                chosen = next((m for m in models if m.__name__ == token), None)
                others = [x for x in members if _as_model(x) is None]
                current = chosen if chosen is not None else (
                    typing.Union[tuple(others)] if others else Any)   # noqa: UP007
                continue
        out.append(token)
        current = _child(current, token)
    return _Located(tuple(out), error, union_at, tag)


def _child(annotation: Any, token: str | int) -> Any:
    if isinstance(token, int):
        return _element_type(annotation)
    model = _as_model(annotation)
    if model is None or token not in model.model_fields:
        return Any
    return model.model_fields[token].annotation


def _annotation_at(root: type[BaseModel], loc: Loc) -> Any:
    current: Any = root
    for token in loc:
        current = _child(current, token)
    return current


def _members(annotation: Any) -> list[Any]:
    """The kinds a value may be (a union's members, None left out), keeping their checks."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        inner = typing.get_args(annotation)[0]
        if typing.get_origin(inner) in (typing.Union, types.UnionType):
            return _members(inner)
        return [annotation]
    if origin in (typing.Union, types.UnionType):
        return [m for arg in typing.get_args(annotation) for m in _members(arg)
                if m is not type(None)]
    return [annotation]


def _describe(annotation: Any) -> str:
    """A kind of value in words: ``a whole number >= 1``, ``'auto'``."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        base, *extras = typing.get_args(annotation)
        rules = [extra.func.rule for extra in extras
                 if isinstance(getattr(extra, "func", None), Interval)]
        return " ".join([_describe(base), *rules])
    if origin is typing.Literal:
        return " or ".join(repr(value) for value in typing.get_args(annotation))
    if origin in (list, tuple):
        return "a list"
    model = _as_model(annotation)
    if model is not None:
        return str(getattr(model, "described", "a mapping of keys"))
    words = {bool: "true or false", int: "a whole number", float: "a number", str: "text"}
    return words.get(annotation, getattr(annotation, "__name__", str(annotation)))


def _union_message(root: type[BaseModel], loc: Loc, value: Any) -> str:
    members = _members(_annotation_at(root, loc))
    literal_first = sorted(members, key=lambda m: typing.get_origin(m) is not typing.Literal)
    return f"must be {' or '.join(_describe(m) for m in literal_first)}, got {_show(value)}"


def _located_message(item: _Located, root: type[BaseModel]) -> tuple[Loc, str]:
    error, loc = item.error, item.loc
    kind = error["type"]
    if kind == "missing" and loc and isinstance(loc[-1], int):
        return loc[:-1], _short_list_message(root, loc[:-1], error.get("input"))
    if kind == "invalid_key":   # YAML reads `1:` or `null:` as a number or nothing, not a name
        return loc[:-1], f"a key must be a name, got {_show(loc[-1])}"
    message = _message(error, loc, root)
    if kind in {"value_error", "assertion_error"}:
        # Cross-field checks say which key they mean as "key: problem" (or "key.sub: ...").
        head, sep, rest = message.partition(": ")
        model = _model_at(root, loc)
        if sep and model is not None and head.split(".")[0] in model.model_fields:
            return (*loc, *head.split(".")), rest
    return loc, message


def _short_list_message(root: type[BaseModel], loc: Loc, value: Any) -> str:
    """A fixed-length list (a point) given too few entries."""
    args = typing.get_args(_members(_annotation_at(root, loc))[0])
    if len(args) == 2 and Ellipsis not in args:
        return f"must be a point [x, y], got {_show(value)}"
    return f"needs {len(args)} entries, got {_show(value)}"


def _message(error: Any, loc: Loc, root: type[BaseModel]) -> str:
    kind = error["type"]
    value = error.get("input")
    if kind == "extra_forbidden":
        model = _model_at(root, loc[:-1])
        known = _keys_of(model) if model is not None else []
        hint = _did_you_mean(str(loc[-1]), known)
        if not hint and known:
            hint = f"; known keys here: {', '.join(known)}"
        return f"unknown key {_show(loc[-1])}{hint}"
    if kind == "missing":
        return "required key is missing"
    if kind in {"float_type", "float_parsing", "finite_number"}:
        if kind == "finite_number" or (isinstance(value, float) and not math.isfinite(value)):
            return "must be a finite number"
        return f"must be a number, got {_show(value)}"
    if kind in {"int_type", "int_parsing", "int_from_float"}:
        return f"must be a whole number, got {_show(value)}"
    if kind in {"bool_type", "bool_parsing"}:
        return f"must be true or false, got {_show(value)}"
    if kind in {"string_type"}:
        return f"must be text, got {_show(value)}"
    if kind == "string_too_short":
        return "must not be empty"
    if kind in {"list_type", "tuple_type"}:
        return f"must be a list, got {_show(value)}"
    if kind in {"model_type", "model_attributes_type", "dict_type"}:
        return f"must be a mapping of keys, got {_show(value)}"
    if kind in {"too_short", "too_long"}:
        ctx = error.get("ctx", {})
        if isinstance(value, (list, tuple)) and ctx.get("max_length") == 2:
            return f"must be a point [x, y], got {_show(value)}"
        if "min_length" in ctx:
            return f"needs at least {ctx['min_length']} entries, got {len(value)}"
        return f"needs at most {ctx.get('max_length')} entries, got {len(value)}"
    if kind == "literal_error":
        expected = error.get("ctx", {}).get("expected", "")
        return f"must be one of {expected}, got {_show(value)}"
    if kind in {"value_error", "assertion_error"}:
        msg = str(error["msg"])
        for prefix in ("Value error, ", "Assertion failed, "):
            if msg.startswith(prefix):
                msg = msg[len(prefix):]
        return msg
    return str(error["msg"])


def _keys_of(model: type[BaseModel]) -> list[str]:
    """A model's keys, its own before those it shares with every model of its kind (a
    controller's parameters before ``collision_aware``); ``method`` is not a key to suggest."""
    inherited: set[str] = set()
    for parent in model.__mro__[1:]:
        inherited.update(getattr(parent, "model_fields", {}))
    own = [k for k in model.model_fields if k not in inherited]
    return [k for k in [*own, *(k for k in model.model_fields if k in inherited)]
            if k != "method"]


def _show(value: Any) -> str:
    if isinstance(value, list) and len(value) > 8:
        value = value[:8]          # only the start is shown: no need to write out all of it
    elif isinstance(value, dict) and len(value) > 8:
        value = dict(list(value.items())[:8])
    try:
        text = repr(value) if isinstance(value, str | bytes) else yaml.safe_dump(
            value, default_flow_style=True, width=1_000).strip().removesuffix("...").strip()
    except yaml.YAMLError:
        text = repr(value)
    text = " ".join(text.split())   # one line, whatever YAML made of it
    return text if len(text) <= 40 else text[:37] + "..."


def _did_you_mean(word: str, known: Iterable[str]) -> str:
    close = _closest(word, known)
    return f" (did you mean '{close}'?)" if close is not None else ""


def _closest(word: str, known: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(word, list(known), n=1, cutoff=0.6)
    return close[0] if close else None


def _model_at(root: type[BaseModel], loc: Sequence[str | int]) -> type[BaseModel] | None:
    """The model class that validates the value at ``loc`` (None if it is not a model)."""
    current: Any = root
    for token in loc:
        model = _as_model(current)
        if isinstance(token, int):
            current = _element_type(current)
            continue
        if model is None or token not in model.model_fields:
            return None
        current = model.model_fields[token].annotation
    return _as_model(current)


def _unwrap(annotation: Any) -> list[Any]:
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        return [x for arg in typing.get_args(annotation) for x in _unwrap(arg)]
    return [annotation]


def _as_model(annotation: Any) -> type[BaseModel] | None:
    for option in _unwrap(annotation):
        if isinstance(option, type) and issubclass(option, BaseModel):
            return option
    return None


def _element_type(annotation: Any) -> Any:
    for option in _unwrap(annotation):
        if typing.get_origin(option) in (list, tuple):
            args = typing.get_args(option)
            return args[0] if args else Any
    return Any


def _format_loc(loc: Sequence[str | int]) -> str:
    out = ""
    for token in loc:
        if isinstance(token, int):
            out += f"[{token}]"
        else:
            out += ("." if out else "") + str(token)
    return out


def _check_consistency(world: World, add: Callable[[Loc, str], None]) -> None:
    """Checks across sections, once each section is valid on its own (every problem added)."""
    spec = world.controller
    method = spec.method
    if spec.needs_path and world.path is None:
        add(("controller", "method"), f"{method} needs a path (add a path section)")
    if spec.needs_goal and world.goal is None:
        add(("controller", "method"), f"{method} needs a goal (add a goal section)")
    if spec.needs_robots and world.robots.size == 0:
        add(("robots", "count"), f"controller {method} needs at least one robot")

    width, height = world.map.width, world.map.height

    def inside(loc: tuple[str | int, ...], point: Sequence[float]) -> None:
        x, y = point
        if not (0.0 <= x <= width and 0.0 <= y <= height):
            add(loc, f"({x:g}, {y:g}) is outside the {width:g} x {height:g} map")

    if world.herd.start is not None:
        inside(("herd", "start", "center"), world.herd.start.center)
    for i, p in enumerate(world.herd.positions or []):
        inside(("herd", "positions", i), p)
    if world.robots.start is not None and world.robots.size:
        inside(("robots", "start", "center"), world.robots.start.center)
    for i, p in enumerate(world.robots.positions or []):
        inside(("robots", "positions", i), p)
    # A start disc about a centre in the map keeps every body it places within ``far`` of it.
    far = FAR_OUTSIDE * max(width, height)
    herd, robots = world.herd, world.robots
    for section, disc, bodies in (
            ("herd", herd.start if herd.positions is None else None, "cows"),
            ("robots", robots.start if robots.positions is None and robots.size > 1 else None,
             "robots")):   # a lone robot stands at the centre
        if disc is not None and disc.radius > far:
            add((section, "start", "radius"),
                f"{disc.radius:g} m places {bodies} more than {FAR_OUTSIDE:g} map sizes "
                f"({far:g} m) outside the {width:g} x {height:g} map; it may be at most "
                f"{far:g} m")
    if world.path is not None:
        for i, p in enumerate(world.path.waypoints):
            inside(("path", "waypoints", i), p)
    if world.goal is not None:
        inside(("goal", "center"), world.goal.center)
    seen: dict[str, int] = {}
    for i, region in enumerate(world.danger):
        if region.name in seen:
            add(("danger", i, "name"),
                f"{_show(region.name)} is already the name of danger[{seen[region.name]}]")
        seen[region.name] = i
    subset = world.output.record_cows
    if subset != "all" and subset.first is not None and subset.first > world.herd.size:
        add(("output", "record_cows", "first"),
            f"{subset.first} is more than the herd's {world.herd.size} cows")
    _check_robots_and_terrain(world, add)


def _check_robots_and_terrain(world: World, add: Callable[[Loc, str], None]) -> None:
    """A unicycle's per-robot headings match the robots; terrain names are unique and its
    slowing of cows leaves a damping in [0, 1)."""
    heading = world.robots.unicycle.heading
    if isinstance(heading, list) and len(heading) != world.robots.size:
        add(("robots", "unicycle", "heading"),
            f"has {len(heading)} entries for {world.robots.size} robots (give one number for "
            "all, or one per robot)")
    damping = world.herd.model.damping
    seen: dict[str, int] = {}
    for i, region in enumerate(world.terrain):
        if region.name in seen:
            add(("terrain", i, "name"),
                f"{_show(region.name)} is already the name of terrain[{seen[region.name]}]")
        seen[region.name] = i
        if region.cow_speed_factor < 1.0 and region.cow_speed_factor <= 1.0 - damping:
            add(("terrain", i, "cow_speed_factor"),
                f"must be > 1 - herd.model.damping = {1.0 - damping:.4g} (slower would need a "
                "negative damping)")


def dump_world(world: World) -> str:
    """The resolved world as YAML: every default filled in, so it runs the same again."""
    data = world.model_dump(mode="json")
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def _deep_copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value
