"""The map's edge as controllers see it: keeping robots on the map, and the field's edge band.

The map is the rectangle [0, width] x [0, height]. An open edge (``map.edge: open``) is a line
on the ground, so nothing but the controllers keeps a herd on the map; a fenced one holds in
contact mode only.

* :func:`keep_on_map`: the last word on every robot command of a controller that keeps its
  robots on the map (``Controller.keeps_robots_on_map``: the paper's three methods and
  ``hold``), so that none is sent beyond the edge. A command that would take a robot's centre
  across a side in one step is cut, on that axis only, to stop on the side (a robot already
  beyond is sent back toward it); a command that stays on the map is left as it is, to the
  bit. In contact mode the drive reaches its command with a bounded force, so a robot moving
  fast at the side may still overshoot it by a little, and cows or other robots may push it
  over (``robot_outside_map_seconds`` counts it); holding robots to a braking speed near the
  edge was tried, changed worlds/gate.yaml's bits, and did not help (seed 8020, Method 3).
* :class:`EdgeBand`: Method 3's edge term (:mod:`herdphys.model.fields`). Each side repels the
  herd centre within a band of width ``w = 2 c`` from it, with a force along the side's inward
  normal that grows linearly from 0 at ``w`` to the goal's pull at ``c`` (the balance: the
  herd's clearance, where the field holds the herd centre against a pull straight at the side)
  and on beyond it, finite on and past the edge, so a herd centre that has left the map is
  turned back. A side nearer the goal than ``w`` has its band narrowed to the goal's distance
  from it (and its balance to half that), so the goal is never inside a band and the field
  still leads into it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from herdphys.model.kernels import njit


def keep_on_map(positions: np.ndarray, commands: np.ndarray, width: float, height: float,
                dt: float) -> None:
    """Cut, in place, every command (n, 2) that would take its robot (positions (n, 2)) beyond
    the map in one step of ``dt``: on each axis, to what reaches the side."""
    _keep_on_map(positions, commands, float(width), float(height), float(dt))


@njit(cache=True)
def _keep_on_map(positions: np.ndarray, commands: np.ndarray, width: float, height: float,
                 dt: float) -> None:
    for i in range(commands.shape[0]):
        for axis in range(2):
            top = width if axis == 0 else height
            p = positions[i, axis]
            after = p + commands[i, axis] * dt
            if after < 0.0:
                commands[i, axis] = (0.0 - p) / dt
            elif after > top:
                commands[i, axis] = (top - p) / dt


SIDES = 4
"""Bottom (y = 0), right (x = width), top (y = height), left (x = 0)."""


@dataclass(frozen=True)
class EdgeBand:
    """The four sides' bands for Method 3's field (see the module's docs), packed for the
    compiled field: ``params = (width, height, w_0..w_3, c_0..c_3, pull_0..pull_3)``."""

    params: np.ndarray

    @classmethod
    def none(cls) -> EdgeBand:
        """No edge term (a field built by hand, or a map without room for a band)."""
        return cls(np.zeros(2 + 3 * SIDES))

    @classmethod
    def of(cls, width: float, height: float, goal: tuple[float, float], band: float,
           balance: float, pulls: tuple[float, float, float, float]) -> EdgeBand:
        """The bands of a ``width`` x ``height`` map with its goal, each ``band`` wide with its
        balance ``balance`` from the side (``pulls``: the goal's pull on each side's band)."""
        gx, gy = goal
        goal_gaps = (gy, width - gx, height - gy, gx)
        out = np.zeros(2 + 3 * SIDES)
        out[0], out[1] = width, height
        if not (math.isfinite(band) and math.isfinite(balance)) or band <= 0.0:
            return cls(out)
        for s in range(SIDES):
            w, c = band, min(balance, 0.5 * band)
            gap = max(goal_gaps[s], 0.0)
            if gap < w:
                w, c = gap, min(c, 0.5 * gap)
            out[2 + s], out[2 + SIDES + s], out[2 + 2 * SIDES + s] = w, c, pulls[s]
        return cls(out)


@njit(cache=True)
def edge_term(x: float, y: float, params: np.ndarray) -> tuple[float, float, float]:
    """(U, Fx, Fy) of the edge bands at (x, y): 0 outside every band."""
    width = params[0]
    height = params[1]
    u = 0.0
    fx = 0.0
    fy = 0.0
    for s in range(SIDES):
        w = params[2 + s]
        if w <= 0.0:
            continue
        c = params[2 + SIDES + s]
        pull = params[2 + 2 * SIDES + s]
        if s == 0:
            e, nx, ny = y, 0.0, 1.0
        elif s == 1:
            e, nx, ny = width - x, -1.0, 0.0
        elif s == 2:
            e, nx, ny = height - y, 0.0, -1.0
        else:
            e, nx, ny = x, 1.0, 0.0
        if e >= w:
            continue
        slope = pull / (w - c)
        depth = w - e
        u += 0.5 * slope * depth * depth
        fx += slope * depth * nx
        fy += slope * depth * ny
    return u, fx, fy
