"""Learning controllers: herdphys worlds as Gymnasium and PettingZoo environments.

``pip install "herdphys[rl]"``, then::

    import gymnasium, herdphys.envs
    env = gymnasium.make("herdphys/Herding-v0", world="worlds/paper-fixed-gain.yaml")
    par = herdphys.envs.parallel_env(world="worlds/crossing.yaml")

Importing this package registers ``herdphys/Herding-v0`` with Gymnasium (Gymnasium 1.x loads no
plugins by entry point, so registration is on import; ``gymnasium.make(
"herdphys.envs:herdphys/Herding-v0", ...)`` imports it for you). Without Gymnasium installed
the package still imports, so that the ``policy`` controller
(:mod:`herdphys.envs.policy_controller`) runs a saved policy in a plain ``herdphys`` run.
See docs/rl.md.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

ENV_ID = "herdphys/Herding-v0"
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


def _register() -> None:
    try:
        import gymnasium
    except ImportError:
        return
    if ENV_ID not in gymnasium.registry:
        # The environment refuses a step before reset itself and passes check_env in the
        # tests, so make() adds neither wrapper: each would cost a tenth of the env's overhead.
        gymnasium.register(ENV_ID, entry_point="herdphys.envs.gym_env:HerdingEnv",
                           order_enforce=False, disable_env_checker=True)


def parallel_env(world: Any, render_mode: str | None = None, **options: Any) -> Any:
    """The PettingZoo parallel environment of a world: each robot an agent."""
    from herdphys.envs.pettingzoo_env import HerdingParallelEnv

    return HerdingParallelEnv(world, render_mode=render_mode, **options)


_register()

__all__ = ["ENV_ID", "INSTALL_HINT", "parallel_env", "rl_extra"]
