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

from herdphys.errors import WorldError
from herdphys.world import HerdSpec, RobotsSpec


def scatter_in_disc(rng: np.random.Generator, count: int, center: tuple[float, float],
                    radius: float, spacing: float, tries_per_point: int = 2000) -> np.ndarray:
    """``count`` uniform points in a disc, pairwise at least ``spacing`` apart (dart throwing).

    Raises ValueError when the disc is too crowded to place them.
    """
    points = np.empty((count, 2))
    placed = 0
    spacing2 = spacing * spacing
    for _ in range(count * tries_per_point):
        if placed == count:
            break
        u, w = rng.random(2)
        r = radius * math.sqrt(u)
        angle = 2.0 * math.pi * w
        x = center[0] + r * math.cos(angle)
        y = center[1] + r * math.sin(angle)
        if placed and spacing2 > 0.0:
            d2 = (points[:placed, 0] - x) ** 2 + (points[:placed, 1] - y) ** 2
            if d2.min() < spacing2:
                continue
        points[placed] = (x, y)
        placed += 1
    if placed < count:
        raise ValueError(f"placed only {placed} of {count}")
    return points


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
