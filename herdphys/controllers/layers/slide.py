"""``slide``: followers slide along fences instead of pressing into them, and re-form after a gate.

Two rules, for every robot but the leader:

* **slide**: within ``margin`` of a fence, the part of a follower's command that points into
  the fence is removed (``u -= min(u . n, 0) n``, ``n`` the fence's normal toward the robot), so
  it moves along the fence toward wherever its slot pulls it, and never pushes;
* **re-form**: a follower whose formation slot (the leader's position plus its starting offset)
  lies beyond a fence, so that going straight at it would hit the fence, follows the leader's
  own trail instead, heading for the farthest point of the trail it can see, until its slot is
  in sight again. The leader went through the gate, so its trail does. It goes no nearer the
  leader along the trail than its slot's distance, and holds where it would: followers that
  closed on a leader pressed into a corner would box it in.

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
from herdphys.model.kernels import njit
from herdphys.model.mapgeometry import line_hits_fence
from herdphys.model.state import SimState
from herdphys.schema.world import LayerSpec, Positive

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


@njit(cache=True)
def slide_followers(robots: np.ndarray, offsets: np.ndarray, reform: bool,
                    segments: np.ndarray, half: np.ndarray, radius: float, trail: np.ndarray,
                    trail_count: int, on_trail: np.ndarray, gaps: np.ndarray,
                    normals: np.ndarray, margin: float, max_speed: float, dt: float,
                    commands: np.ndarray, counts: np.ndarray) -> None:
    """Both rules of the module's docs for every follower, in place; ``counts`` gets how many
    followers slide and how many follow the trail."""
    n = robots.shape[0]
    sliding = 0
    following = 0
    for i in range(1, n):
        x = robots[i, 0]
        y = robots[i, 1]
        if reform:
            sx = robots[0, 0] + offsets[i, 0]
            sy = robots[0, 1] + offsets[i, 1]
            if not line_hits_fence(segments, half, x, y, sx, sy, radius):
                on_trail[i] = -1
            else:
                start = on_trail[i]
                if start < 0:   # newly cut off: join the trail where it passes nearest
                    best = np.inf
                    for k in range(trail_count):
                        d2 = (trail[k, 0] - x) ** 2 + (trail[k, 1] - y) ** 2
                        if d2 < best:
                            best = d2
                            start = k
                target = start
                # The leader went along its trail, so a trail point counts as in sight when
                # the straight line to it does not cross a fence (a trail that hugs a fence
                # would look blocked to a body-wide test).
                for k in range(min(trail_count - 1, start + _LOOK_AHEAD), start, -1):
                    if not line_hits_fence(segments, half, x, y, trail[k, 0], trail[k, 1],
                                           0.0):
                        target = k
                        break
                # Not onto the leader: the follower goes no nearer the leader along the trail
                # than its slot's distance, and holds where the trail it could reach is all
                # nearer, so followers never crowd the leader into a corner.
                keep2 = offsets[i, 0] ** 2 + offsets[i, 1] ** 2
                lx = robots[0, 0]
                ly = robots[0, 1]
                while target > start and (trail[target, 0] - lx) ** 2 + \
                        (trail[target, 1] - ly) ** 2 < keep2:
                    target -= 1
                on_trail[i] = target
                following += 1
                dx = trail[target, 0] - x
                dy = trail[target, 1] - y
                dist = math.sqrt(dx * dx + dy * dy)
                if (trail[target, 0] - lx) ** 2 + (trail[target, 1] - ly) ** 2 < keep2:
                    commands[i, 0] = 0.0
                    commands[i, 1] = 0.0
                elif dist > 0.0:
                    speed = math.sqrt(commands[i, 0] ** 2 + commands[i, 1] ** 2)
                    speed = min(max(speed, 0.5), max_speed, dist / dt)
                    commands[i, 0] = dx / dist * speed
                    commands[i, 1] = dy / dist * speed
        if gaps[i] < margin:
            into = commands[i, 0] * normals[i, 0] + commands[i, 1] * normals[i, 1]
            if into < 0.0:
                commands[i, 0] -= into * normals[i, 0]
                commands[i, 1] -= into * normals[i, 1]
                sliding += 1
    counts[0] = sliding
    counts[1] = following


class Slide(Layer):
    """See the module's docs. Telemetry ``sliding`` and ``on_trail``: how many followers."""

    telemetry_names = ("sliding", "on_trail")

    def __init__(self, spec: SlideSpec, context: Context) -> None:
        super().__init__(spec, context)
        self.fences = context.geometry.fences
        world = context.world
        self.radius = world.robots.radius
        self.max_speed = world.robots.drive.max_speed
        self.trail = np.zeros((1024, 2))
        self.trail_count = 0
        self.on_trail = np.full(world.robots.size, -1, dtype=np.int64)
        """Per robot: the trail index it follows (-1: its slot is in sight)."""
        self.reform = bool(spec.reform and self.formation.rigid)
        self._counts = np.zeros(2)

    def reset(self, state: SimState) -> None:
        if state.n:
            self.trail[0] = state.robots[0]
            self.trail_count = 1

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        if state.n < 2 or not len(self.fences):
            return
        self._extend_trail(state.robots[0])
        fences = self.fences
        slide_followers(state.robots, self.formation.offsets, self.reform, fences.segments,
                        fences.half, self.radius, self.trail, self.trail_count, self.on_trail,
                        state.robot_fence.gaps, state.robot_fence.normals, self.spec.margin,
                        self.max_speed, self.dt, commands, self._counts)
        self.telemetry[:] = self._counts

    def _extend_trail(self, leader: np.ndarray) -> None:
        last = self.trail[self.trail_count - 1]
        if math.hypot(leader[0] - last[0], leader[1] - last[1]) < self.spec.trail_spacing:
            return
        if self.trail_count == len(self.trail):
            self.trail = np.concatenate([self.trail, np.zeros_like(self.trail)])
        self.trail[self.trail_count] = leader
        self.trail_count += 1


register_layer(SlideSpec, Slide)
