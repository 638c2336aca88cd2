"""Loading a world file: read it, apply ``--set``, import its plugins, validate, plan its path.

The jobs are each their own module; this one puts them in order. Safe YAML is
:mod:`herdphys.io.safe_yaml`, ``--set`` :mod:`herdphys.io.overrides`, the messages
:mod:`herdphys.schema.messages`, the checks across sections the world's own validators
(:class:`~herdphys.schema.world.World`), planning :mod:`herdphys.io.path_plan`.

Every problem becomes a :class:`~herdphys.schema.errors.WorldError` naming the file (or
``--set``) and the dotted key path, e.g. ``paper.yaml: herd.model.damping: must be in (0, 1]``,
and an unknown key comes with the nearest known one (``did you mean 'damping'?``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path as FilePath
from typing import Any

from pydantic import BaseModel, ValidationError

from herdphys.controllers.base import CONTROLLERS, DEFAULT_METHOD, LAYERS
from herdphys.io import plugins
from herdphys.io.overrides import SET_SOURCE, apply_override, set_by, source_of
from herdphys.io.path_plan import path_plan_for, plan_world_path, planned, planning_module
from herdphys.io.safe_yaml import MAX_DEPTH, MAX_VALUES, dump_world, read_world_file, read_yaml
from herdphys.schema.errors import Problem, WorldError
from herdphys.schema.limits import world_limits
from herdphys.schema.messages import did_you_mean, problems
from herdphys.schema.paths import FOLDERS, find_world
from herdphys.schema.renames import old_names
from herdphys.schema.wording import Loc, key_path, show
from herdphys.schema.world import SECTIONS_ONLY, World

__all__ = ["MAX_DEPTH", "MAX_VALUES", "SET_SOURCE", "apply_override", "dump_world",
           "load_world", "parse_world", "path_plan_for", "plan_world_path", "planning_module",
           "read_world_file", "read_yaml", "validate_world"]

__getattr__ = old_names(__name__, {"plan_for": "path_plan_for"}, globals())

Add = Callable[[Loc, str], None]
"""Records one problem at a key path."""


def load_world(path: str | FilePath, overrides: Sequence[str] = (), seed: int | None = None,
               plan: bool = True) -> World:
    """Load, override (``key.path=value`` strings) and validate a world file.

    Paths inside the file (such as ``controller.prediction: calibration.json``) are read from
    the file's folder; paths given with ``--set`` from the current folder. ``plan=False``
    leaves a ``path.plan`` unplanned (no waypoints): for ``herdphys plan``. A missing
    ``worlds/NAME.yaml`` (or ``NAME.yaml``) is the shipped world of that name, as on the
    command line, so the docs' paths work from any folder."""
    path = find_world(str(path))
    raw = read_world_file(path)
    return parse_world(raw, str(path), overrides, seed, base=FilePath(path).parent, plan=plan)


def parse_world(raw: dict[str, Any], source: str, overrides: Sequence[str] = (),
                seed: int | None = None, base: str | FilePath | None = None, plan: bool = True
                ) -> World:
    """Validate a raw world mapping with overrides; ``base`` is the folder relative paths in
    it (plugins, a calibration file) are read from: the world file's folder (default: the
    current folder). ``plan=False`` leaves a ``path.plan`` unplanned."""
    raw = _deep_copy(raw)
    method_before = method_of(raw.get("controller"))
    set_paths = [apply_override(raw, text) for text in overrides]
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise WorldError("--seed", None, "must be >= 0")
        raw["seed"] = seed
    _load_plugins(raw, source, None if base is None else FilePath(base))
    _switch_method(raw, method_before, set_paths)
    return validate_world(raw, source, set_paths, base, plan)


def method_of(controller: Any) -> Any:
    """The method a raw controller section names (its ``method``, or the default); None if the
    section is not a mapping."""
    return controller.get("method", DEFAULT_METHOD) if isinstance(controller, dict) else None


def _switch_method(raw: dict[str, Any], before: Any, set_paths: Sequence[Loc]) -> None:
    """``--set controller.method=NEW``: the file's keys that NEW does not have go, so NEW's
    defaults apply; keys given with ``--set`` stay (and are validated as NEW's)."""
    controller = raw.get("controller")
    if ("controller", "method") not in set_paths or not isinstance(controller, dict):
        return
    after = method_of(controller)
    registration = CONTROLLERS.get(after)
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


def validate_world(raw: dict[str, Any], source: str, set_paths: Sequence[Loc] = (),
                   base: str | FilePath | None = None, plan: bool = True) -> World:
    """Validate a raw world mapping; every problem found goes into one WorldError. ``base``
    is where relative paths in it start (default: the current folder). A ``path.plan`` is then
    planned into waypoints (unless ``plan=False``)."""
    found: list[Problem] = []

    def add(loc: Loc, message: str) -> None:
        found.append(Problem(source_of(loc, source, set_paths), key_path(loc) or None, message))

    file_folder = FilePath.cwd() if base is None else FilePath(base)

    def folder_of(key: str) -> FilePath:
        """Where a relative path in controller key ``key`` starts."""
        return FilePath.cwd() if set_by(("controller", key), set_paths) else file_folder

    raw = dict(raw)
    controller = raw.get("controller")
    spec = _validate_controller({} if controller is None else controller, add, folder_of)
    controller_problems = len(found)
    # Without a valid controller the other sections are still checked, each on its own,
    # against a stand-in.
    raw["controller"] = spec if spec is not None else _stand_in()
    world: World | None = None
    try:
        world = World.model_validate(raw, context={SECTIONS_ONLY: spec is None})
    except ValidationError as exc:
        for loc, message in problems(exc, World):
            add(loc, message)
    # In the order of a world file: the sections first, the controller (near its end) last.
    found[:] = [*found[controller_problems:], *found[:controller_problems]]
    if world is not None and not found:
        # What the machine can give (room to place the herd, memory) once the world is sound.
        radius_set = any(p[:3] == ("herd", "start", "radius")[: len(p)] for p in set_paths)
        count_set = any(p[:2] == ("herd", "count")[: len(p)] for p in set_paths)
        limit = world_limits(world, count_was_set=count_set and not radius_set)
        if limit is not None:
            add(limit.key, limit.message)
    if found:
        raise WorldError.of(found)
    assert world is not None
    return planned(world, source, set_paths) if plan else world


def _stand_in() -> BaseModel:
    """The default method's spec, which the sections of a world whose controller is wrong are
    checked against."""
    return CONTROLLERS[DEFAULT_METHOD].spec(method=DEFAULT_METHOD)


def _validate_controller(raw: Any, add: Add, folder_of: Callable[[str], FilePath]
                         ) -> BaseModel | None:
    """The controller's spec, or None after adding its problems."""
    if not isinstance(raw, dict):
        add(("controller",), "must be a mapping with a method, e.g. {method: fixed_gain}")
        return None
    method = method_of(raw)
    registration = CONTROLLERS.get(method)
    if registration is None:
        known = CONTROLLERS.names()
        hint = did_you_mean(str(method), known)
        add(("controller", "method"),
            f"unknown method {show(method)}{hint}; known: {', '.join(known)} (a plugin "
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
        for loc, message in problems(exc, spec_cls):
            add(("controller", *loc), message)
        return None


def _validate_layers(raw: Any, add: Add) -> list[BaseModel] | None:
    """``controller.collision_aware``: layer names or ``{name: ..., parameters}``, in order;
    None after adding the problems of any that is wrong."""
    where: Loc = ("controller", "collision_aware")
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
        registration = LAYERS.get(entry["name"])
        if registration is None:
            known = LAYERS.names()
            hint = did_you_mean(str(entry["name"]), known)
            add((*where, i, "name"), f"unknown layer {show(entry['name'])}{hint}; known: "
                                     f"{', '.join(known) or 'none'}")
            ok = False
            continue
        try:
            out.append(registration.spec.model_validate(entry))
        except ValidationError as exc:
            for loc, message in problems(exc, registration.spec):
                add((*where, i, *loc), message)
            ok = False
    return out if ok else None


def _deep_copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value
