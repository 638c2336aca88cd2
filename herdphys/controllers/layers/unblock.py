"""``unblock``: a blocked robot slides along what blocks it, then backs off; while the herd is
pressed against a fence, the leader steps back until the herd sees it past the fence, and waits;
a leader that cows walk after faster than it goes walks on ahead of them.

A robot is blocked when it achieves less than ``metrics.blocked_ratio`` of the velocity its
drive would give it without contacts (``state.blocked``, ``state.blocked_seconds``). Then:

* after ``after`` seconds blocked, the part of its command that points into what it touches
  (the mean of its contact normals) is removed, so it **slides** along the cow or the fence
  (a command that met it head-on keeps its speed along it, toward the leader);
* after ``back_off_after`` seconds it **backs off**, away from the obstacle at
  ``back_off_speed`` for ``back_off_time`` seconds, and then tries again.

The herd is **pressed** while at least ``pressed_cows`` cows touch fences. A herd follows its
leader in a straight line, so a herd pressed against a fence is usually one whose leader has
gone round the fence's end (a lane's corner, a gate's post): the line from the herd's centre to
the leader crosses the fence. The leader then **backs off** along its own trail, to the latest
point from which that line is clear; there it **waits** rather than step out of the herd's
sight again, while the herd is pressed (for at most ``max_wait`` seconds, after which it goes
on as long before it may wait again). A herd pressed against a fence with its leader in sight
is left to the method. The followers keep their places about the leader: the leader's change
of command is applied to every robot.

A leader **keeps ahead** of cows that walk after it: where cows behind it (along the way its
method leads on, :meth:`~herdphys.controllers.base.Controller.way_on`) walk that way faster
than the leader goes and would reach it within ``keep_ahead`` seconds, the leader's speed
along the way is raised to the fastest of theirs (at most its drive's ``max_speed``); the
part of its command across the way is the method's, and the followers keep their places.
Only a method that declares a way on is led on so (the paper's three methods: Methods 1 and 2
along their path, Method 3 along its field's direction); one that chooses afresh each step
where to go keeps its own commands.

Why this design: pushing harder never frees a robot from a crowd or a fence; sliding costs
least, backing off frees it from a dead end; and a leader that keeps pulling a herd into a
fence only presses it harder, where one in its sight leads it round. A leader that slows for
a herd that walks at it (Method 1's speed law slows the leader as the herd falls behind) is
caught by it: cows that walk into a robot shove it onto others, and a robot closed in among
followers cannot lead out without striking (docs/collision-aware.md, "Crowds"). Walking on
ahead of them, at their pace, is what a leader of followers does.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from herdphys.controllers.base import Context, Layer, register_layer
from herdphys.model.kernels import njit
from herdphys.model.state import COW, FENCE, ROBOT, SimState
from herdphys.schema.rows import Telemetry
from herdphys.schema.world import CountOrZero, LayerSpec, NonNegative, Positive

_TRAIL_SPACING = 1.0
"""Distance (m) between the points of the leader's trail."""


@njit(cache=True)
def fastest_after(cows: np.ndarray, cow_velocities: np.ndarray, lx: float, ly: float,
                  ex: float, ey: float, speed: float, contact_gap: float, horizon: float
                  ) -> float:
    """The fastest pace along ``(ex, ey)`` of the cows behind the leader at ``(lx, ly)`` that
    walk that way faster than ``speed`` and would reach it within ``horizon`` seconds, or
    -inf if none does: one pass over the cows."""
    top = -math.inf
    for j in range(cows.shape[0]):
        ox = cows[j, 0] - lx
        oy = cows[j, 1] - ly
        if ox * ex + oy * ey >= 0.0:
            continue                      # not behind it
        pace = cow_velocities[j, 0] * ex + cow_velocities[j, 1] * ey
        closing = pace - speed
        if closing <= 0.0 or pace <= top:
            continue
        if math.hypot(ox, oy) - contact_gap < closing * horizon:
            top = pace
    return top


class UnblockSpec(LayerSpec):
    name: Literal["unblock"] = "unblock"
    after: NonNegative = 1.0
    """Seconds blocked before a robot slides along its obstacle."""
    back_off_after: Positive = 8.0
    """Seconds blocked before it backs off (sliding did not free it)."""
    back_off_time: Positive = 4.0
    """Seconds a robot backs off for."""
    back_off_speed: Positive = 0.3
    """Speed (m/s) a robot backs off at."""
    pressed_cows: CountOrZero = 1
    """Cows touching fences from which on the herd counts as pressed (0: never)."""
    return_speed: Positive = 0.5
    """Speed (m/s) the leader steps back along its trail at while the herd is pressed."""
    max_wait: Positive = 120.0
    """Longest the leader waits for a pressed herd (s) before it goes on for as long again."""
    keep_ahead: NonNegative = 5.0
    """Seconds within which cows walking after the leader faster than it goes would reach it,
    from which on it walks on ahead of them at their pace (0: never)."""


class Unblock(Layer):
    """See the module's docs. Telemetry: robots ``sliding`` and ``backing_off``, whether
    the leader is ``waiting`` for a pressed herd (1: stepping back, 2: waiting in sight), and
    by how much it walks on ``ahead`` of the cows after it (m/s)."""

    telemetry_names = ("sliding", "backing_off", "waiting",
                       Telemetry("ahead", unit="m/s", label="keeping ahead by"))

    def __init__(self, spec: UnblockSpec, context: Context) -> None:
        super().__init__(spec, context)
        n = context.world.robots.size
        self.fences = context.geometry.fences
        self.back_off_until = np.full(n, -math.inf)
        self.away = np.zeros((n, 2))
        self.trail: list[tuple[float, float]] = []
        self.pressed_since = -math.inf
        self.go_until = -math.inf
        world = context.world
        self.contact_gap = world.herd.radius + world.robots.radius
        self.max_speed = float(world.robots.drive.max_speed)

    def reset(self, state: SimState) -> None:
        if state.n:
            self.trail = [(float(state.robots[0, 0]), float(state.robots[0, 1]))]

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        if state.n == 0:
            return
        self._extend_trail(state.robots[0])
        self.telemetry[2] = self._pressed(state, commands)
        self.telemetry[3] = 0.0 if self.telemetry[2] else self._keep_ahead(state, commands)
        spec, t = self.spec, state.t
        sliding = backing = 0
        if not (state.blocked.any() or (self.back_off_until > t).any()):
            self.telemetry[0] = self.telemetry[1] = 0.0
            return
        normals = self._obstacles(state)
        for i in range(state.n):
            if self.back_off_until[i] > t:
                commands[i] = self.away[i] * spec.back_off_speed
                backing += 1
                continue
            if state.blocked_seconds[i] < spec.after:
                continue
            norm = math.hypot(normals[i, 0], normals[i, 1])
            if norm == 0.0:
                continue
            n = normals[i] / norm
            if state.blocked_seconds[i] >= spec.back_off_after:
                self.away[i] = -n
                self.back_off_until[i] = t + spec.back_off_time
                commands[i] = -n * spec.back_off_speed
                backing += 1
                continue
            into = float(commands[i] @ n)
            if into > 0.0:
                commands[i] = self._slide(state, i, commands[i], n, into)
                sliding += 1
        self.telemetry[0] = sliding
        self.telemetry[1] = backing

    def _slide(self, state: SimState, i: int, u: np.ndarray, n: np.ndarray, into: float
               ) -> np.ndarray:
        """``u`` without its part into the obstacle; a command that met it nearly head-on
        keeps its speed along the obstacle, toward the leader (the leader's own toward the
        side its command leaned to), so it slides rather than stops."""
        along = u - into * n
        speed = math.hypot(u[0], u[1])
        if math.hypot(along[0], along[1]) >= 0.5 * speed:
            return along
        tangent = np.array([-n[1], n[0]])
        lean = state.robots[0] - state.robots[i] if i else along
        if float(tangent @ lean) < 0.0:
            tangent = -tangent
        return tangent * speed

    def _keep_ahead(self, state: SimState, commands: np.ndarray) -> float:
        """Raise the leader's speed along its method's way on to that of the cows behind it
        that walk that way faster and would reach it within ``keep_ahead`` seconds (module
        docs); returns by how much (m/s)."""
        horizon = self.spec.keep_ahead
        if horizon == 0.0 or state.m == 0 or self.method is None:
            return 0.0
        way = self.method.way_on(state)
        if way is None:
            return 0.0
        ex, ey = float(way[0]), float(way[1])
        speed = float(commands[0, 0]) * ex + float(commands[0, 1]) * ey
        leader = state.robots[0]
        top = fastest_after(state.cows, state.cow_velocities, float(leader[0]),
                            float(leader[1]), ex, ey, speed, self.contact_gap, horizon)
        if top == -math.inf:
            return 0.0
        raised = min(top, self.max_speed) - speed
        if raised <= 0.0:
            return 0.0
        commands[:, 0] += raised * ex      # the followers keep their places about it
        commands[:, 1] += raised * ey
        return raised

    def _extend_trail(self, leader: np.ndarray) -> None:
        x, y = float(leader[0]), float(leader[1])
        lx, ly = self.trail[-1]
        if math.hypot(x - lx, y - ly) >= _TRAIL_SPACING:
            self.trail.append((x, y))

    def _pressed(self, state: SimState, commands: np.ndarray) -> float:
        """The leader's answer to a pressed herd (module docs); 0 when the herd is not."""
        spec, t = self.spec, state.t
        if spec.pressed_cows == 0 or t < self.go_until or not len(self.fences) or (
                state.cows_on_fences < spec.pressed_cows):
            self.pressed_since = -math.inf
            return 0.0
        if self.pressed_since == -math.inf:
            self.pressed_since = t
        if t - self.pressed_since >= spec.max_wait:
            self.go_until = t + spec.max_wait
            self.pressed_since = -math.inf
            return 0.0
        leader, center = state.robots[0], state.herd_center
        if not self.fences.blocks(center, leader):
            ahead = leader + commands[0] * self.dt
            if not self.fences.blocks(center, ahead):
                return 0.0            # in sight, and staying so: the method goes on
            commands -= commands[0].copy()      # wait at the last point in sight
            return 2.0
        target = leader
        for x, y in reversed(self.trail):      # the latest point the herd can see
            point = np.array([x, y])
            if not self.fences.blocks(center, point):
                target = point
                break
        gap = target - leader
        dist = math.hypot(gap[0], gap[1])
        speed = min(self.spec.return_speed, dist / self.dt)
        new = gap / dist * speed if dist > 0.0 else np.zeros(2)
        commands += new - commands[0]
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
