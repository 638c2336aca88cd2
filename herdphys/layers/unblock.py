"""``unblock``: a blocked robot slides along what blocks it, then backs off; the leader waits
while the herd is pressed against a fence.

A robot is blocked when it achieves less than ``metrics.blocked_ratio`` of the velocity its
drive would give it without contacts (``state.blocked``, ``state.blocked_seconds``). Then:

* after ``after`` seconds blocked, the part of its command that points into what it touches
  (the mean of its contact normals) is removed, so it **slides** along the cow or the fence;
* after ``back_off_after`` seconds it **backs off**, away from the obstacle at
  ``back_off_speed`` for ``back_off_time`` seconds, and then tries again;
* while at least ``pressed_cows`` cows touch fences the herd is **pressed**: the leader
  **waits** (its command is taken out of every robot's, so the formation holds still around it)
  for up to ``max_wait`` seconds, then goes on as long before it waits again.

Why this design: pushing harder never frees a robot from a crowd or a fence; sliding costs
least, backing off frees it from a dead end, and waiting stops the leader from pulling a herd
harder into a fence it is already pressed against.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from herdphys.controllers.base import Context, Layer, register_layer
from herdphys.state import COW, FENCE, ROBOT, SimState
from herdphys.world import CountOrZero, LayerSpec, NonNegative, Positive


class UnblockSpec(LayerSpec):
    name: Literal["unblock"] = "unblock"
    after: NonNegative = 2.0
    """Seconds blocked before a robot slides along its obstacle."""
    back_off_after: Positive = 8.0
    """Seconds blocked before it backs off (sliding did not free it)."""
    back_off_time: Positive = 4.0
    """Seconds a robot backs off for."""
    back_off_speed: Positive = 0.3
    """Speed (m/s) it backs off at."""
    pressed_cows: CountOrZero = 3
    """Cows touching fences from which on the herd counts as pressed (0: never wait)."""
    max_wait: Positive = 60.0
    """Longest the leader waits (s) before it goes on for as long again."""


class Unblock(Layer):
    """See the module's docs. Telemetry: robots ``sliding`` and ``backing_off``, and whether
    the leader is ``waiting``."""

    telemetry_names = ("sliding", "backing_off", "waiting")

    def __init__(self, spec: UnblockSpec, context: Context) -> None:
        super().__init__(spec, context)
        n = context.world.robots.size
        self.back_off_until = np.full(n, -math.inf)
        self.away = np.zeros((n, 2))
        self.wait_started = -math.inf
        self.go_until = -math.inf

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        spec, t = self.spec, state.t
        self.telemetry[2] = self._wait(state, commands)
        sliding = backing = 0
        normals = self._obstacles(state) if state.blocked.any() or (
            self.back_off_until > t).any() else None
        for i in range(state.n):
            if self.back_off_until[i] > t:
                commands[i] = self.away[i] * spec.back_off_speed
                backing += 1
                continue
            if state.blocked_seconds[i] < spec.after or normals is None:
                continue
            n = normals[i]
            norm = math.hypot(n[0], n[1])
            if norm == 0.0:
                continue
            n = n / norm
            if state.blocked_seconds[i] >= spec.back_off_after:
                self.away[i] = -n
                self.back_off_until[i] = t + spec.back_off_time
                commands[i] = -n * spec.back_off_speed
                backing += 1
                continue
            into = float(commands[i] @ n)
            if into > 0.0:
                commands[i] -= into * n
                sliding += 1
        self.telemetry[0] = sliding
        self.telemetry[1] = backing

    def _wait(self, state: SimState, commands: np.ndarray) -> float:
        """Hold the formation still while the herd is pressed (see the module's docs)."""
        spec, t = self.spec, state.t
        if spec.pressed_cows == 0 or state.n == 0 or t < self.go_until:
            return 0.0
        if state.cows_on_fences < spec.pressed_cows:
            self.wait_started = -math.inf
            return 0.0
        if self.wait_started == -math.inf:
            self.wait_started = t
        if t - self.wait_started >= spec.max_wait:
            self.go_until = t + spec.max_wait
            self.wait_started = -math.inf
            return 0.0
        commands -= commands[0].copy()
        return 1.0

    def _obstacles(self, state: SimState) -> np.ndarray:
        """Per robot, the sum of the unit normals from it toward what it touches."""
        out = np.zeros((state.n, 2))
        c = state.contacts
        a, b, ka, kb, normal = c.a, c.b, c.kind_a, c.kind_b, c.normal
        # A robot is the second body of a cow-robot pair and the first of a robot-fence one.
        as_b = (kb == ROBOT) & (ka == COW)
        np.add.at(out, b[as_b], -normal[as_b])
        as_a = (ka == ROBOT) & (kb == FENCE)
        np.add.at(out, a[as_a], normal[as_a])
        pair = (ka == ROBOT) & (kb == ROBOT)
        np.add.at(out, a[pair], normal[pair])
        np.add.at(out, b[pair], -normal[pair])
        return out


register_layer(UnblockSpec, Unblock)
