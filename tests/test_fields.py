"""Method 3's potential field against hand-computed values, and its options."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.io.loading import load_world
from herdphys.model.fields import Field, grid, regulated_distance
from herdphys.model.spread import herd_clearance
from tests.conftest import WORLDS


def one_region(**options: object) -> Field:
    """Goal at the origin; one region centred at (10, 0) with influence r = 5 and k = 100."""
    return Field(goal=(0.0, 0.0), centers=[[10.0, 0.0]], influence=[5.0], k_obst=[100.0],
                 **options)


def test_inside_the_influence_radius_repulsion_and_conical_attraction_add_up():
    # At (13, 0): d = 3, 1/d - 1/r = 2/15.
    u, f = one_region().evaluate([[13.0, 0.0]])
    assert u[0] == pytest.approx(13.0 + 0.5 * 100 * (2 / 15) ** 2)
    #   F_rep = k (1/d - 1/r) (p - c) / d^3 = 100 * 2/15 * (3, 0) / 27;  F_att = -(1, 0)
    np.testing.assert_allclose(f[0], [100 * (2 / 15) * 3 / 27 - 1.0, 0.0])


def test_beyond_the_influence_radius_the_cutoff_leaves_only_the_goal():
    u, f = one_region().evaluate([[3.0, 4.0]])          # 8.06 m from the region's centre
    assert u[0] == pytest.approx(5.0)
    np.testing.assert_allclose(f[0], [-0.6, -0.8])


def test_as_written_the_region_attracts_beyond_its_radius():
    d = math.hypot(7.0, 4.0)
    gap = 1 / d - 1 / 5
    u, f = one_region(repulsion="as_written").evaluate([[3.0, 4.0]])
    assert u[0] == pytest.approx(5.0 + 0.5 * 100 * gap ** 2)
    rep = 100 * gap * np.array([-7.0, 4.0]) / d ** 3
    np.testing.assert_allclose(f[0], np.array([-0.6, -0.8]) + rep)
    assert rep @ np.array([7.0, -4.0]) > 0          # points toward the region's centre


def test_the_quadratic_goal_field_is_the_gradient_the_paper_writes():
    field = Field(goal=(0.0, 0.0), centers=np.zeros((0, 2)), influence=[], k_obst=[],
                  k_goal=2.0, attraction="quadratic")
    u, f = field.evaluate([[3.0, 4.0]])
    assert u[0] == pytest.approx(25.0)
    np.testing.assert_allclose(f[0], [-6.0, -8.0])


@pytest.mark.parametrize("attraction", ["conical", "quadratic"])
@pytest.mark.parametrize("repulsion", ["cutoff", "as_written"])
def test_the_force_is_minus_the_gradient_of_the_potential(attraction, repulsion):
    field = Field(goal=(50.0, 40.0), centers=[[10.0, 0.0], [30.0, 25.0]], influence=[9.0, 12.0],
                  k_obst=[300.0, 800.0], attraction=attraction, repulsion=repulsion)
    points = np.array([[14.0, 3.0], [20.0, 20.0], [35.0, 31.0], [0.0, 10.0], [45.0, 12.0]])
    h = 1e-5
    dx, dy = np.array([h, 0.0]), np.array([0.0, h])
    numeric = np.stack([
        (field.potential(points + dx) - field.potential(points - dx)) / (2 * h),
        (field.potential(points + dy) - field.potential(points - dy)) / (2 * h),
    ], axis=-1)
    np.testing.assert_allclose(field.force(points), -numeric, rtol=1e-5, atol=1e-7)


def test_with_the_cutoff_the_repulsion_fades_to_zero_at_the_influence_radius():
    field = one_region()
    just_inside = field.evaluate([[15.0 - 1e-9, 0.0]])
    assert just_inside[0][0] == pytest.approx(15.0 - 1e-9, abs=1e-12)   # U_att only
    np.testing.assert_allclose(just_inside[1][0], [-1.0, 0.0], atol=1e-6)


def test_the_direction_is_the_unit_force_and_zero_at_the_goal():
    field = one_region()
    n = field.direction([[13.0, 0.0], [0.0, 0.0], [-4.0, 3.0]])
    np.testing.assert_allclose(n, [[1.0, 0.0], [0.0, 0.0], [0.8, -0.6]], atol=1e-12)
    assert field.force_at(13.0, 0.0) == pytest.approx(tuple(field.force([[13.0, 0.0]])[0]))


def test_a_grid_is_laid_out_rows_by_y():
    field = one_region()
    g = grid(field, (1.0, 21.0, -10.0, 10.0), nx=5, ny=3)
    assert g.potential.shape == (3, 5) and g.force.shape == (3, 5, 2)
    assert g.potential[2, 1] == pytest.approx(field.potential([[g.x[1], g.y[2]]])[0])
    np.testing.assert_allclose(np.linalg.norm(g.direction, axis=-1), 1.0)


def test_a_world_gives_each_region_its_influence_and_constant():
    world = load_world(WORLDS / "paper-potential-field.yaml",
                       ["danger[0].k_obst=5.0", "danger[1].influence=null"])
    field = Field.from_world(world)
    assert field.names == ("D1", "D2", "D3", "D4")
    # D2's influence defaults to its radius + the herd's clearance + the leader's distance
    reach = 30.0 + herd_clearance(world) + regulated_distance(world, 3.0)
    np.testing.assert_allclose(field.influence, [90, reach, 92, 95])
    np.testing.assert_allclose(field.k_obst, [5.0, 3e6, 3e6, 3e6])
    assert field.goal == (550.0, 340.0)
    assert (field.attraction, field.repulsion) == ("conical", "cutoff")


def test_a_world_with_another_controller_gets_the_default_field():
    world = load_world(WORLDS / "paper-fixed-gain.yaml")
    field = Field.from_world(world)
    extra = herd_clearance(world) + regulated_distance(world, 3.0)
    np.testing.assert_allclose(field.influence, np.array([30, 30, 32, 35]) + extra)
    assert field.k_goal == 1.0 and field.attraction == "geodesic"


def test_a_polygon_region_repels_from_its_vertex_centroid():
    world = load_world(WORLDS / "paper-potential-field.yaml",
                       ["danger[0]={name: P, polygon: [[0, 0], [20, 0], [20, 10], [0, 10]]}"])
    field = Field.from_world(world)
    np.testing.assert_allclose(field.centers[0], [10.0, 5.0])
    assert field.sizes[0] == pytest.approx(math.hypot(10, 5))


def test_bad_options_and_shapes_are_refused():
    with pytest.raises(ValueError, match="attraction"):
        one_region(attraction="cone")
    with pytest.raises(ValueError, match="one entry per region"):
        Field(goal=(0, 0), centers=[[1, 1]], influence=[2.0], k_obst=[1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        one_region().potential([1.0, 2.0, 3.0])
