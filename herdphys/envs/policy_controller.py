"""``method: policy``: a saved learned policy as a controller, for runs, sweeps and videos.

    controller: {method: policy, file: runs/ppo/policy.npz}

The file is an :class:`~herdphys.envs.policies.MlpPolicy` (``export_sb3`` writes one). It
keeps the environment options it was trained with, so the controller builds the same
observation (:mod:`herdphys.envs.observation`, cast to float32 as the environment returns it),
holds each action for ``action_repeat`` steps, and commands the leader (the formation moves
the followers) or every robot, exactly as the environment would: a run of this controller is
the episode the environment gives with the same policy and seed.

It is found through the entry point ``herdphys.controllers`` (installed with herdphys), so
world files need no ``plugins:`` line; it needs numpy only, not the ``rl`` extra. A relative
``file`` is read from the current folder and recorded absolute in the resolved world.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

import numpy as np
from pydantic import AfterValidator

from herdphys.controllers.base import Context, Controller, register
from herdphys.envs.observation import ObservationBuilder
from herdphys.envs.policies import MlpPolicy
from herdphys.schema.errors import HerdphysError
from herdphys.schema.world import ControllerSpec, Name

if TYPE_CHECKING:
    from herdphys.model.state import SimState


def _policy_file(text: str) -> str:
    path = Path(text).expanduser()
    if not path.is_absolute():
        path = Path.cwd() / path
    if not path.is_file():
        raise ValueError(f"no such policy file: {text} ({path})")
    return str(path.resolve())


class PolicySpec(ControllerSpec):
    method: Literal["policy"] = "policy"
    file: Annotated[Name, AfterValidator(_policy_file)]
    """The saved policy (.npz)."""
    label = "learned policy"


class PolicyController(Controller):
    """Runs a saved :class:`~herdphys.envs.policies.MlpPolicy` on the observation it was
    trained on (see the module's docs)."""

    def __init__(self, spec: PolicySpec, context: Context) -> None:
        super().__init__(spec, context)
        self.policy = MlpPolicy.load(spec.file)
        options = self.policy.options
        self.builder = ObservationBuilder(context.world, options)
        if self.builder.size != self.policy.input_size:
            raise HerdphysError(
                f"policy {spec.file}: takes {self.policy.input_size} observed numbers, but this "
                f"world gives {self.builder.size} (robots, goal, path, danger and fences must "
                "match the world it was trained on)")
        self.all_robots = options.action == "robots"
        n = context.world.robots.size
        wanted = 2 * n if self.all_robots else 2
        if self.policy.output_size != wanted:
            raise HerdphysError(f"policy {spec.file}: gives {self.policy.output_size} numbers; "
                                f"this world's robots need {wanted}")
        self.repeat = options.action_repeat
        self.max_speed = self.builder.max_speed
        self.velocity = np.zeros((n if self.all_robots else 1, 2))
        self._obs = np.zeros((1, self.builder.size), dtype=np.float32)
        self._leader = np.zeros(1, dtype=np.int64)
        self._count = 0

    def reset(self, state: SimState) -> None:
        self.builder.bind(state)
        self._count = 0

    def command(self, state: SimState, out: np.ndarray) -> None:
        if self._count % self.repeat == 0:
            self.builder.build(state, self._leader, self._obs)
            action = self.policy(self._obs[0])
            self.velocity[:] = np.clip(action.reshape(-1, 2), -1.0, 1.0) * self.max_speed
        self._count += 1
        if self.all_robots:
            out[:] = self.velocity
        else:
            self.formation.commands(state.robots, float(self.velocity[0, 0]),
                                    float(self.velocity[0, 1]), out)


register(PolicySpec, PolicyController)
