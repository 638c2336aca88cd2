"""``gentle``: robots never strike a cow hard; they slow down as they close on one.

A control-barrier filter on each robot's velocity command. For a cow at surface gap ``g`` in
direction ``d`` (unit, robot to cow), the robot's speed toward it, ``u . d``, may be at most
the speed from which it can still brake to ``touch_speed`` by the time it touches, decelerating
at ``braking`` and reacting one step late, and never less than ``touch_speed`` itself:

    allowed(g) = max(touch_speed, -b dt + sqrt((b dt)^2 + touch_speed^2 + 2 b g_eff))

with ``g_eff`` the gap less what the cow closes by walking toward the robot this step (and,
with ``receding``, plus what it opens walking away). A robot already moving toward the cow
faster than that (its drive lags its command, or the herd shoved it) is asked for as much
less again, so that its drive brakes the harder. A cow that already touches the robot and
walks at it (``press``) may be pushed back at up to its own speed toward the robot: that
contact has begun, so it is no strike, and a robot that yields to every cow pressing on it
goes wherever the crowd shoves it.

All the cows' bounds are half-planes of the command plane, and the command becomes the one
among them that loses least **progress along the command asked for** (the method's way to its
target), a sideways change costing ``sideways`` times as much (squared): a small quadratic
program over every cow at once, solved exactly in closed form (the allowed set is a convex
polygon about the origin; the answer is the asked command, or the nearest point of the
polygon's boundary in that measure), and no faster than asked. So a robot between two cows
goes on between them, and one with a cow ahead slides round it rather than stopping dead.
Taking the cows one after another instead (each bound applied to what the one before left)
turns the command sideways in a crowd (docs/collision-aware.md, "Crowds").

Why this design: what counts as a strike (``robot_cow_strikes``) is the robot's own speed at
the cow at contact, and the barrier bounds exactly that, with a braking curve the drive can
follow (``braking`` is half its acceleration by default, the rest a margin for the herd's
noise); everything away from cows is left untouched, so the method's behaviour away from the
herd is the method's own. The robot does not back away from a cow that walks into it: robots
lead a herd that is drawn to them. What the filter cannot bound is a shove: cows walking into
a robot push it onto others (``robot_cow_strikes_commanded`` counts the strikes it commanded).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import Strict

from herdphys.controllers.base import Context, Layer, register_layer
from herdphys.model.kernels import njit
from herdphys.model.state import SimState
from herdphys.schema.world import Damping, LayerSpec, NonNegative, Positive

_TOUCHING = 0.05
"""Surface gap (m) within which a cow counts as touching the robot (pymunk's contact slop and
a step's rounding)."""


class GentleSpec(LayerSpec):
    name: Literal["gentle"] = "gentle"
    touch_speed: NonNegative = 0.15
    """Closing speed (m/s) allowed at the moment of contact (half the default strike speed)."""
    braking: Positive | None = None
    """Deceleration (m/s^2) the approach is planned with; default half the drive's max_accel."""
    sideways: Damping = 0.25
    """What sideways change costs against lost progress along the command (the squares'
    weight; 1: the plain nearest allowed command, smaller: slide round cows sooner than slow)."""
    receding: Annotated[bool, Strict()] = False
    """Whether a cow walking away from the robot widens its gap by a step of its walk, as one
    walking toward it narrows it (the gap predicted at its velocity; else only narrowing)."""
    press: Annotated[bool, Strict()] = True
    """Whether a robot may push back on a cow that presses on it (touching and walking at it)
    at up to the cow's own speed toward it: a contact already begun is no strike, and a
    robot that yields to every cow pressing on it is shoved wherever the crowd goes."""
    applies_to: Literal["all", "followers"] = "all"
    """Which robots it limits: ``all``, or ``followers`` (every robot but the leader, whose
    command is left to the method). ``followers`` is a measurement of where the limit costs
    progress, not a way to keep the leader gentle: a leader it leaves alone strikes as a bare
    one does (docs/collision-aware.md, "Crowds")."""


@njit(cache=True)
def _clip(xs: np.ndarray, ys: np.ndarray, count: int, nx: float, ny: float, b: float,
          out_x: np.ndarray, out_y: np.ndarray) -> int:
    """The convex polygon (``xs``, ``ys``; ``count`` vertices) cut by ``n . v <= b``, into
    ``out_*``; returns its vertex count (Sutherland-Hodgman, one half-plane)."""
    k = 0
    for p in range(count):
        q = p + 1 if p + 1 < count else 0
        sp = nx * xs[p] + ny * ys[p] - b
        sq = nx * xs[q] + ny * ys[q] - b
        if sp <= 0.0:
            out_x[k] = xs[p]
            out_y[k] = ys[p]
            k += 1
        if (sp < 0.0 < sq) or (sq < 0.0 < sp):
            f = sp / (sp - sq)
            out_x[k] = xs[p] + f * (xs[q] - xs[p])
            out_y[k] = ys[p] + f * (ys[q] - ys[p])
            k += 1
    return k


@njit(cache=True)
def closest_allowed(normals: np.ndarray, bounds: np.ndarray, count: int, tx: float, ty: float,
                    buf: np.ndarray) -> tuple[float, float]:
    """The point of ``{v : normals[j] . v <= bounds[j], j < count}`` nearest ``(tx, ty)``.

    The set is a convex polygon that holds the origin (every bound >= 0); it is built by
    cutting a box that holds the answer (the answer is no farther from the target than the
    origin is) with each half-plane in turn, and the answer is the target itself or the
    nearest point of the polygon's boundary: exact, O(count^2) at worst for count
    constraints, no iteration. ``buf`` (4, count + 4) is scratch.
    """
    inside = True
    for j in range(count):
        if normals[j, 0] * tx + normals[j, 1] * ty > bounds[j]:
            inside = False
            break
    if inside:
        return tx, ty
    r = 2.0 * math.sqrt(tx * tx + ty * ty) + 1.0
    xs = buf[0]
    ys = buf[1]
    ox = buf[2]
    oy = buf[3]
    xs[0], ys[0], xs[1], ys[1] = -r, -r, r, -r
    xs[2], ys[2], xs[3], ys[3] = r, r, -r, r
    n = 4
    for j in range(count):
        n = _clip(xs, ys, n, normals[j, 0], normals[j, 1], bounds[j], ox, oy)
        xs, ox = ox, xs
        ys, oy = oy, ys
        if n == 0:
            return 0.0, 0.0
    best = math.inf
    bx = 0.0
    by = 0.0
    for p in range(n):
        q = p + 1 if p + 1 < n else 0
        ex = xs[q] - xs[p]
        ey = ys[q] - ys[p]
        e2 = ex * ex + ey * ey
        f = 0.0
        if e2 > 0.0:
            f = min(max(((tx - xs[p]) * ex + (ty - ys[p]) * ey) / e2, 0.0), 1.0)
        px = xs[p] + f * ex
        py = ys[p] + f * ey
        d2 = (px - tx) ** 2 + (py - ty) ** 2
        if d2 < best:
            best = d2
            bx = px
            by = py
    return bx, by


@njit(cache=True)
def limit_closing(robots: np.ndarray, velocities: np.ndarray, cows: np.ndarray,
                  cow_velocities: np.ndarray, contact_gap: float, touch_speed: float,
                  braking: float, dt: float, reach: float, sideways: float, touching: float,
                  press: float, recede: float, commands: np.ndarray, normals: np.ndarray,
                  bounds: np.ndarray, buf: np.ndarray, first: int) -> int:
    """Apply the barrier (module docs) to the command of every robot from ``first`` on, in
    place; returns how many commands it changed. ``press`` is 1 or 0 (the spec's switch),
    ``recede`` the most a receding cow's walk may widen its gap by per second (0 or -inf,
    negated); ``first`` is 0 (every robot) or 1 (the followers)."""
    changed = 0
    m = cows.shape[0]
    root = math.sqrt(sideways)
    bdt = braking * dt
    for i in range(first, robots.shape[0]):
        ux = commands[i, 0]
        uy = commands[i, 1]
        speed = math.sqrt(ux * ux + uy * uy)
        if speed == 0.0:
            continue
        ex = ux / speed       # the command's own direction: progress is measured along it
        ey = uy / speed
        rx = robots[i, 0]
        ry = robots[i, 1]
        k = 0
        for j in range(m):
            dx = cows[j, 0] - rx
            dy = cows[j, 1] - ry
            dist = math.sqrt(dx * dx + dy * dy)
            g = dist - contact_gap
            if g >= reach or dist == 0.0:
                continue
            dx /= dist
            dy /= dist
            cow_toward = -(cow_velocities[j, 0] * dx + cow_velocities[j, 1] * dy)
            g_eff = max(max(g, 0.0) - max(cow_toward, recede) * dt, 0.0)
            allowed = max(touch_speed, -bdt + math.sqrt(bdt * bdt + touch_speed * touch_speed
                                                        + 2.0 * braking * g_eff))
            if g <= touching:
                allowed = max(allowed, press * cow_toward)
            # Already faster toward it than allowed (the drive lags its command, or the herd
            # shoved it): ask for as much less, so the drive brakes the harder.
            moving = velocities[i, 0] * dx + velocities[i, 1] * dy
            if moving > allowed:
                allowed = max(2.0 * allowed - moving, 0.0)
            if allowed >= speed:
                continue      # no command of this speed can break it
            # In the frame (along the command, sideways scaled by sqrt(sideways)), where the
            # nearest point is the one that loses least progress and pays ``sideways`` for
            # each unit of sideways change squared.
            normals[k, 0] = dx * ex + dy * ey
            normals[k, 1] = (-dx * ey + dy * ex) / root
            bounds[k] = allowed
            k += 1
        if k == 0:
            continue
        va, vs = closest_allowed(normals, bounds, k, speed, 0.0, buf)
        if va == speed and vs == 0.0:
            continue
        side = vs / root
        nx = va * ex - side * ey
        ny = va * ey + side * ex
        norm = math.sqrt(nx * nx + ny * ny)
        if norm > speed:          # no faster than asked: a shorter vector keeps every bound
            nx *= speed / norm
            ny *= speed / norm
        commands[i, 0] = nx
        commands[i, 1] = ny
        changed += 1
    return changed


class Gentle(Layer):
    """See the module's docs. Telemetry ``limited``: how many robots it slowed this step."""

    telemetry_names = ("limited",)
    goes_last = "no layer after it can speed a robot toward a cow again"

    def __init__(self, spec: GentleSpec, context: Context) -> None:
        super().__init__(spec, context)
        world = context.world
        drive = world.robots.drive
        self.braking = float(spec.braking) if spec.braking is not None else 0.5 * drive.max_accel
        self.touch_speed = float(spec.touch_speed)
        self.contact_gap = world.herd.radius + world.robots.radius
        # Beyond this gap even a robot at full speed can brake in time: nothing to limit.
        fastest = drive.max_speed + 1.0
        self.reach = fastest * fastest / (2.0 * self.braking) + fastest * self.dt
        m = world.herd.size
        self._normals = np.zeros((m, 2))
        self._bounds = np.zeros(m)
        self._buf = np.zeros((4, m + 4))
        self._first = 0 if spec.applies_to == "all" else 1

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        spec = self.spec
        self.telemetry[0] = limit_closing(
            state.robots, state.robot_velocities, state.cows, state.cow_velocities,
            self.contact_gap, self.touch_speed, self.braking, self.dt, self.reach,
            float(spec.sideways), _TOUCHING, 1.0 if spec.press else 0.0,
            -math.inf if spec.receding else 0.0, commands, self._normals, self._bounds,
            self._buf, self._first)


register_layer(GentleSpec, Gentle)
