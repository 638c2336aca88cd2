"""``slide``: followers slide along fences instead of pressing into them, and re-form after a gate.

Two rules, for every robot but the leader:

* **slide**: within ``margin`` of a fence, the part of a follower's command that points into
  the fence is removed (``u -= min(u . n, 0) n``, ``n`` the fence's normal toward the robot), so
  it moves along the fence toward wherever its slot pulls it, and never pushes;
* **re-form**: a follower whose formation slot (the leader's position plus its starting offset)
  lies beyond a fence, so that going straight at it would hit the fence, follows the leader's
  own trail instead, heading for the farthest point of the trail it can see, until its slot is
  in sight again. The leader went through the gate, so its trail does.

Why this design: a rigid formation is narrower than the herd but can be wider than a gate; the
followers' base commands (the formation's) already say where they should be, so the layer
keeps them and only changes what a fence makes impossible.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import Strict

from herdphys.controllers.base import Context, Layer, register_layer
from herdphys.state import SimState
from herdphys.world import LayerSpec, Positive

_LOOK_AHEAD = 400
"""Trail points a follower looks along for the farthest one in sight."""


class SlideSpec(LayerSpec):
    name: Literal["slide"] = "slide"
    margin: Positive = 1.0
    """Gap to a fence (m, surface to surface) within which commands into it are removed."""
    reform: Annotated[bool, Strict()] = True
    """Whether a follower cut off from its slot by a fence follows the leader's trail."""
    trail_spacing: Positive = 1.0
    """Distance (m) between the points of the leader's trail."""


class Slide(Layer):
    """See the module's docs. Telemetry ``sliding`` and ``on_trail``: how many followers."""

    telemetry_names = ("sliding", "on_trail")

    def __init__(self, spec: SlideSpec, context: Context) -> None:
        super().__init__(spec, context)
        self.fences = context.geometry.fences
        world = context.world
        self.radius = world.robots.radius
        self.max_speed = world.robots.drive.max_speed
        self.trail: list[tuple[float, float]] = []
        self.on_trail = np.full(world.robots.size, -1, dtype=np.int64)
        """Per robot: the trail index it follows (-1: its slot is in sight)."""

    def reset(self, state: SimState) -> None:
        if state.n:
            self.trail = [(float(state.robots[0, 0]), float(state.robots[0, 1]))]

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        n = state.n
        if n < 2 or not len(self.fences):
            self.telemetry[:] = 0.0
            return
        self._extend_trail(state.robots[0])
        if self.spec.reform and self.formation.rigid:
            self._reform(state, commands)
        sliding = 0
        gaps, normals = state.robot_fence.gaps, state.robot_fence.normals
        for i in range(1, n):
            if gaps[i] >= self.spec.margin:
                continue
            into = commands[i, 0] * normals[i, 0] + commands[i, 1] * normals[i, 1]
            if into < 0.0:
                commands[i, 0] -= into * normals[i, 0]
                commands[i, 1] -= into * normals[i, 1]
                sliding += 1
        self.telemetry[0] = sliding
        self.telemetry[1] = int(np.count_nonzero(self.on_trail[1:] >= 0))

    def _extend_trail(self, leader: np.ndarray) -> None:
        x, y = float(leader[0]), float(leader[1])
        lx, ly = self.trail[-1]
        if math.hypot(x - lx, y - ly) >= self.spec.trail_spacing:
            self.trail.append((x, y))

    def _reform(self, state: SimState, commands: np.ndarray) -> None:
        slots = self.formation.slots(state.robots)
        trail = np.asarray(self.trail)
        for i in range(1, state.n):
            here = state.robots[i]
            if not self.fences.blocks(here, slots[i], self.radius):
                self.on_trail[i] = -1
                continue
            start = self.on_trail[i]
            if start < 0:   # newly cut off: join the trail where it passes nearest
                start = int(np.argmin(np.hypot(*(trail - here).T)))
            target = start
            for k in range(min(len(trail) - 1, start + _LOOK_AHEAD), start, -1):
                if not self.fences.blocks(here, trail[k], self.radius):
                    target = k
                    break
            self.on_trail[i] = target
            dx, dy = trail[target] - here
            dist = math.hypot(dx, dy)
            if dist > 0.0:
                speed = min(max(math.hypot(*commands[i]), 0.5), self.max_speed, dist / self.dt)
                commands[i] = (dx / dist * speed, dy / dist * speed)


register_layer(SlideSpec, Slide)
