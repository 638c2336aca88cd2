"""A herd model that pushes every cow with one constant force: the smallest herd model.

    python -m herdphys worlds/paper-fixed-gain.yaml --headless \
        --plugin examples/plugins/constant_push.py \
        --set "herd.model={kind: constant_push, force: [0.05, 0.0], damping: 0.9}"

or, in a world file::

    plugins: [constant_push.py]
    herd:
      model: {kind: constant_push, force: [0.05, 0.0], damping: 0.9}

The engine applies the force with the model's damping, as it applies the paper's: in paper mode
each step is ``v' = damping * v + force * dt / mass`` and ``p' = p + dt * v``, so a herd at rest
drifts toward ``force * dt / (mass * (1 - damping))`` m/s (tests/test_herd_models.py checks
the positions against the closed form).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from herdphys import HerdContext, HerdModel, HerdModelSpec, Number, World, register_herd_model


class ConstantPushSpec(HerdModelSpec):
    """``herd.model: {kind: constant_push, force: [fx, fy], damping: a}``."""

    kind: Literal["constant_push"] = "constant_push"
    force: tuple[Number, Number] = (0.05, 0.0)
    """The force on every cow (N), the same at every step."""


class ConstantPush(HerdModel):
    """Every cow feels ``spec.force``; nothing else (no cows, no robots, no noise)."""

    def __init__(self, spec: ConstantPushSpec, context: HerdContext) -> None:
        super().__init__(spec, context)
        self.force = np.array(spec.force, dtype=float)

    def forces(self, state, out):
        out[:] = self.force          # (m, 2), N; the engine measures the closest cows

    @classmethod
    def lone_cow_speed(cls, world: World) -> float:
        """The speed a cow drifts toward (contact mode's substeps must resolve it)."""
        spec, herd = world.herd.model, world.herd
        return math.hypot(*spec.force) * world.time.dt / (herd.mass * (1.0 - spec.damping))


register_herd_model(ConstantPushSpec, ConstantPush)
