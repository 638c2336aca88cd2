"""Old names of renamed functions and classes, kept working: a module's ``__getattr__`` that
serves each old name as its new one and warns (DeprecationWarning) where it is used."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, MutableMapping
from typing import Any


def old_names(module: str, renamed: Mapping[str, str], scope: MutableMapping[str, Any]
              ) -> Callable[[str], Any]:
    """The ``__getattr__`` of ``module`` (PEP 562): ``renamed`` maps each old name to the new
    one, looked up in ``scope`` (the module's globals) when the old name is first asked for,
    which warns; the old name is then a global of the module, so it warns once."""

    def __getattr__(name: str) -> Any:
        new = renamed.get(name)
        if new is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(f"{module}.{name} is now {module}.{new}; the old name will go",
                      DeprecationWarning, stacklevel=2)
        scope[name] = scope[new]
        return scope[name]

    return __getattr__
