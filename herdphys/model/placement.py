"""Where cows and robots start.

Cows given by ``count`` are scattered uniformly in the start disc, no two closer than
``spacing`` (default twice the cow radius), so the same start serves both modes and contact
mode does not begin with overlapping bodies. This is the run's first use of its random
generator; the herd noise follows. Robots given by ``count`` are placed without randomness: the
leader at the disc's centre, the followers evenly on its circle.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model import kernels
from herdphys.model.kernels import njit
from herdphys.schema.errors import WorldError
from herdphys.schema.world import HerdSpec, RobotsSpec

COMPILED_FROM = 2000
"""Herd size from which placing it is worth numba's start-up (plain Python places about 20 000
darts a second)."""


def scatter_in_disc(rng: np.random.Generator, count: int, center: tuple[float, float],
                    radius: float, spacing: float, tries_per_point: int = 2000) -> np.ndarray:
    """``count`` uniform points in a disc, pairwise at least ``spacing`` apart (dart throwing).

    Each try draws ``u, w = rng.random(2)`` and puts a dart at radius ``radius * sqrt(u)`` and
    angle ``2 pi w``; a dart closer than ``spacing`` to one already placed is thrown away. A
    grid of cells no smaller than ``spacing`` means each dart is checked against its
    neighbours only, so a herd of ``m`` takes time about linear in ``m``, not ``m^2``: the
    points, and what is left of the random stream, are the same bits as checking every placed
    point. The darts are drawn in blocks; the stream is then rewound to just after the last
    dart used, as if they had been drawn one at a time.

    Raises ValueError when ``count * tries_per_point`` tries do not place them all.
    """
    points = np.empty((count, 2))
    if count == 0:
        return points
    if count >= COMPILED_FROM:
        kernels.compile_if_worth_it(1, count)
    cx, cy = float(center[0]), float(center[1])
    cells, cell = _grid_for(count, radius, spacing)
    head = np.full(cells * cells, -1, dtype=np.int64)
    chain = np.empty(count, dtype=np.int64)
    placed = 0
    budget = count * tries_per_point
    bits = rng.bit_generator
    while placed < count and budget > 0:
        block = min(budget, max(2 * (count - placed), 1024))
        before = bits.state
        darts = rng.random((block, 2))
        placed, used = _throw(darts, points, placed, cx, cy, radius, spacing * spacing,
                              cx - radius, cy - radius, cell, cells, head, chain)
        budget -= used
        if used < block:
            bits.state = before
            rng.random((used, 2))
    if placed < count:
        raise ValueError(f"placed only {placed} of {count}")
    return points


def _grid_for(count: int, radius: float, spacing: float) -> tuple[int, float]:
    """Cells per side and cell size for the disc's bounding square: no smaller than the
    spacing (so two points too close are in neighbouring cells) and no more cells than about
    four per point (so a sparse herd in a huge disc needs no huge grid)."""
    side = 2.0 * radius
    if spacing <= 0.0 or side <= 0.0:
        return 1, 0.0
    cells = int(side / (spacing * (1.0 + 1e-9)))
    cells = max(1, min(cells, math.isqrt(4 * count) + 1))
    return cells, side / cells


@njit(cache=True)
def _throw(darts: np.ndarray, points: np.ndarray, placed: int, cx: float, cy: float,
           radius: float, spacing2: float, x0: float, y0: float, cell: float, cells: int,
           head: np.ndarray, chain: np.ndarray) -> tuple[int, int]:
    """Throw darts until every point is placed or the darts run out: (placed, darts used)."""
    count = points.shape[0]
    inv_cell = 1.0 / cell if cell > 0.0 else 0.0
    used = 0
    for k in range(darts.shape[0]):
        if placed == count:
            break
        used += 1
        r = radius * math.sqrt(darts[k, 0])
        angle = 2.0 * math.pi * darts[k, 1]
        x = cx + r * math.cos(angle)
        y = cy + r * math.sin(angle)
        gx = min(cells - 1, max(0, int((x - x0) * inv_cell)))
        gy = min(cells - 1, max(0, int((y - y0) * inv_cell)))
        if placed and spacing2 > 0.0:
            crowded = False
            for ny in range(max(0, gy - 1), min(cells, gy + 2)):
                for nx in range(max(0, gx - 1), min(cells, gx + 2)):
                    j = head[ny * cells + nx]
                    while j >= 0:
                        dx = points[j, 0] - x
                        dy = points[j, 1] - y
                        if dx * dx + dy * dy < spacing2:
                            crowded = True
                            break
                        j = chain[j]
                    if crowded:
                        break
                if crowded:
                    break
            if crowded:
                continue
        points[placed, 0] = x
        points[placed, 1] = y
        slot = gy * cells + gx
        chain[placed] = head[slot]
        head[slot] = placed
        placed += 1
    return placed, used


def herd_start(spec: HerdSpec, rng: np.random.Generator, source: str) -> np.ndarray:
    if spec.positions is not None:
        return np.array(spec.positions, dtype=float).reshape(-1, 2)
    assert spec.start is not None and spec.count is not None
    spacing = 2.0 * spec.radius if spec.spacing is None else spec.spacing
    try:
        return scatter_in_disc(rng, spec.count, spec.start.center, spec.start.radius, spacing)
    except ValueError:
        raise WorldError(
            source, "herd.start.radius",
            f"cannot place {spec.count} cows at least {spacing:g} m apart in a disc of radius "
            f"{spec.start.radius:g} m; enlarge the disc or lower herd.spacing",
        ) from None


def robots_start(spec: RobotsSpec) -> np.ndarray:
    if spec.positions is not None:
        return np.array(spec.positions, dtype=float).reshape(-1, 2)
    count = int(spec.count or 0)
    if count == 0:
        return np.zeros((0, 2))
    assert spec.start is not None
    cx, cy = spec.start.center
    points = [(cx, cy)]
    for i in range(count - 1):
        angle = 2.0 * math.pi * i / (count - 1)
        points.append((cx + spec.start.radius * math.cos(angle),
                       cy + spec.start.radius * math.sin(angle)))
    return np.array(points, dtype=float)
