"""Strömbom et al. 2014's sheep, ``herd.model.kind: strombom``.

Strömbom, Mann, Wilson, Hailes, Morton, Sumpter and King, "Solving the shepherding problem:
heuristics for herding autonomous, interacting agents", J. R. Soc. Interface 11: 20140719
(2014), section 2 and table 1. Each step, a cow that has a feared robot within ``r_s`` takes
the heading

    H'_i = h H_i + c C_i + rho_a R^a_i + rho_s R^s_i + e eps_i

(every term a unit vector: ``H_i`` its last heading, ``C_i`` toward the centre of its ``n``
nearest herd-mates, ``R^a_i`` away from the herd-mates closer than ``r_a``, ``R^s_i`` away from
the robots, ``eps_i`` a random direction) and moves ``delta`` along it: ``P'_i = P_i + delta
H'_i / |H'_i|``. A cow with no robot near grazes: with probability ``graze_probability`` a step
it moves ``delta`` along ``h H_i + rho_a R^a_i + e eps_i`` (the same update without the robot
and the herd's pull), and otherwise stands. Robots that a cow takes as herd members
(``herd.robots_as: member``, a ``mixed`` herd's followers) pull it instead: ``R^s`` points to
them, with ``c`` replaced by ``follower_c`` (0: Strömbom, Hoitt and Cloud 2026's followers
follow the robot, not the herd). Several robots: the repulsions are summed, each weighted by how
deep the cow is in its zone (:func:`herdphys.model.perception.cow_zone`), then made a unit
vector: with one robot it is the paper's.

It is a :class:`~herdphys.model.herd_models.SteeringModel`: paper mode moves each cow exactly
by the paper's update; contact mode reaches the same velocities through forces on bodies that
collide (docs/herd-models.md). Per step: O(m log m) for the neighbours
(:mod:`herdphys.model.neighbours`) and O(m n_robots) for the robots.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np

from herdphys.model.goal import Goal
from herdphys.model.herd_models import HerdContext, SteeringModel
from herdphys.model.kernels import njit
from herdphys.model.neighbours import nearest_centres, repulsion
from herdphys.model.state import SimState
from herdphys.schema.world import (
    Count,
    Fraction,
    HerdModelSpec,
    NonNegative,
    Positive,
    World,
)


class StrombomSpec(HerdModelSpec):
    """Strömbom et al. 2014's sheep (table 1 gives every default; lengths in metres, one
    paper unit a metre, one paper step ``time.dt``)."""

    kind: Literal["strombom"] = "strombom"
    robots_as_default: ClassVar[Literal["member", "threat"]] = "threat"
    n: Count | None = None
    """How many nearest herd-mates attract a cow (the paper's n); default every other cow
    (n = N - 1, the paper's global case and the 2026 paper's NN = 45 of 46)."""
    r_a: Positive = 2.0
    """Herd-mates closer than this (m) repel a cow (the paper's agent-to-agent interaction
    distance r_a = 2)."""
    rho_a: NonNegative = 2.0
    """Weight of the repulsion from herd-mates (rho_a = 2)."""
    c: NonNegative = 1.05
    """Weight of the attraction to the centre of the n nearest (c = 1.05)."""
    h: NonNegative = 0.5
    """Weight of the last heading, the inertia (h = 0.5)."""
    e: NonNegative = 0.3
    """Weight of the angular noise, a random unit vector each step (e = 0.3)."""
    delta: Positive = 1.0
    """How far (m) a moving cow goes in a step (the paper's delta = 1)."""
    r_s: Positive = 65.0
    """A cow reacts to a robot closer than this (m): the paper's shepherd detection distance
    r_s = 65, the default flight zone of ``herd.robots_as: threat``."""
    rho_s: NonNegative = 1.0
    """Weight of the repulsion from (or, for followers, attraction to) robots (rho_s = 1),
    the default threat ``strength``."""
    graze_probability: Fraction = 0.05
    """The probability a grazing cow (no robot within r_s) moves in a step (p = 0.05)."""
    follower_c: NonNegative = 0.0
    """Weight of the herd's pull on a cow that follows a robot it takes as a member (the
    2026 paper's followers: 0)."""
    delivered: Literal["stay", "leave"] = "stay"
    """What a cow does once it has been inside the goal: ``stay`` in the herd (herdphys's
    default: every cow goes on moving and being felt), or ``leave`` it, as the 2026 code
    removes a delivered sheep: it stands where it is, and no other cow feels it (in contact
    mode its body still takes up room). Needs a ``goal``."""
    # damping (inherited): contact mode's forces work against it; paper mode sets each
    # velocity exactly, whatever it is.

    def flight_zone(self) -> tuple[float, float]:
        """The paper's shepherd: detected within ``r_s``, repelling with weight ``rho_s``."""
        return self.r_s, self.rho_s

    def delivered_cows_leave(self) -> bool:
        return self.delivered == "leave"

    def needs_goal(self) -> tuple[str, ...] | None:
        """``delivered: leave`` is leaving the herd in the goal: it needs the goal."""
        return ("delivered",) if self.delivered_cows_leave() else None


@njit(cache=True)
def steer(cows: np.ndarray, heading: np.ndarray, robots: np.ndarray, evader: np.ndarray,
          push: np.ndarray, depth: np.ndarray, centres: np.ndarray, apart: np.ndarray,
          noise: np.ndarray, graze: np.ndarray, params: np.ndarray, out: np.ndarray) -> None:
    """The paper's update of every cow: ``heading`` (m, 2, unit vectors) is updated in place
    and ``out`` gets each velocity (m/s). ``push``/``depth`` are the feared robots' flight
    zones (:func:`herdphys.model.perception.flight_zone`), ``centres`` the n nearest's centres,
    ``apart`` the unit repulsion from close herd-mates, ``noise`` the step's random angles and
    ``graze`` its uniform draws. ``params``: h, c, rho_a, rho_threat, e, speed, r_s, rho_s,
    graze_probability, follower_c."""
    h = params[0]
    c = params[1]
    rho_a = params[2]
    rho_threat = params[3]
    e = params[4]
    speed = params[5]
    r_s = params[6]
    rho_s = params[7]
    p = params[8]
    follower_c = params[9]
    for i in range(cows.shape[0]):
        x = cows[i, 0]
        y = cows[i, 1]
        ex = math.cos(noise[i])
        ey = math.sin(noise[i])
        hx = h * heading[i, 0] + rho_a * apart[i, 0] + e * ex
        hy = h * heading[i, 1] + rho_a * apart[i, 1] + e * ey
        react = False
        sx = 0.0
        sy = 0.0
        weight = 0.0
        pull = c
        if evader[i]:
            if depth[i] > 0.0:
                react = True
                sx = push[i, 0]
                sy = push[i, 1]
                weight = rho_threat
        else:
            for j in range(robots.shape[0]):
                dx = robots[j, 0] - x
                dy = robots[j, 1] - y
                d = math.sqrt(dx * dx + dy * dy)
                if d < r_s:
                    react = True
                    if d > 0.0:
                        w = 1.0 - d / r_s
                        sx += w * dx / d
                        sy += w * dy / d
            weight = rho_s
            pull = follower_c
        if react:
            cx = centres[i, 0] - x
            cy = centres[i, 1] - y
            norm = math.sqrt(cx * cx + cy * cy)
            if norm > 0.0:
                hx += pull * cx / norm
                hy += pull * cy / norm
            norm = math.sqrt(sx * sx + sy * sy)
            if norm > 0.0:
                hx += weight * sx / norm
                hy += weight * sy / norm
        elif graze[i] >= p:
            out[i, 0] = 0.0
            out[i, 1] = 0.0
            continue
        norm = math.sqrt(hx * hx + hy * hy)
        if norm == 0.0:
            out[i, 0] = 0.0
            out[i, 1] = 0.0
            continue
        hx /= norm
        hy /= norm
        heading[i, 0] = hx
        heading[i, 1] = hy
        out[i, 0] = speed * hx
        out[i, 1] = speed * hy


class Strombom(SteeringModel):
    """Strömbom's sheep with the run's noise and perception (see the module)."""

    def __init__(self, spec: StrombomSpec, context: HerdContext) -> None:
        super().__init__(spec, context)
        m = context.cows
        self.rng = context.rng
        angles = self.rng.uniform(-math.pi, math.pi, m)
        self.heading = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        """Each cow's last heading (unit vectors; the paper's H_i), drawn at random."""
        self.perception = context.roles
        radius = self.perception.radius
        self.n = m - 1 if spec.n is None else min(spec.n, m - 1)
        self.params = np.array([spec.h, spec.c, spec.rho_a, self.perception.strength, spec.e,
                                spec.delta / context.dt, spec.r_s, spec.rho_s,
                                spec.graze_probability, spec.follower_c])
        self.r_a = spec.r_a
        self.radius = radius
        self.centres = np.zeros((m, 2))
        self.apart = np.zeros((m, 2))
        goal = context.world.goal
        self.leave = Goal.of(goal) if goal is not None and spec.delivered_cows_leave() else None
        """The goal (disc or pen) that delivered cows leave the herd in, or None (they stay)."""
        self.delivered = np.zeros(m, dtype=bool)
        """Which cows have been inside the goal (with ``delivered: leave``)."""

    def velocities(self, state: SimState, out: np.ndarray) -> None:
        m = state.m
        noise = self.rng.uniform(-math.pi, math.pi, m)
        graze = self.rng.random(m)
        cows = state.cows
        perception = self.perception
        perception.measure(cows, state.robots, state.cow_velocities)
        if self.leave is not None and self._deliver(cows):
            self._neighbours_of_the_rest(cows)
        else:
            nearest_centres(cows, self.n, self.centres)
            repulsion(cows, self.r_a, self.apart)
        steer(cows, self.heading, state.robots, perception.evader, perception.push,
              perception.depth, self.centres, self.apart, noise, graze, self.params, out)
        if self.leave is not None:
            out[self.delivered] = 0.0

    def _deliver(self, cows: np.ndarray) -> bool:
        """Mark the cows inside the goal as delivered; whether any cow is."""
        assert self.leave is not None
        self.delivered |= self.leave.contains(cows)
        return bool(self.delivered.any())

    def _neighbours_of_the_rest(self, cows: np.ndarray) -> None:
        """The centres and repulsions among the cows not delivered: a delivered cow has left
        the herd (its own rows are left as they were; it stands)."""
        rest = np.flatnonzero(~self.delivered)
        if len(rest) == 0:
            return
        points = np.ascontiguousarray(cows[rest])
        centres = np.zeros((len(rest), 2))
        apart = np.zeros((len(rest), 2))
        nearest_centres(points, min(self.n, len(rest) - 1), centres)
        repulsion(points, self.r_a, apart)
        self.centres[rest] = centres
        self.apart[rest] = apart

    @classmethod
    def lone_cow_speed(cls, world: World) -> float:
        """A moving cow's one speed, ``delta / dt``."""
        spec = world.herd.model
        assert isinstance(spec, StrombomSpec)
        return float(spec.delta / world.time.dt)

    @classmethod
    def walking_speed(cls, world: World) -> float:
        """The same: the paper's sheep move at ``delta`` a step or stand."""
        return cls.lone_cow_speed(world)
