"""Placing a herd: the same start as checking every placed cow, fast for large herds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.io.loading import load_world
from herdphys.model import kernels
from herdphys.model.placement import scatter_in_disc
from tests.conftest import WORLDS


def dart_throw_against_every_point(rng: np.random.Generator, count: int,
                                   center: tuple[float, float], radius: float, spacing: float,
                                   tries_per_point: int = 2000) -> np.ndarray:
    """The placement as first written: one dart at a time, checked against all placed cows."""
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
    assert placed == count
    return points


def both_placements(seed: int, count: int, center: tuple[float, float], radius: float,
                    spacing: float) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Old and new placement from the same seed, and the next number each stream gives."""
    old_rng, new_rng = np.random.default_rng(seed), np.random.default_rng(seed)
    old = dart_throw_against_every_point(old_rng, count, center, radius, spacing)
    new = scatter_in_disc(new_rng, count, center, radius, spacing)
    return old, new, float(old_rng.random()), float(new_rng.random())


@pytest.mark.parametrize("name", sorted(p.name for p in WORLDS.glob("*.yaml")))
def test_every_shipped_world_starts_from_the_same_bits_as_before(name):
    world = load_world(WORLDS / name)
    herd = world.herd
    if herd.start is None or herd.count is None:
        pytest.skip("cows given by position")
    spacing = 2.0 * herd.radius if herd.spacing is None else herd.spacing
    old, new, old_next, new_next = both_placements(
        world.seed, herd.count, herd.start.center, herd.start.radius, spacing)
    assert np.array_equal(old, new)
    assert old_next == new_next, "the herd noise must follow from the same place in the stream"


@pytest.mark.parametrize(("count", "radius", "spacing"), [
    (120, 12.0, 1.5),        # crowded: many darts thrown away
    (50, 400.0, 1.5),        # a few cows in a huge disc
    (40, 5.0, 0.0),          # no spacing at all
    (1, 0.0, 1.5),           # one cow at the centre
])
def test_the_grid_finds_every_neighbour_the_full_check_finds(count, radius, spacing):
    old, new, old_next, new_next = both_placements(7, count, (30.0, -20.0), radius, spacing)
    assert np.array_equal(old, new)
    assert old_next == new_next


def test_a_large_herd_is_placed_inside_its_disc_and_apart():
    kernels.compile_kernels()              # what a herd of thousands does (COMPILED_FROM)
    rng = np.random.default_rng(3)
    count, radius, spacing = 30_000, 250.0, 1.5
    points = scatter_in_disc(rng, count, (0.0, 0.0), radius, spacing)
    assert np.hypot(points[:, 0], points[:, 1]).max() <= radius
    # Nearest neighbours through a sort along x: pairs closer than the spacing would show.
    order = np.argsort(points[:, 0])
    xs, ys = points[order, 0], points[order, 1]
    closest = math.inf
    for shift in range(1, 40):
        dx = xs[shift:] - xs[:-shift]
        near = dx < spacing
        if not near.any():
            break
        d = np.hypot(dx[near], ys[shift:][near] - ys[:-shift][near])
        closest = min(closest, float(d.min()))
    assert closest >= spacing


def test_a_herd_that_does_not_fit_is_refused_not_placed():
    with pytest.raises(ValueError, match="placed only"):
        scatter_in_disc(np.random.default_rng(0), 30, (0.0, 0.0), 1.0, 1.5, tries_per_point=50)
