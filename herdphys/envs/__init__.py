"""Learning controllers: herdphys worlds as Gymnasium and PettingZoo environments.

``pip install "herdphys[rl]"``, then::

    import gymnasium, herdphys.envs
    env = gymnasium.make("herdphys/Herding-v1", world="worlds/paper-fixed-gain.yaml")
    par = herdphys.envs.parallel_env(world="worlds/crossing.yaml")

Importing this package registers ``herdphys/Herding-v1`` and ``herdphys/Herding-v0`` with
Gymnasium (:func:`register`, also declared in the ``gymnasium.envs`` entry point group, which
Gymnasium 1.x does not read: docs/rl.md says what a worker process needs). Without Gymnasium
installed the package still imports, so that the ``policy`` controller
(:mod:`herdphys.envs.policy_controller`) runs a saved policy in a plain ``herdphys`` run.
See docs/rl.md.
"""

from __future__ import annotations

from typing import Any

from herdphys.envs.extra import INSTALL_HINT, rl_extra
from herdphys.envs.options import DEFAULT_WORLD

ENV_ID = "herdphys/Herding-v0"
"""The first id (float64 actions, its last info has ``metrics``): kept for saved models."""
ENV_ID_V1 = "herdphys/Herding-v1"
"""The current id: float32 actions, every info of one fixed layout (docs/rl.md)."""
ENV_IDS = {ENV_ID: "herdphys.envs.gym_env:HerdingEnv",
           ENV_ID_V1: "herdphys.envs.gym_env:HerdingEnvV1"}


def register() -> None:
    """Register the ids with Gymnasium, if it is installed. Idempotent and silent: an id
    already registered (by an earlier import, or a loader of the ``gymnasium.envs`` entry
    point group) is left as it is."""
    try:    # the submodule: a loader may call this while gymnasium's __init__ still runs
        from gymnasium.envs.registration import register as gym_register
        from gymnasium.envs.registration import registry
    except ImportError:
        return
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in registry:
            # The environment refuses a step before reset itself and passes check_env in the
            # tests, so make() adds neither wrapper: each would cost a tenth of the env's
            # overhead.
            gym_register(env_id, entry_point=entry_point, order_enforce=False,
                         disable_env_checker=True)


def parallel_env(world: Any = DEFAULT_WORLD, render_mode: str | None = None,
                 **options: Any) -> Any:
    """The PettingZoo parallel environment of a world (default the paper's): each robot an
    agent. Options as :class:`~herdphys.envs.options.EnvOptions` (``max_cycles`` ...)."""
    from herdphys.envs.pettingzoo_env import HerdingParallelEnv

    return HerdingParallelEnv(world, render_mode=render_mode, **options)


def env(world: Any = DEFAULT_WORLD, render_mode: str | None = None, **options: Any) -> Any:
    """The PettingZoo AEC environment of a world: :func:`parallel_env` through PettingZoo's
    ``parallel_to_aec`` (agents act in turn, the simulation steps once all have)."""
    with rl_extra():
        from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(world, render_mode=render_mode, **options))


register()

__all__ = ["DEFAULT_WORLD", "ENV_ID", "ENV_IDS", "ENV_ID_V1", "INSTALL_HINT", "env", "parallel_env",
           "register", "rl_extra"]
