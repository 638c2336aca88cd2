"""How each cow perceives the robots: as herd members or as threats (``herd.robots_as``).

* ``member``: the paper's socially integrated robots; the herd model counts them among the
  herd (the Schwager sum runs over them).
* ``threat``: a robot is a danger with a flight zone (Grandin): a cow closer than the zone's
  ``radius`` is pushed away from it, harder the deeper inside, whatever the herd model; the
  robot is not a herd member.
* ``mixed``: each cow is a follower (robots are members to it) or an evader (they are threats),
  drawn from the world's seed (each cow a follower with probability ``followers``); each cow
  changes its role with probability ``switch_probability`` a step (Strömbom, Hoitt and Cloud
  2026: their followers and evaders, and their switching rate pi).

The roles are drawn from their own stream of the world's seed (:data:`ROLES_STREAM`), so the
herd's noise is the same numbers whatever the followers' share. One kernel, :func:`cow_zone`,
says how deep inside feared robots' zones a cow is and which way they push it: the herd models
push cows by it (:func:`flight_zone`) and the welfare metrics measure it
(:mod:`herdphys.engine.metrics`).

Cattle handling (Grandin's flight zone and point of balance; the keys of
:class:`~herdphys.schema.world.ThreatSpec`): each cow has a flight-zone radius of its own
(``radius_sd``, drawn from :data:`CATTLE_STREAM`), a push that may start above nothing at the
zone's edge (``edge_push``), and, with ``balance`` or ``blind_spot``, a heading of its own
(:func:`turn_headings`): a robot behind its shoulder line pushes it forward, one in front of it
back and away, and one in its blind spot is not seen. Without these keys every cow's radius is
``radius``, no cow has a heading, and the arithmetic is the one before they existed.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit
from herdphys.schema.world import BLIND_SPOT, RobotsAsSpec, World

ROLES_STREAM = 2
"""The roles' generator is the world seed's child stream 2 (1 is the controllers')."""
CATTLE_STREAM = 3
"""The cattle's generators: the world seed's child stream 3, its child 0 the radii, 1 the
first headings (so the roles and the herd's noise are the same numbers with and without)."""
TURN_RATE = 30.0
"""Degrees a second a cow's heading turns at most (a half turn in six seconds)."""
MOVING_SPEED = 0.5
"""m/s: a cow faster than this is moving, and its heading turns toward its motion; slower, it
stands, and turns toward the nearest robot it sees. Above the Schwager herd's noise speed
spread per axis (0.3 m/s; a cow exceeds 0.5 m/s by noise alone about a quarter of the time,
and then only for a few seconds), below a cow that flees (1.4 m/s at full push) and
Strömbom's moving sheep (1 m/s)."""
WATCH_RANGE = 2.0
"""A standing cow watches robots within this many of its radii: cattle turn to face a
handler outside their flight zone (Grandin)."""
NO_BLIND_SPOT = 2.0
"""The blind spot's cosine when a cow has none: no direction's is larger."""


@njit(cache=True)
def zone_depth(x: float, y: float, robots: np.ndarray, radius: float) -> tuple[float, float,
                                                                                  float]:
    """``(depth, px, py)`` of a point among robots it fears, every robot seen and pushing
    straight away: ``depth`` sums ``1 - d / radius`` over the robots closer than ``radius``
    (0: outside every zone; 1: at a robot's centre), and ``(px, py)`` sums the unit vectors away
    from those robots weighted the same way (a robot on the point pushes nowhere)."""
    depth = 0.0
    px = 0.0
    py = 0.0
    for j in range(robots.shape[0]):
        dx = x - robots[j, 0]
        dy = y - robots[j, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if d < radius:
            w = 1.0 - d / radius
            depth += w
            if d > 0.0:
                px += w * dx / d
                py += w * dy / d
    return depth, px, py


@njit(cache=True)
def cow_zone(x: float, y: float, hx: float, hy: float, robots: np.ndarray, radius: float,
             edge: float, balance: bool, blind_cos: float
             ) -> tuple[float, float, float, float, bool]:
    """``(depth, px, py, deepest, blind)`` of a cow at ``(x, y)`` heading ``(hx, hy)`` among
    robots it fears, with a zone of ``radius``.

    A robot closer than ``radius`` is *in the blind spot* when the direction from the cow to it
    is within the blind spot's half-angle of straight behind (``blind_cos`` its cosine; >= 2:
    none) and is then not seen. For the seen ones ``depth`` sums ``1 - d / radius`` (as
    :func:`zone_depth`), ``deepest`` is the largest of them, and ``(px, py)`` sums each one's
    push times ``edge + (1 - edge) (1 - d / radius)``: straight away from it, or with
    ``balance`` forward along the heading when it is behind the shoulder line (the line through
    the cow's centre across its heading) and back and away (the unit vector of the backward
    heading plus the unit vector away) when in front. ``blind`` says a robot is in the blind
    spot inside the zone."""
    depth = 0.0
    deepest = 0.0
    blind = False
    px = 0.0
    py = 0.0
    for j in range(robots.shape[0]):
        dx = x - robots[j, 0]
        dy = y - robots[j, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if d < radius:
            if d > 0.0 and -(dx * hx + dy * hy) < -blind_cos * d:
                blind = True   # the robot is behind: (robot - cow) . heading < -cos d
                continue
            w = 1.0 - d / radius
            depth += w
            if w > deepest:
                deepest = w
            if d > 0.0:
                push = w
                if edge > 0.0:
                    push = edge + (1.0 - edge) * w
                if not balance:
                    px += push * dx / d
                    py += push * dy / d
                elif dx * hx + dy * hy > 0.0:          # behind the shoulder: forward
                    px += push * hx
                    py += push * hy
                else:                                  # in front: back and away
                    bx = dx / d - hx
                    by = dy / d - hy
                    norm = math.sqrt(bx * bx + by * by)
                    if norm > 0.0:
                        px += push * bx / norm
                        py += push * by / norm
    return depth, px, py, deepest, blind


@njit(cache=True)
def flight_zone(cows: np.ndarray, robots: np.ndarray, evader: np.ndarray, radii: np.ndarray,
                heading: np.ndarray, edge: float, balance: bool, blind_cos: float,
                push: np.ndarray, depth: np.ndarray) -> None:
    """For every cow that fears the robots (``evader``), its :func:`cow_zone` depth into
    ``depth`` (m,) and its push into ``push`` (m, 2), with its own radius ``radii[i]`` and
    heading ``heading[i]``; zeros for the others."""
    for i in range(cows.shape[0]):
        if evader[i]:
            d, px, py, _, _ = cow_zone(cows[i, 0], cows[i, 1], heading[i, 0], heading[i, 1],
                                       robots, radii[i], edge, balance, blind_cos)
        else:
            d, px, py = 0.0, 0.0, 0.0
        depth[i] = d
        push[i, 0] = px
        push[i, 1] = py


@njit(cache=True)
def turn_headings(cows: np.ndarray, velocities: np.ndarray, robots: np.ndarray,
                  heading: np.ndarray, radii: np.ndarray, blind_cos: float, moving: float,
                  max_turn: float, watch: float) -> None:
    """Turn every cow's ``heading`` (m, 2, unit vectors) by at most ``max_turn`` radians toward
    its motion if it is faster than ``moving`` (m/s), else toward the nearest robot it sees
    within ``watch`` of its radii (a standing cow with none in sight keeps its heading)."""
    moving2 = moving * moving
    for i in range(cows.shape[0]):
        hx = heading[i, 0]
        hy = heading[i, 1]
        tx = velocities[i, 0]
        ty = velocities[i, 1]
        if tx * tx + ty * ty <= moving2:
            reach = watch * radii[i]
            best = reach * reach
            tx = 0.0
            ty = 0.0
            for j in range(robots.shape[0]):
                rx = robots[j, 0] - cows[i, 0]
                ry = robots[j, 1] - cows[i, 1]
                d2 = rx * rx + ry * ry
                if d2 < best and d2 > 0.0:
                    if rx * hx + ry * hy < -blind_cos * math.sqrt(d2):
                        continue   # in the blind spot: not seen
                    best = d2
                    tx = rx
                    ty = ry
            if tx == 0.0 and ty == 0.0:
                continue
        turn = math.atan2(hx * ty - hy * tx, hx * tx + hy * ty)
        if abs(turn) <= max_turn:
            norm = math.sqrt(tx * tx + ty * ty)
            heading[i, 0] = tx / norm
            heading[i, 1] = ty / norm
        else:
            a = max_turn if turn > 0.0 else -max_turn
            c = math.cos(a)
            s = math.sin(a)
            heading[i, 0] = c * hx - s * hy
            heading[i, 1] = s * hx + c * hy


def lognormal_radii(rng: np.random.Generator, m: int, mean: float, sd: float) -> np.ndarray:
    """``m`` radii, lognormal with this mean and standard deviation (none negative)."""
    if sd <= 0.0:
        return np.full(m, mean)
    sigma2 = math.log1p((sd / mean) ** 2)
    return mean * np.exp(math.sqrt(sigma2) * rng.standard_normal(m) - 0.5 * sigma2)


def zone_of(world: World) -> tuple[float, float]:
    """The feared robots' flight zone ``(radius, strength)`` of ``world``'s herd: the
    ``robots_as`` mapping's where it gives them, else the herd model's own."""
    radius, strength = world.herd.model.flight_zone()
    spec = world.herd.perception
    if isinstance(spec, RobotsAsSpec):
        zone = spec.zone
        radius = zone.radius if zone.radius is not None else radius
        strength = zone.strength if zone.strength is not None else strength
    return float(radius), float(strength)


def mean_flight_radius(world: World) -> float | None:
    """The herd's mean flight-zone radius (m), what a controller may know of its cattle (never
    each cow's own); None when every robot is a member to every cow (no zone)."""
    if world.herd.perception == "member":
        return None
    return zone_of(world)[0]


class Perception:
    """The run's roles of the cows and the feared robots' flight zones (see the module).

    ``evader`` (m,) says which cows fear the robots now; ``members`` says no cow ever does
    (``member``: the herd models keep their paper's path); ``radius`` (the herd's mean) and
    ``strength`` are the flight zone, in the herd model's units
    (:class:`~herdphys.schema.world.ThreatSpec`); ``radii`` (m,) each cow's own radius;
    ``heading`` (m, 2) each cow's heading when it keeps one (``has_heading``).
    """

    def __init__(self, world: World) -> None:
        herd = world.herd
        m = herd.size
        spec = herd.perception
        radius, strength = zone_of(world)
        self.switch_probability = 0.0
        self.followers = 1.0
        radius_sd = 0.0
        self.edge = 0.0
        self.balance = False
        blind: float | None = None
        if isinstance(spec, RobotsAsSpec):
            zone = spec.zone
            radius_sd = zone.radius_sd or 0.0
            self.edge = float(zone.edge_push or 0.0)
            self.balance = bool(zone.balance)
            blind = zone.blind_spot if zone.blind_spot is not None else (
                BLIND_SPOT if self.balance else None)
        self.radius = float(radius)
        self.strength = float(strength)
        self.radius_sd = float(radius_sd)
        self.has_heading = blind is not None or self.balance
        """Whether each cow keeps a heading (``balance`` or a ``blind_spot``)."""
        self.blind_cos = (NO_BLIND_SPOT if not blind
                          else math.cos(math.radians(0.5 * float(blind))))
        """The cosine of the blind spot's half-angle (:data:`NO_BLIND_SPOT`: none)."""
        self.rng = np.random.default_rng(np.random.SeedSequence(
            world.seed, spawn_key=(ROLES_STREAM,)))
        if isinstance(spec, RobotsAsSpec) and spec.mixed is not None:
            self.followers = spec.mixed.followers
            self.switch_probability = spec.mixed.switch_probability
            self.evader = self.rng.random(m) >= self.followers
        else:
            threat = spec == "threat" or isinstance(spec, RobotsAsSpec)
            self.evader = np.full(m, threat)
            self.followers = 0.0 if threat else 1.0
        self.members = spec == "member"
        """No cow ever fears a robot (``robots_as: member``)."""
        self.switches = self.switch_probability > 0.0
        self.push = np.zeros((m, 2))
        self.depth = np.zeros(m)
        self.radii = lognormal_radii(np.random.default_rng(np.random.SeedSequence(
            world.seed, spawn_key=(CATTLE_STREAM, 0))), m, self.radius, self.radius_sd)
        self.heading = np.zeros((m, 2))
        if self.has_heading:
            angles = np.random.default_rng(np.random.SeedSequence(
                world.seed, spawn_key=(CATTLE_STREAM, 1))).uniform(-math.pi, math.pi, m)
            self.heading[:, 0] = np.cos(angles)
            self.heading[:, 1] = np.sin(angles)
        self.max_turn = math.radians(TURN_RATE) * world.time.dt

    def measure(self, cows: np.ndarray, robots: np.ndarray,
                velocities: np.ndarray | None = None) -> None:
        """Each cow's flight-zone depth and push (``depth``, ``push``) for these positions;
        with ``velocities`` (the cows' at the step's start), first the step's turn of the
        headings, when the cows keep them."""
        if self.has_heading and velocities is not None:
            turn_headings(cows, velocities, robots, self.heading, self.radii, self.blind_cos,
                          MOVING_SPEED, self.max_turn, WATCH_RANGE)
        flight_zone(cows, robots, self.evader, self.radii, self.heading, self.edge,
                    self.balance, self.blind_cos, self.push, self.depth)

    def switch(self) -> None:
        """The step's role changes: each cow flips with ``switch_probability``."""
        if self.switches:
            self.evader ^= self.rng.random(self.evader.shape[0]) < self.switch_probability
