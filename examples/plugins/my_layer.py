"""An example collision-aware layer, written only against herdphys's public interface: the
walkthrough of docs/compare.md writes it, checks it and compares it with the shipped layers.

``ease``: a robot within ``near`` metres (surface to surface) of any cow moves no faster than
``speed``. A plain speed cap near the herd, where the shipped ``gentle`` limits only the speed
toward each cow: simpler, and it slows a robot's sideways pass too. Its default cap is below the
strike speed (``metrics.strike_speed``, 0.3 m/s), and ``near`` leaves a robot at full speed
(2 m/s) room to brake at half its drive's acceleration (0.25 m/s^2 needs 8 m; 5 m and the
herd's own drift toward the robot make it tighter, which the comparison measures).

    python -m herdphys check-controller ease --plugin examples/plugins/my_layer.py
    python -m herdphys worlds/crossing.yaml --headless --plugin examples/plugins/my_layer.py \\
        --set "controller.collision_aware=[ease]"
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from herdphys import Layer, LayerSpec, Positive, register_layer


class EaseSpec(LayerSpec):
    name: Literal["ease"] = "ease"
    near: Positive = 5.0
    """Surface gap to the nearest cow (m) within which the cap holds."""
    speed: Positive = 0.25
    """The cap (m/s)."""


class Ease(Layer):
    """Caps each robot's command at ``speed`` while a cow is within ``near`` of it."""

    telemetry_names = ("capped",)   # robots capped this step: mean_ease_capped in metrics

    def adjust(self, state, commands):
        self.telemetry[0] = 0.0
        if len(state.cows) == 0:
            return
        reach = self.spec.near + self.world.robots.radius + self.world.herd.radius
        offsets = state.robots[:, None, :] - state.cows[None, :, :]
        near = (np.einsum("ijk,ijk->ij", offsets, offsets) < reach * reach).any(axis=1)
        speed = np.hypot(commands[:, 0], commands[:, 1])
        over = near & (speed > self.spec.speed)
        commands[over] *= (self.spec.speed / speed[over])[:, None]
        self.telemetry[0] = float(over.sum())


register_layer(EaseSpec, Ease)
