"""Paths (arc length, projection, tangent, bounds) and danger regions."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.model.geometry import Path, Regions


@pytest.fixture
def corner() -> Path:
    return Path.from_waypoints([[0, 0], [100, 0], [100, 50]], bound=10)


def test_arc_length_runs_along_the_polyline(corner):
    assert corner.length == 150
    np.testing.assert_allclose(corner.point_at(120), [100, 20])
    np.testing.assert_allclose(corner.point_at(-5), [0, 0])       # clamped
    np.testing.assert_allclose(corner.point_at(500), [100, 50])


def test_the_tangent_switches_at_the_corner(corner):
    np.testing.assert_allclose(corner.tangent_at(50), [1, 0])
    np.testing.assert_allclose(corner.tangent_at(100), [0, 1])     # a vertex belongs ahead
    np.testing.assert_allclose(corner.tangent_at(149), [0, 1])


def test_projection_gives_the_distance_and_the_arc_length_of_the_nearest_point(corner):
    distance, s = corner.project([40, 7])
    assert distance == pytest.approx(7) and s == pytest.approx(40)
    distance, s = corner.project([110, 10])
    assert distance == pytest.approx(10) and s == pytest.approx(110)
    # Outside the corner the nearest point is the vertex: the tube of the bounds is rounded.
    distance, s = corner.project([105, -5])
    assert distance == pytest.approx(np.hypot(5, 5)) and s == pytest.approx(100)


def test_regions_tell_inside_and_distance_for_circles_and_polygons():
    regions = Regions.build([
        ("pond", (0.0, 0.0, 10.0), None),
        ("yard", None, [[20, 0], [40, 0], [40, 20], [30, 5], [20, 20]]),   # not convex
    ])
    assert regions.contains(0, [3, 4]) and not regions.contains(0, [8, 8])
    assert regions.distance(0, [13, 0]) == pytest.approx(3)
    assert regions.distance(0, [1, 1]) == 0.0
    assert regions.contains(1, [25, 3]) and not regions.contains(1, [30, 15])  # in the notch
    assert regions.distance(1, [30, -4]) == pytest.approx(4)
