"""Method 3 on maps nobody tuned: field constants from the map and the herd, the geodesic pull,
and the leader that explores away from danger."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.io.loading import load_world, parse_world
from herdphys.io.maps import MapOptions, random_map
from herdphys.io.world_warnings import world_warnings
from herdphys.model.fields import Field, regulated_distance
from herdphys.model.spread import expected_herd_radius, herd_clearance, herd_walking_speed
from herdphys.run import run_world
from tests.conftest import WORLDS


def generated(seed: int, cows: int = 10, **controller: object):
    raw = dict(random_map(MapOptions(seed=seed, cows=cows, method="potential_field")).raw)
    raw["controller"] = {"method": "potential_field", **controller}
    return parse_world(raw, f"random-{seed}.yaml")


def two_regions_across_the_way(attraction: str, cows: int = 10) -> dict:
    """Two regions side by side across the straight line to the goal, too close together for
    the herd to pass between: the conical pull leads into the hollow in front of them."""
    return {
        "name": "hollow", "seed": 3,
        "map": {"width": 600, "height": 400},
        "time": {"dt": 1.0, "duration": 30000},
        "physics": {"collisions": False},
        "herd": {"count": cows, "start": {"center": [60, 200], "radius": 10}},
        "robots": {"count": 5, "start": {"center": [90, 200], "radius": 3}},
        "danger": [{"name": "N", "circle": {"center": [300, 235], "radius": 20}},
                   {"name": "S", "circle": {"center": [300, 165], "radius": 20}}],
        "goal": {"center": [540, 200], "radius": 20},
        "controller": {"method": "potential_field", "attraction": attraction},
        "output": {"record_every": 10},
    }


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_on_generated_maps_the_defaults_bring_a_small_herd_to_the_goal_with_no_cow_in_danger(
        seed):
    world = generated(seed)
    assert list(world_warnings(world, "map.yaml")) == []
    metrics = run_world(world, record=False).metrics
    assert metrics["reached_goal"], metrics["end_reason"]
    assert metrics["danger_entries"] == 0


def test_each_region_balances_the_goals_pull_a_clearance_outside_its_edge():
    world = generated(4, cows=30)
    field = Field.from_world(world)
    clearance = herd_clearance(world)
    assert clearance == pytest.approx(1.5 * expected_herd_radius(world))
    np.testing.assert_allclose(field.balance_distances() - field.sizes, clearance, rtol=1e-6)
    reach = regulated_distance(world, 3.0)
    assert reach == pytest.approx(3.0 / herd_walking_speed(world))
    np.testing.assert_allclose(field.influence, field.sizes + clearance + reach)


def test_a_regions_own_influence_and_constant_are_kept():
    world = generated(4, cows=30)
    raw_world = world.model_copy(update={"danger": [
        world.danger[0].model_copy(update={"influence": 150.0, "k_obst": 2.0e6}),
        *world.danger[1:]]})
    field = Field.from_world(raw_world)
    assert (field.influence[0], field.k_obst[0]) == (150.0, 2.0e6)


def test_the_paper_worlds_keep_their_own_field_and_need_no_warning():
    for name in ("paper-potential-field.yaml", "paper-potential-field-west.yaml"):
        world = load_world(WORLDS / name)
        field = Field.from_world(world)
        np.testing.assert_allclose(field.k_obst, 3e6)
        np.testing.assert_allclose(field.influence, [90, 90, 92, 95])
        assert field.attraction == "conical"
        assert list(world_warnings(world, name)) == []


def test_a_field_that_lets_the_herd_centre_near_a_region_is_warned_about():
    world = load_world(WORLDS / "paper-potential-field.yaml", ["danger[2].influence=40"])
    (warning,) = list(world_warnings(world, "w.yaml"))
    assert "danger[2] (D3)" in warning and "expected radius 29 m" in warning


def test_where_the_goal_is_in_view_the_geodesic_pull_is_the_conical_one():
    cone = Field.from_world(parse_world(two_regions_across_the_way("conical"), "w"))
    around = Field.from_world(parse_world(two_regions_across_the_way("geodesic"), "w"))
    seen = [[450.0, 200.0], [300.0, 380.0], [100.0, 390.0]]
    np.testing.assert_allclose(around.force(seen), cone.force(seen), atol=1e-12)
    behind = [[200.0, 200.0]]          # the regions stand between this point and the goal
    assert around.potential(behind)[0] > cone.potential(behind)[0] + 1.0


def test_the_conical_pull_holds_the_herd_in_the_hollow_the_geodesic_pull_leads_it_round():
    stuck = run_world(parse_world(two_regions_across_the_way("conical"), "w"),
                      record=False).metrics
    round_ = run_world(parse_world(two_regions_across_the_way("geodesic"), "w"),
                       record=False).metrics
    assert not stuck["reached_goal"]
    assert round_["reached_goal"] and round_["danger_entries"] == 0


def l_fence_world(mode: str) -> dict:
    """An L-shaped fence between the herd's start and the goal: the way goes round its end."""
    return {
        "name": "l-fence", "seed": 3,
        "map": {"width": 600, "height": 400},
        "time": {"dt": 1.0, "duration": 100},
        "physics": {"collisions": mode == "contact"},
        "herd": {"count": 10, "start": {"center": [100, 200], "radius": 10}},
        "robots": {"count": 5, "start": {"center": [130, 200], "radius": 3}},
        "fences": [{"polyline": [[300, 20], [300, 300], [200, 300]]}],
        "goal": {"center": [500, 200], "radius": 20},
        "controller": {"method": "potential_field"},
    }


def test_the_geodesic_distance_goes_round_a_fence_that_holds():
    world = parse_world(l_fence_world("contact"), "w")
    around = Field.from_world(world).geodesic
    assert around is not None and len(around.fences) == 2
    clearance = herd_clearance(world)
    assert around.clearance == pytest.approx(clearance)
    # from behind the fence: up to its corner, along the top arm and down past its end
    p, goal = (250.0, 200.0), (500.0, 200.0)
    walk = (math.dist(p, (200.0 - clearance, 300.0 + clearance))
            + 100.0 + 2 * clearance + math.dist((300.0 + clearance, 300.0 + clearance), goal))
    assert around.distance(*p) > math.dist(p, goal) + 100.0
    assert around.distance(*p) == pytest.approx(walk, rel=0.1)
    assert around.distance(*p) <= walk * 1.001        # no longer than one walkable way
    # where the goal is in plain view (clear of the fence by its clearance): |p - g|
    for seen in ((450.0, 200.0), (400.0, 50.0), (520.0, 380.0)):
        assert around.distance(*seen) == pytest.approx(math.dist(seen, goal), abs=1e-9)
    # the pull points away from the goal, up round the fence
    (fx, fy), = Field.from_world(world).direction([p])
    assert fy > 0.5 and fx < 0.5


def test_in_paper_mode_the_geodesic_distance_ignores_fences():
    world = parse_world(l_fence_world("paper"), "w")
    around = Field.from_world(world).geodesic
    assert around is not None and len(around.fences) == 0 and len(around.verts) == 0
    p = (250.0, 200.0)
    assert around.distance(*p) == pytest.approx(250.0, abs=1e-9)


def explore_world(explore: dict | None, regions: bool) -> dict:
    world = {
        "name": "explore", "seed": 5,
        "map": {"width": 1000, "height": 400},
        "time": {"dt": 1.0, "duration": 6000},
        "physics": {"collisions": False},
        "herd": {"count": 10, "start": {"center": [50, 200], "radius": 10}},
        "robots": {"count": 5, "start": {"center": [80, 200], "radius": 3}},
        "danger": [{"name": "D", "circle": {"center": [500, 262], "radius": 25}}]
        if regions else [],
        "goal": {"center": [950, 200], "radius": 20},
        "controller": {"method": "potential_field", "explore": explore},
        "output": {"record_every": 10},
    }
    return world


def test_far_from_danger_the_exploring_leader_ranges_out_to_alpha_over_the_herds_speed():
    plain = run_world(parse_world(explore_world(None, False), "w")).metrics
    explore = run_world(parse_world(explore_world({"alpha": 9.0}, False), "w")).metrics
    assert plain["mean_separation"] < 80.0
    assert explore["mean_gain"] == pytest.approx(9.0)
    assert explore["mean_separation"] > 2.0 * plain["mean_separation"]


def test_inside_a_regions_field_the_exploring_leader_is_plain_method_3():
    world = parse_world(explore_world({}, True), "w")
    result = run_world(world, record=True)
    rows = result.recorder.arrays()
    field = Field.from_world(world)
    centre = np.asarray(rows["herd_center"])
    # the gain of a row was set from the centre one step earlier: keep 1 m off the edge
    gap = np.hypot(*(centre - field.centers[0]).T) - field.influence[0]
    inside, outside = gap < -1.0, gap > 1.0
    assert inside.any() and outside.any()
    gain = np.asarray(rows["gain"])
    np.testing.assert_allclose(gain[inside], world.controller.k_L)
    assert gain[outside].max() == pytest.approx(10.0)


def test_explore_refuses_an_alpha_below_k_l():
    from herdphys.schema.errors import WorldError

    with pytest.raises(WorldError, match="explore"):
        parse_world(explore_world({"alpha": 2.0}, False), "w.yaml")


def test_the_default_constants_follow_the_herd_not_the_map_they_were_measured_on():
    small, large = generated(6, cows=10), generated(6, cows=100)
    assert herd_clearance(large) > herd_clearance(small)
    assert math.isfinite(regulated_distance(small, 3.0))
