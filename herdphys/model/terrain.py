"""Terrain: regions of ground (mud, a slope) that slow the robots and, if asked, the cows.

A world's ``terrain`` entries are packed once, like the danger regions
(:class:`~herdphys.model.geometry.Regions`), so that one compiled call finds, for every robot, the
share of its top speed it may use where it stands (the smallest ``speed_factor`` of the regions
holding its centre, 1 outside), and, for every cow, how much the ground damps it.

The cows' model is a choice (the herd model has no terrain): mud damps a cow's velocity more,
``v' = a' v + F`` with ``a' = 1 - (1 - a) / s`` for the region's ``cow_speed_factor`` s, so a
steady pull (the herd following its robots) gives a drift speed ``F / (1 - a')``, s times the
speed it gives outside. It is applied as an extra force ``-(a - a') v`` on each cow inside,
so the mode's usual force scaling makes a step give exactly ``v' = a' v + F`` without contacts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from herdphys.model.geometry import Regions, region_contains
from herdphys.model.kernels import njit
from herdphys.schema.world import TerrainSpec, World


@njit(cache=True)
def speed_factors(kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray,
                  offsets: np.ndarray, factors: np.ndarray, xy: np.ndarray,
                  out: np.ndarray) -> None:
    """For each point of ``xy`` (N, 2), the smallest factor of the regions holding it (1
    outside every region) into ``out`` (N,)."""
    for i in range(xy.shape[0]):
        f = 1.0
        for k in range(kinds.shape[0]):
            if factors[k] < f and region_contains(kinds, circles, verts, offsets, k,
                                                  xy[i, 0], xy[i, 1]):
                f = factors[k]
        out[i] = f


@njit(cache=True)
def damp_cows(kinds: np.ndarray, circles: np.ndarray, verts: np.ndarray, offsets: np.ndarray,
              extra: np.ndarray, cows: np.ndarray, velocities: np.ndarray,
              force_per_dv: float, forces: np.ndarray) -> None:
    """Add ``-extra[k] * v * force_per_dv`` to the force of each cow inside region k (the
    largest ``extra`` where regions overlap): the terrain's damping (see the module's docs)."""
    for i in range(cows.shape[0]):
        e = 0.0
        for k in range(kinds.shape[0]):
            if extra[k] > e and region_contains(kinds, circles, verts, offsets, k,
                                                cows[i, 0], cows[i, 1]):
                e = extra[k]
        if e > 0.0:
            forces[i, 0] -= e * velocities[i, 0] * force_per_dv
            forces[i, 1] -= e * velocities[i, 1] * force_per_dv


@njit(cache=True)
def cap_speeds(commands: np.ndarray, factors: np.ndarray, max_speed: float,
               only_inside: bool, out: np.ndarray, limited: np.ndarray) -> None:
    """Holonomic robots on terrain: each command scaled down to ``factors[i] * max_speed``
    into ``out``, and whether it was (``only_inside``: robots off the terrain, factor 1, keep
    any speed, as the paper's ideal robots do)."""
    for i in range(commands.shape[0]):
        ux = commands[i, 0]
        uy = commands[i, 1]
        cap = factors[i] * max_speed
        speed = math.sqrt(ux * ux + uy * uy)
        limited[i] = speed > cap and not (only_inside and factors[i] >= 1.0)
        if limited[i]:
            ux *= cap / speed
            uy *= cap / speed
        out[i, 0] = ux
        out[i, 1] = uy


def _regions(entries: list[TerrainSpec]) -> Regions:
    return Regions.build([
        (t.name, (*t.circle.center, t.circle.radius) if t.circle is not None else None,
         t.polygon) for t in entries])


@dataclass(frozen=True)
class Terrain:
    """A world's terrain, packed: every region for the robots, and those that slow cows."""

    regions: Regions
    factors: np.ndarray
    """(k,) each region's ``speed_factor`` (robots)."""
    cow_regions: Regions
    cow_extra: np.ndarray
    """(j,) the extra velocity damping ``a - a'`` of each region that slows cows."""

    @classmethod
    def from_world(cls, world: World) -> Terrain:
        a = world.herd.model.damping
        slowing = [t for t in world.terrain if t.cow_speed_factor < 1.0]
        extra = [(1.0 - a) * (1.0 / t.cow_speed_factor - 1.0) for t in slowing]
        return cls(_regions(list(world.terrain)),
                   np.array([t.speed_factor for t in world.terrain], dtype=np.float64),
                   _regions(slowing), np.array(extra, dtype=np.float64))

    def __len__(self) -> int:
        return len(self.regions)

    @property
    def slows_cows(self) -> bool:
        return len(self.cow_regions) > 0

    def robot_factors(self, robots: np.ndarray, out: np.ndarray) -> None:
        """The share of its top speed each robot may use where it stands, into ``out``."""
        r = self.regions
        speed_factors(r.kinds, r.circles, r.verts, r.offsets, self.factors, robots, out)

    def factor_at(self, xy: np.ndarray) -> np.ndarray:
        """The robots' speed factor at each point of an (N, 2) array (for plots and tests)."""
        xy = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.ones(len(xy))
        self.robot_factors(xy, out)
        return out

    def damp_cows(self, cows: np.ndarray, velocities: np.ndarray, force_per_dv: float,
                  forces: np.ndarray) -> None:
        """Add the terrain's damping to the cows' forces (nothing if no region slows cows)."""
        if self.slows_cows:
            r = self.cow_regions
            damp_cows(r.kinds, r.circles, r.verts, r.offsets, self.cow_extra, cows,
                      velocities, force_per_dv, forces)
