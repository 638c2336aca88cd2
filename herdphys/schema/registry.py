"""Registries: the names a world file may use for one kind of extension, and what each builds.

Controllers, layers, herd models, robot dynamics and metrics are each a :class:`Registry`. An
entry pairs a spec (the pydantic model of the world file's section, or the class itself where
there are no parameters) with the class that does the work. Three ways in, as for controllers:

* :meth:`Registry.add` at import time (a plugin file, or a module of herdphys's own);
* :meth:`Registry.add_lazy` with ``"module:attr"`` strings, imported only when the name is
  first asked for (Gymnasium's registry does the same), so that loading a world costs only the
  imports of what it uses;
* installed packages' entry points, loaded by :mod:`herdphys.io.plugins` when a name is not
  otherwise known (a registry asks its ``on_missing`` hook).

A name registered twice with different classes is an error naming where the first came from
(IR-SIM refuses a duplicate too); registering the same pair again is a no-op, so a module that
registers itself may be imported twice.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from herdphys.schema.errors import HerdphysError

S = TypeVar("S")
B = TypeVar("B")


class RegistrationError(HerdphysError):
    """An extension that cannot be registered (its name is taken, say)."""


@dataclass(frozen=True)
class Registration(Generic[S, B]):
    """One registered name."""

    name: str
    spec: S
    build: B
    origin: str
    """Where it was registered from (a file or module), for messages."""


def origin_of(obj: Any) -> str:
    """The file (or, failing that, the module) an object was defined in."""
    try:
        return inspect.getsourcefile(obj) or obj.__module__
    except (TypeError, OSError):   # defined where there is no file (python -c, a notebook)
        return str(getattr(obj, "__module__", "?"))


def resolve_ref(ref: str) -> Any:
    """``"package.module:attr"`` imported and looked up."""
    module, _, attr = ref.partition(":")
    if not attr:
        raise ValueError(f"{ref!r} is not of the form 'module:attr'")
    value: Any = importlib.import_module(module)
    for part in attr.split("."):
        value = getattr(value, part)
    return value


class Registry(Generic[S, B]):
    """The registered names of one kind of extension (see the module's docs)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        """What an entry is called in messages: ``controller``, ``layer``, ``herd model``..."""
        self._entries: dict[str, Registration[S, B]] = {}
        self._lazy: dict[str, tuple[str, str]] = {}
        self.on_missing: Callable[[], None] | None = None
        """Called once a name is not found (to load installed packages' entry points)."""

    def add(self, name: str, spec: S, build: B) -> None:
        """Register ``name``; an error if it is taken by another pair."""
        if name in self._lazy and self._lazy_matches(name, spec, build):
            # A lazy entry's module registering itself. Checking imports that module, which
            # may already have registered this very pair (then the lines below see it).
            self._lazy.pop(name, None)
        taken = self._entries.get(name)
        if taken is not None:
            if taken.spec is spec and taken.build is build:
                return
            raise RegistrationError(f"{self.kind} '{name}' is already registered (by "
                                    f"{taken.origin}); {origin_of(build)} registers it again")
        if name in self._lazy:
            raise RegistrationError(f"{self.kind} '{name}' is already registered (by "
                                    f"{self._lazy[name][1]}); {origin_of(build)} registers "
                                    "it again")
        self._entries[name] = Registration(name, spec, build, origin_of(build))

    def add_lazy(self, name: str, spec: str, build: str) -> None:
        """Register ``name`` by ``"module:attr"`` strings, imported on first use."""
        if name in self._entries or name in self._lazy:
            raise RegistrationError(f"{self.kind} '{name}' is already registered")
        self._lazy[name] = (spec, build)

    def get(self, name: object) -> Registration[S, B] | None:
        """The registration of ``name`` (importing a lazy one), or None if there is none."""
        if not isinstance(name, str):
            return None
        if name not in self._entries and name not in self._lazy and self.on_missing:
            self.on_missing()
        if name in self._lazy:
            spec_ref, build_ref = self._lazy[name]
            spec, build = resolve_ref(spec_ref), resolve_ref(build_ref)
            if name not in self._entries:      # importing the module may have registered it
                self._lazy.pop(name, None)
                self._entries[name] = Registration(name, spec, build, build_ref)
        return self._entries.get(name)

    def __getitem__(self, name: str) -> Registration[S, B]:
        found = self.get(name)
        if found is None:
            raise KeyError(self.unknown(name))
        return found

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and (name in self._entries or name in self._lazy)

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())

    def remove(self, name: str) -> None:
        """Forget ``name`` (a test cleaning up after itself); no error if it is unknown."""
        self._entries.pop(name, None)
        self._lazy.pop(name, None)

    def registered(self) -> list[Registration[S, B]]:
        """The entries imported so far (a plugin's, and herdphys's own once used), without
        importing any lazy one."""
        return list(self._entries.values())

    def names(self) -> list[str]:
        """Every known name, sorted, without importing any lazy one."""
        return sorted({*self._entries, *self._lazy})

    def unknown(self, name: object) -> str:
        """``unknown herd model 'x'; did you mean 'y'? known: ...`` for messages."""
        from difflib import get_close_matches  # only for a message: not at every start

        known = self.names()
        close = get_close_matches(str(name), known, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return f"unknown {self.kind} {name!r}{hint} (known: {', '.join(known) or 'none'})"

    def _lazy_matches(self, name: str, spec: S, build: B) -> bool:
        """Whether a lazy entry names this very pair (its module registering itself)."""
        spec_ref, build_ref = self._lazy[name]
        try:
            return resolve_ref(spec_ref) is spec and resolve_ref(build_ref) is build
        except (ImportError, AttributeError):
            return False
