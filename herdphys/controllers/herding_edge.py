"""The map's edge for a shepherd that drives from behind (``collect_drive``, ``lead_herd``).

Strömbom's rules are made for an open plane: the robot pushes the herd away from itself, so
a robot that comes at the herd from the inside of the map, or stands there, pushes it over
an open edge, and a collecting point behind a stray by the edge lies beyond it. Three rules,
on by default for ``collect_drive`` (``controller.edge``), keep the herd and the robot on the
map. They act only where the herd centre is within a band along a side, so a herd that
never comes near the edge is herded to the bit as the paper's rules herd it.

* **The band** is Method 3's (:class:`herdphys.model.mapedge.EdgeBand`), with the shepherd's
  own lengths: ``2 f(N)`` wide (``f(N)``, the spread limit, is the radius of a herd the
  robot has collected), its push growing linearly from 0 at the band's inner side to the
  target's unit pull at ``f(N)`` from the side, where a collected herd's cows reach the side;
  a side nearer the goal than the band is narrowed so the goal is never inside one.
* **The push the robot aims at** is the target's unit pull plus the band's push: the
  driving points lie behind the herd opposite that, so a herd by a side is driven off it (the
  robot takes its place between the herd and the side), and at ``f(N)`` from a side a herd
  driven straight at it is held.
* **No push toward a side the herd is near.** A robot whose push on the herd (from itself
  through the herd centre) runs against the band's push goes round the herd instead of at
  it: toward the tangent point of a circle about the centre (along the circle once on it),
  as wide as the herd's flight zone where the cows fear the robot (a dog's outrun: inside
  it every step pushes the herd), and at least ``f(N)`` plus the stop distance (outside
  the collected herd and its stop rules); where the circle crosses the edge the robot runs
  along the edge, between the herd and the side, pushing the herd in. It goes the shorter
  way round to its aim, at its full speed (it does not stand there, as a robot pushing the
  herd out would), until its push no longer runs toward the side. ``lead_herd`` (with
  ``edge: true``) exempts a robot collecting a stray within the driving offset of it: in a
  mixed herd that is a cow that walked out to it, which it stands for and leads.
* **The robot stays on the map**: every aim is moved onto the map (a robot's radius inside it
  in contact mode), and the simulation cuts any command that would still cross a side
  (``Controller.keeps_robots_on_map``).
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.mapedge import EdgeBand, edge_term
from herdphys.model.perception import mean_flight_radius
from herdphys.schema.world import World

UNIT_PULLS = (1.0, 1.0, 1.0, 1.0)
"""The target's pull on the herd is a unit vector; the band balances it at ``f(N)``."""


class HerdingEdge:
    """The band and the rules of the module's docs for one world's map and goal."""

    def __init__(self, world: World, goal: tuple[float, float]) -> None:
        self.width = float(world.map.width)
        self.height = float(world.map.height)
        self.goal = goal
        self.inset = float(world.robots.radius) if world.has_contacts else 0.0
        self.flight = mean_flight_radius(world) or 0.0
        """The herd's flight-zone radius (m), 0 where no cow fears the robots."""
        self._bands: dict[float, EdgeBand] = {}

    def band(self, spread_limit: float) -> np.ndarray:
        """The packed band for a herd whose spread limit is ``spread_limit``."""
        found = self._bands.get(spread_limit)
        if found is None:
            found = self._bands[spread_limit] = EdgeBand.of(
                self.width, self.height, self.goal, 2.0 * spread_limit, spread_limit,
                UNIT_PULLS)
        return found.params

    def round_radius(self, spread_limit: float, stop_distance: float) -> float:
        """How far from the herd centre (m) a robot goes round it."""
        return max(spread_limit + stop_distance, self.flight)

    def push(self, x: float, y: float, spread_limit: float) -> tuple[float, float]:
        """The band's push on a herd centred at (x, y): (0, 0) away from every side."""
        _, fx, fy = edge_term(x, y, self.band(spread_limit))
        return float(fx), float(fy)

    def onto_map(self, x: float, y: float) -> tuple[float, float]:
        """The point (x, y) moved onto the map (``inset`` inside it)."""
        lo = self.inset
        return (min(max(x, lo), self.width - lo), min(max(y, lo), self.height - lo))

    @staticmethod
    def round_heading(robot: tuple[float, float], center: tuple[float, float],
                      aim: tuple[float, float], push: tuple[float, float],
                      radius: float) -> tuple[float, float] | None:
        """The heading that takes a robot round the herd (centred at ``center``, with the band's
        ``push`` on it) toward ``aim``, on the circle of ``radius``; None when the robot's own
        push on the herd does not run against the band's (it may go straight)."""
        rx, ry = robot
        gx, gy = center
        ux, uy = gx - rx, gy - ry
        d = math.hypot(ux, uy)
        if d == 0.0 or ux * push[0] + uy * push[1] >= 0.0:
            return None
        ux, uy = ux / d, uy / d
        # The shorter way round to the aim: counter-clockwise (s = 1) when the aim lies less
        # than half a turn counter-clockwise of the robot, seen from the centre.
        cross = (rx - gx) * (aim[1] - gy) - (ry - gy) * (aim[0] - gx)
        s = 1.0 if cross >= 0.0 else -1.0
        beta = math.asin(radius / d) if d > radius else 0.5 * math.pi
        # Toward the centre turned by beta, clockwise for a counter-clockwise way round: the
        # tangent from the robot to the circle, or the circle's own direction on or inside it.
        c, sn = math.cos(beta), math.sin(-s * beta)
        return (ux * c - uy * sn, ux * sn + uy * c)
