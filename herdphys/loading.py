"""Reading world files: YAML (safe), ``--set`` overrides, validation, and one-line errors.

Every problem becomes a :class:`~herdphys.errors.WorldError` naming the file (or ``--set``) and
the dotted key path, e.g. ``paper.yaml: herd.model.damping: must be in (0, 1]``, and an unknown
key comes with the nearest known one (``did you mean 'damping'?``).
"""

from __future__ import annotations

import difflib
import math
import re
import types
import typing
from collections.abc import Iterable, Sequence
from pathlib import Path as FilePath
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from herdphys import controllers, plugins
from herdphys.errors import WorldError
from herdphys.limits import world_limits
from herdphys.world import World

SET_SOURCE = "--set"


class _UniqueKeyLoader(yaml.SafeLoader):
    """safe_load that rejects a key given twice in one mapping (YAML would keep the last)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False
                       ) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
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


def read_yaml(text: str, source: str) -> Any:
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise WorldError(source, None, f"{where}invalid YAML: {problem}") from None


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

    ``plan=False`` leaves a ``path.plan`` unplanned (no waypoints): for ``herdphys plan``."""
    raw = read_world_file(path)
    return parse_world(raw, str(path), overrides, seed, base=FilePath(path).parent, plan=plan)


def parse_world(raw: dict[str, Any], source: str, overrides: Sequence[str] = (),
                seed: int | None = None, base: FilePath | None = None, plan: bool = True
                ) -> World:
    """Validate a raw world mapping with overrides; ``base`` is the folder relative paths in
    it (plugins) are read from (default: the current folder). ``plan=False`` leaves a
    ``path.plan`` unplanned."""
    raw = _deep_copy(raw)
    set_paths = [apply_override(raw, text) for text in overrides]
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise WorldError("--seed", None, "must be >= 0")
        raw["seed"] = seed
    _load_plugins(raw, source, base)
    return validate_world(raw, source, set_paths, plan)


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
                   set_paths: Sequence[tuple[str | int, ...]] = (), plan: bool = True) -> World:
    """Validate a raw world mapping; the first problem becomes a WorldError. A ``path.plan``
    is then planned into waypoints (unless ``plan=False``)."""

    def fail(loc: tuple[str | int, ...], message: str) -> WorldError:
        label = SET_SOURCE if any(loc[: len(p)] == p for p in set_paths) else source
        return WorldError(label, _format_loc(loc), message)

    raw = dict(raw)
    controller_raw = raw.get("controller", {"method": "hold"})
    if controller_raw is None:
        controller_raw = {"method": "hold"}
    spec = _validate_controller(controller_raw, fail)
    raw["controller"] = spec
    try:
        world = World.model_validate(raw)
    except ValidationError as exc:
        loc, message = _first_error(exc, World)
        raise fail(loc, message) from None
    _check_consistency(world, fail)
    radius_set = any(p[:3] == ("herd", "start", "radius")[: len(p)] for p in set_paths)
    count_set = any(p[:2] == ("herd", "count")[: len(p)] for p in set_paths)
    problem = world_limits(world, count_was_set=count_set and not radius_set)
    if problem is not None:
        raise fail(problem.key, problem.message)
    if plan and world.path is not None and world.path.plan is not None:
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


def _validate_controller(raw: Any, fail: Any) -> BaseModel:
    if not isinstance(raw, dict):
        raise fail(("controller",), "must be a mapping with a method, e.g. {method: fixed_gain}")
    method = raw.get("method", "hold")
    registration = _registered(controllers.CONTROLLERS, method)
    if registration is None:
        known = sorted(controllers.CONTROLLERS)
        hint = _did_you_mean(str(method), known)
        raise fail(("controller", "method"),
                   f"unknown method '{method}'{hint}; known: {', '.join(known)} (a plugin "
                   "adds more: --plugin FILE or plugins: in the world)")
    layers = _validate_layers(raw.get("collision_aware", []), fail)
    spec_cls = registration.spec
    try:
        return spec_cls.model_validate({**raw, "method": method, "collision_aware": layers})
    except ValidationError as exc:
        loc, message = _first_error(exc, spec_cls)
        raise fail(("controller", *loc), message) from None


def _registered(table: dict[str, Any], name: Any) -> Any:
    """The registration of ``name``, looking in installed packages' entry points if needed."""
    if not isinstance(name, str):
        return None
    if name not in table:
        plugins.load_entry_points()
    return table.get(name)


def _validate_layers(raw: Any, fail: Any) -> list[BaseModel]:
    """``controller.collision_aware``: layer names or ``{name: ..., parameters}``, in order."""
    where = ("controller", "collision_aware")
    if raw is None:
        return []
    if not isinstance(raw, list):
        raise fail(where, "must be a list of layer names, e.g. [gentle, unblock]")
    out = []
    for i, entry in enumerate(raw):
        entry = {"name": entry} if isinstance(entry, str) else entry
        if not isinstance(entry, dict) or "name" not in entry:
            raise fail((*where, i), "must be a layer name or {name: ..., parameters}")
        registration = _registered(controllers.LAYERS, entry["name"])
        if registration is None:
            known = sorted(controllers.LAYERS)
            hint = _did_you_mean(str(entry["name"]), known)
            raise fail((*where, i, "name"), f"unknown layer '{entry['name']}'{hint}; known: "
                                            f"{', '.join(known) or 'none'}")
        try:
            out.append(registration.spec.model_validate(entry))
        except ValidationError as exc:
            loc, message = _first_error(exc, registration.spec)
            raise fail((*where, i, *loc), message) from None
    return out


def _first_error(exc: ValidationError, root: type[BaseModel]) -> tuple[tuple[str | int, ...], str]:
    errors = exc.errors(include_url=False)
    error = errors[0]
    loc = tuple(error["loc"])
    kind = error["type"]
    message = _message(error, root)
    if kind in {"value_error", "assertion_error"}:
        # Cross-field checks say which key they mean as "key: problem".
        head, sep, rest = message.partition(": ")
        model = _model_at(root, loc)
        if sep and model is not None and head in model.model_fields:
            loc, message = (*loc, head), rest
    more = len(errors) - 1
    if more:
        message += f" (and {more} more problem{'s' if more > 1 else ''})"
    return loc, message


def _message(error: Any, root: type[BaseModel]) -> str:
    kind = error["type"]
    value = error.get("input")
    loc = tuple(error["loc"])
    if kind == "extra_forbidden":
        model = _model_at(root, loc[:-1])
        known = list(model.model_fields) if model is not None else []
        return f"unknown key '{loc[-1]}'{_did_you_mean(str(loc[-1]), known)}"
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


def _show(value: Any) -> str:
    text = repr(value) if isinstance(value, str) else yaml.safe_dump(
        value, default_flow_style=True, width=1_000).strip().removesuffix("...").strip()
    return text if len(text) <= 40 else text[:37] + "..."


def _did_you_mean(word: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(known), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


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


def _check_consistency(world: World, fail: Any) -> None:
    """Checks across sections, once each section is valid on its own."""
    spec = world.controller
    method = spec.method
    if spec.needs_path and world.path is None:
        raise fail(("controller", "method"), f"{method} needs a path (add a path section)")
    if spec.needs_goal and world.goal is None:
        raise fail(("controller", "method"), f"{method} needs a goal (add a goal section)")
    if spec.needs_robots and world.robots.size == 0:
        raise fail(("robots", "count"), f"controller {method} needs at least one robot")

    width, height = world.map.width, world.map.height

    def inside(loc: tuple[str | int, ...], point: Sequence[float]) -> None:
        x, y = point
        if not (0.0 <= x <= width and 0.0 <= y <= height):
            raise fail(loc, f"({x:g}, {y:g}) is outside the {width:g} x {height:g} map")

    if world.herd.start is not None:
        inside(("herd", "start", "center"), world.herd.start.center)
    for i, p in enumerate(world.herd.positions or []):
        inside(("herd", "positions", i), p)
    if world.robots.start is not None and world.robots.size:
        inside(("robots", "start", "center"), world.robots.start.center)
    for i, p in enumerate(world.robots.positions or []):
        inside(("robots", "positions", i), p)
    if world.path is not None:
        for i, p in enumerate(world.path.waypoints):
            inside(("path", "waypoints", i), p)
    if world.goal is not None:
        inside(("goal", "center"), world.goal.center)
    seen: dict[str, int] = {}
    for i, region in enumerate(world.danger):
        if region.name in seen:
            raise fail(("danger", i, "name"),
                       f"'{region.name}' is already the name of danger[{seen[region.name]}]")
        seen[region.name] = i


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
