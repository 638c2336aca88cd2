"""Plugins: Python files or modules that register controllers and layers.

Three ways in:

* a world file's ``plugins: [my_controllers.py, some.module]`` (files relative to the world
  file), imported before its controller is read;
* ``--plugin FILE_OR_MODULE`` on every command (files relative to the current folder);
* installed packages, through the entry-point group ``herdphys.controllers`` (each entry point
  names a module to import), loaded when a method or layer name is not otherwise known (this
  module makes :func:`load_entry_points` the controller and layer registries' ``on_missing``).

A world file is data that people share, so nothing in it runs unseen: every plugin is named on
stderr (``plugin: importing /path/my_controllers.py``) before it is imported, and YAML's
``!!python`` tags stay refused (worlds are read with a safe loader). A plugin that cannot be
imported, or that registers a name already taken, is a one-line error (exit 2).

A file plugin's source travels with a sweep's runs (:class:`Plugin`), so workers in other
processes or on other machines (Dask) import the same code without needing the file.
"""

from __future__ import annotations

import hashlib
import importlib
import re
import sys
import traceback
import types
from dataclasses import dataclass
from pathlib import Path

from herdphys.controllers.base import CONTROLLERS, LAYERS
from herdphys.engine import ROBOT_DYNAMICS
from herdphys.model import HERD_MODELS
from herdphys.schema.errors import HerdphysError
from herdphys.schema.registry import RegistrationError

ENTRY_POINT_GROUP = "herdphys.controllers"
_MODULE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


class PluginError(HerdphysError):
    """A plugin that cannot be found or imported."""


@dataclass(frozen=True)
class Plugin:
    """A plugin as loaded: a file (with its source) or an importable module."""

    ref: str
    """The absolute path of a file, or a module name."""
    module: str
    """The module name it is imported as."""
    source: str | None = None
    """A file's text (None for a module, which must be importable where it runs)."""

    @property
    def is_file(self) -> bool:
        return self.source is not None


_loaded: dict[str, Plugin] = {}
_entry_points_loaded = False


def announce(text: str) -> None:
    print(f"plugin: {text}", file=sys.stderr, flush=True)


def resolve(ref: str, base: Path | None = None) -> str:
    """A file reference made absolute (relative to ``base``), or a module name as given."""
    text = ref.strip()
    looks_like_file = text.endswith(".py") or "/" in text or "\\" in text
    if not looks_like_file and _MODULE.match(text):
        return text
    path = Path(text).expanduser()
    if not path.is_absolute():
        path = (base or Path.cwd()) / path
    return str(path.resolve())


def load(ref: str, base: Path | None = None, where: str = "--plugin") -> Plugin:
    """Import a plugin once per process (``ref`` a file or module name); ``where`` says who
    asked for it, for messages."""
    resolved = resolve(ref, base)
    if resolved in _loaded:
        return _loaded[resolved]
    if _MODULE.match(resolved):
        announce(f"importing module {resolved} (named by {where})")
        plugin = Plugin(resolved, resolved)
        _import(plugin, where)
    else:
        path = Path(resolved)
        if not path.is_file():
            raise PluginError(f"{where}: plugin file '{ref}' not found ({resolved})")
        try:
            source = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise PluginError(f"{where}: cannot read plugin file '{ref}': {exc}") from None
        digest = hashlib.sha256(f"{resolved}\n{source}".encode()).hexdigest()[:12]
        name = re.sub(r"\W", "_", path.stem)
        plugin = Plugin(resolved, f"herdphys_plugin_{name}_{digest}", source)
        announce(f"importing {resolved} (named by {where})")
        _import(plugin, where)
    _loaded[resolved] = plugin
    return plugin


def install(plugins: tuple[Plugin, ...] | list[Plugin]) -> None:
    """Import plugins shipped from another process, quietly (the sender announced them)."""
    for plugin in plugins:
        if plugin.ref not in _loaded:
            _import(plugin, "a sweep's runs")
            _loaded[plugin.ref] = plugin


def loaded() -> tuple[Plugin, ...]:
    """Every plugin imported in this process, in order (what a sweep ships to its workers)."""
    return tuple(_loaded.values())


def _import(plugin: Plugin, where: str) -> None:
    if plugin.module in sys.modules:
        return
    try:
        if plugin.source is None:
            importlib.import_module(plugin.module)
            return
        module = types.ModuleType(plugin.module)
        module.__file__ = plugin.ref
        sys.modules[plugin.module] = module
        try:
            code = compile(plugin.source, plugin.ref, "exec")
            exec(code, module.__dict__)
        except BaseException:
            del sys.modules[plugin.module]
            raise
    except RegistrationError as exc:
        raise PluginError(f"{where}: plugin {plugin.ref}: {exc}") from None
    except ModuleNotFoundError as exc:
        if plugin.source is None and exc.name == plugin.module.split(".")[0]:
            raise PluginError(f"{where}: no module named '{plugin.module}' (a plugin is a .py "
                              "file or an importable module)") from None
        raise PluginError(f"{where}: plugin {plugin.ref} failed to import: "
                          f"{_last_line(exc)}") from None
    except Exception as exc:
        raise PluginError(f"{where}: plugin {plugin.ref} failed to import: "
                          f"{_last_line(exc)}") from None


def _last_line(exc: BaseException) -> str:
    """The exception, and where in the plugin it was raised (file:line)."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    if isinstance(exc, SyntaxError):
        where = f" ({exc.filename}:{exc.lineno})"
        return f"SyntaxError: {exc.msg}{where}"
    return f"{type(exc).__name__}: {exc}{where}"


def load_entry_points() -> None:
    """Import the modules installed packages registered under ``herdphys.controllers``."""
    import importlib.metadata  # not at import: it costs a noticeable share of start-up

    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        package = entry.dist.name if entry.dist is not None else "an installed package"
        if package != "herdphys":   # herdphys's own (the policy controller) is no stranger
            announce(f"loading entry point '{entry.name}' = {entry.value} (from {package})")
        try:
            entry.load()
        except HerdphysError as exc:
            raise PluginError(f"entry point '{entry.name}' ({package}): {exc}") from None
        except Exception as exc:
            raise PluginError(f"entry point '{entry.name}' ({package}) failed to import: "
                              f"{_last_line(exc)}") from None


# A method, layer, herd model or dynamics name no registry knows is looked for in installed
# packages.
for _registry in (CONTROLLERS, LAYERS, HERD_MODELS, ROBOT_DYNAMICS):
    _registry.on_missing = load_entry_points
