"""The yard worlds are what their names promise: a pen behind a gate at most 6 m wide with the
herd at least 50 m outside it, and a race at most 4 m wide and at least 40 m long into a pen;
each pen's inside is the goal, filled to nine tenths."""

from __future__ import annotations

import itertools
import math

import numpy as np

from herdphys.io.loading import load_world
from herdphys.model.goal import Goal
from herdphys.model.mapgeometry import MapGeometry
from herdphys.schema.world import World
from tests.conftest import WORLDS

STEP = 0.05
"""Metres between the points the fences are probed at."""


def fence_segments(world: World) -> np.ndarray:
    """(k, 4) every fence segment, x0 y0 x1 y1."""
    return np.array([[*a, *b] for f in world.fences for a, b in itertools.pairwise(f.points)])


def distance_to_fences(world: World, points: np.ndarray) -> np.ndarray:
    seg = fence_segments(world)
    a, d = seg[:, :2], seg[:, 2:] - seg[:, :2]
    rel = points[:, None, :] - a[None]
    t = np.clip((rel * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return np.linalg.norm(rel - t[..., None] * d, axis=-1).min(axis=1)


def openings(world: World, polygon: list[tuple[float, float]]) -> list[float]:
    """The lengths of the stretches of the polygon's outline that no fence covers."""
    corners = [*polygon, polygon[0]]
    points = np.concatenate([
        np.linspace(p, q, max(2, math.ceil(math.dist(p, q) / STEP)), endpoint=False)
        for p, q in itertools.pairwise(corners)])
    open_ = distance_to_fences(world, points) > 0.5 * world.fences[0].thickness + 1e-6
    runs, length = [], 0.0
    for k in range(len(points) + 1):      # the outline is closed: start where it is fenced
        if open_[k % len(points)] and k < len(points):
            length += STEP
        elif length:
            runs.append(length)
            length = 0.0
    if open_[0] and open_[-1] and len(runs) > 1:
        runs[0] += runs.pop()
    return runs


def width_across(world: World, point: np.ndarray, normal: np.ndarray, reach: float = 20.0
                 ) -> float:
    """The free width across ``point`` along ``normal``: fence to fence (inf if open)."""
    sides = []
    for sign in (1.0, -1.0):
        ray = point + sign * np.outer(np.arange(0.0, reach, STEP), normal)
        hit = np.flatnonzero(distance_to_fences(world, ray) <= 0.5 * world.fences[0].thickness)
        sides.append(hit[0] * STEP if len(hit) else math.inf)
    return sides[0] + sides[1]


def test_the_pen_is_behind_one_gate_at_most_6_m_wide_and_the_herd_50_m_outside():
    world = load_world(WORLDS / "yard-pen.yaml")
    goal = world.goal
    assert goal is not None and goal.polygon is not None and goal.until_cows == 0.9
    gates = openings(world, goal.polygon)
    assert len(gates) == 1 and 2.0 < gates[0] <= 6.0 + STEP
    start = world.herd.start
    assert start is not None
    pen = Goal.of(goal)
    disc = np.array(start.center) + start.radius * np.array(
        [[math.cos(a), math.sin(a)] for a in np.linspace(0, 2 * math.pi, 64)])
    assert not pen.contains(disc).any()
    corners = np.array(goal.polygon)
    assert np.linalg.norm(corners - start.center, axis=1).min() - start.radius >= 50.0


def test_the_race_is_at_most_4_m_wide_for_at_least_40_m_and_ends_in_the_pen():
    world = load_world(WORLDS / "yard-race.yaml")
    goal = world.goal
    assert goal is not None and goal.polygon is not None and goal.until_cows == 0.9
    path = MapGeometry.from_world(world).path
    assert path is not None
    narrow, end = 0.0, None
    for s in np.arange(0.0, path.length, 0.5):
        tangent = path.tangent_at(s)
        if width_across(world, path.point_at(s), np.array([-tangent[1], tangent[0]])) <= 4.0:
            narrow += 0.5
            end = path.point_at(s) + 2.0 * tangent
    assert narrow >= 40.0
    assert end is not None and Goal.of(goal).contains(end[None])[0]   # the race opens into it
    assert len(openings(world, goal.polygon)) == 1
