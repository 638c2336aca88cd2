"""The ``rl`` extra: which packages it brings, and one line saying how to install it when an
environment module finds one missing. Its own module, so the environment modules and the
package's ``__init__`` both import it without importing each other."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

RL_PACKAGES = ("gymnasium", "pettingzoo")
INSTALL_HINT = "pip install 'herdphys[rl]'"


@contextlib.contextmanager
def rl_extra() -> Iterator[None]:
    """Imports of the ``rl`` extra's packages: one that is missing fails in one line that says
    how to install it, as a ModuleNotFoundError still (``except ImportError`` goes on
    working)."""
    try:
        yield
    except ModuleNotFoundError as exc:
        missing = (exc.name or "").partition(".")[0]
        if missing not in RL_PACKAGES:
            raise
        raise ModuleNotFoundError(f"herdphys.envs needs {missing}: {INSTALL_HINT}",
                                  name=exc.name) from None
