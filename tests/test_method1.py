"""Method 1, the fixed-gain leader (section IV), its path tracking and the formations."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import load_world, parse_world
from herdphys.model.geometry import Path
from herdphys.run import run_world
from tests.conftest import PAPER_WORLD, minimal_world


def line_world(**controller: object) -> dict:
    return minimal_world(
        map={"width": 400, "height": 200},
        time={"dt": 1.0, "duration": 400},
        herd={"count": 10, "start": {"center": [50, 100], "radius": 6}},
        robots={"count": 3, "start": {"center": [60, 100], "radius": 2}},
        path={"waypoints": [[50, 100], [200, 100], [200, 190]], "bound": 20},
        controller={"method": "fixed_gain", **controller},
    )


def test_on_a_straight_stretch_the_leader_moves_at_k_over_distance_along_the_tangent():
    got = run_world(parse_world(line_world(k_L=2.0), "m1"), record=True).recorder.arrays()
    p_leader, u = got["robots"][:, 0], got["robot_velocities"][:, 0]
    center = got["herd_center"]
    # The velocity recorded at step k+1 is the command computed from the state at step k.
    separation = np.maximum(np.hypot(*(p_leader[:-1] - center[:-1]).T), 1.0)
    straight = p_leader[1:, 0] < 190
    np.testing.assert_allclose(np.hypot(*u[1:][straight].T), (2.0 / separation)[straight],
                               rtol=1e-9)
    np.testing.assert_allclose(u[1:][straight, 1], 0.0, atol=1e-9)   # T = (1, 0)
    assert (u[1:][straight, 0] > 0).all()


def test_the_leader_turns_the_corner_stays_on_the_path_and_stops_at_its_end():
    world = parse_world(line_world(k_L=20.0), "m1")
    world = world.model_copy(update={"time": world.time.model_copy(update={"duration": 3000})})
    got = run_world(world, record=True).recorder.arrays()
    leader = got["robots"][:, 0]
    path = Path.from_waypoints(world.path.waypoints, world.path.bound)
    assert path.distances(leader).max() < 1e-6          # on the path, also across the corner
    s = np.array([path.project(p)[1] for p in leader])
    assert (np.diff(s) >= -1e-9).all()                   # never backward
    np.testing.assert_allclose(leader[-1], [200, 190], atol=1e-9)
    np.testing.assert_allclose(got["robot_velocities"][-1, 0], 0.0, atol=1e-12)


def test_a_rigid_formation_keeps_the_followers_starting_offsets():
    got = run_world(parse_world(line_world(k_L=3.0), "m1"), record=True).recorder.arrays()
    robots = got["robots"]
    offsets = robots[:, 1:] - robots[:, :1]
    np.testing.assert_allclose(offsets, np.broadcast_to(offsets[0], offsets.shape), atol=1e-9)


def test_the_paper_formation_moves_followers_by_the_herd_force_toward_the_leader():
    raw = line_world(k_L=3.0)
    raw["robots"]["formation"] = "paper"
    got = run_world(parse_world(raw, "m1"), record=True).recorder.arrays()
    robots = got["robots"]
    t1, t2 = 0.0225, 0.0732
    for k in (0, 100, 300):
        for i in (1, 2):
            d = robots[k, 0] - robots[k, i]
            r = np.hypot(*d)
            expected = robots[k, i] + (t1 - t2 / r) * d / r          # p += f_i1 * dt
            np.testing.assert_allclose(robots[k + 1, i], expected, rtol=0, atol=1e-12)
    # Pulled at no more than theta1 = 0.0225 m/s, the follower that starts behind falls
    # further behind; the one that starts ahead is pushed along by the close-range repulsion.
    start_gap = np.hypot(*(robots[0, 0] - robots[0, 2]))
    assert np.hypot(*(robots[-1, 0] - robots[-1, 2])) > 10 * start_gap


def paper_run(k_L: float, seed: int) -> dict:
    return run_world(load_world(PAPER_WORLD, [f"controller.k_L={k_L}"], seed=seed)).metrics


def test_on_the_paper_map_a_low_gain_brings_the_herd_to_b_within_the_bounds():
    for seed in (0, 1):
        metrics = paper_run(2.0, seed)
        assert metrics["reached_goal"]
        assert metrics["fraction_outside_bounds"] == 0.0
        assert metrics["danger_entries"] == 0


def test_on_the_paper_map_the_deviation_and_the_lead_grow_with_the_gain():
    """Fig. 4: a higher gain scouts further ahead but lets the herd cut the corners."""
    gains = (1.0, 4.0, 10.0)
    seeds = (0, 1, 2)
    deviation = [np.mean([paper_run(k, s)["max_path_deviation"] for s in seeds]) for k in gains]
    lead = [np.mean([paper_run(k, s)["mean_lead_distance"] for s in seeds]) for k in gains]
    assert deviation[0] < deviation[1] < deviation[2]
    assert lead[0] < lead[1] < lead[2]
    assert deviation[2] > load_world(PAPER_WORLD).path.bound   # the high gain strays


@pytest.mark.parametrize("mode", ["false", "true"])
def test_method_1_runs_in_both_modes_from_the_same_world(mode):
    metrics = run_world(load_world(PAPER_WORLD, [f"physics.collisions={mode}",
                                                 "time.duration=500"])).metrics
    assert metrics["mode"] == ("contact" if mode == "true" else "paper")
    assert metrics["mean_lead_distance"] > 0 and metrics["mean_gain"] == 3.0
