"""Method 2's herd prediction: s_min of the predicted herd ray and the self-consistent gain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.model.prediction import adaptive_gain, approach_speed, predicted_velocity, s_min

STRAIGHT = np.array([[0.0, 0.0], [100.0, 0.0]])
ELL = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])


@pytest.mark.parametrize(("start", "velocity", "horizon", "expected"), [
    # Inside the tube, drifting away from the path: 7 m from it at the end, 10 - 7 = 3.
    ((10, 2), (0.1, 0.05), 100, 3.0),
    # Crossing the path: farthest at the ends, 5 m either side.
    ((10, 5), (0.0, -0.1), 100, 5.0),
    # Running along the path: a full d from both bounds.
    ((10, 0), (0.1, 0.0), 100, 10.0),
    # No motion: the margin of the start.
    ((30, -4), (0.0, 0.0), 100, 6.0),
    # Past the path's end the tube is round: (105, 5) is hypot(5, 5) from the end point.
    ((95, 0), (0.1, 0.05), 100, 10.0 - math.hypot(5, 5)),
], ids=["drifting out", "crossing", "along", "still", "past the end"])
def test_s_min_of_a_ray_by_a_straight_path_is_d_minus_its_farthest_distance(start, velocity,
                                                                             horizon, expected):
    assert s_min(STRAIGHT, 10.0, start, velocity, horizon) == pytest.approx(expected, abs=1e-3)


@pytest.mark.parametrize(("start", "velocity"), [
    ((10, 2), (0.0, 0.1)),      # leaves through b+ at t = 80 s
    ((10, 12), (0.1, 0.0)),     # starts outside the bounds
    ((10, -2), (0.0, -0.2)),    # leaves through b-
], ids=["leaves", "starts outside", "leaves below"])
def test_s_min_is_zero_when_the_predicted_herd_leaves_the_bounds(start, velocity):
    assert s_min(STRAIGHT, 10.0, start, velocity, 100.0) == 0.0


def test_s_min_finds_the_ray_farthest_from_the_path_between_its_ends():
    """Cutting a corner: both ends lie on the path, the middle (80, 20) is 20 m from it."""
    assert s_min(ELL, 30.0, (60, 0), (0.4, 0.4), 100.0) == pytest.approx(10.0, abs=1e-3)


def test_the_horizon_bounds_the_ray():
    assert s_min(STRAIGHT, 10.0, (10, 2), (0.1, 0.05), 20.0) == pytest.approx(7.0, abs=1e-3)


def test_the_herd_is_predicted_to_head_for_the_leader_at_v_n_plus_the_leaders_velocity():
    vx, vy = predicted_velocity(np.array([40.0, 40.0]), np.array([0.1, 0.0]),
                                np.array([10.0, 0.0]), 0.05)
    assert (vx, vy) == pytest.approx((0.1 + 0.05 * 0.6, 0.05 * 0.8))
    assert approach_speed(0.0102, -0.0013, 5) == pytest.approx(0.0497)


def margin(points, bound, herd, leader, v_n, tangent, horizon, gain):
    """s_min when the leader moves at gain / |p_L - p_f| along the tangent."""
    herd, leader = np.asarray(herd, float), np.asarray(leader, float)
    vx, vy = predicted_velocity(leader, gain / np.hypot(*(leader - herd)) * np.asarray(tangent),
                                herd, v_n)
    return s_min(points, bound, herd, (vx, vy), horizon)


def test_the_gain_is_the_fixed_point_of_alpha_s_min_over_d():
    """The gain sets the leader's speed, which enters the prediction that sets the gain."""
    points, bound, alpha, horizon, v_n = ELL, 30.0, 10.0, 1000.0, 0.05
    herd, leader, tangent = (80.0, 10.0), (100.0, 40.0), (0.0, 1.0)
    k, s = adaptive_gain(points, bound, alpha, horizon, v_n, np.array(leader), np.array(herd),
                         *tangent, 1.0, 1e-4)
    assert 0.0 < k < alpha
    assert s == pytest.approx(margin(points, bound, herd, leader, v_n, tangent, horizon, k))
    # The bisection keeps alpha s(k) / d >= k at k and < at k + tolerance: a root between.
    assert alpha * s / bound >= k
    above = k + 1e-4
    assert alpha * margin(points, bound, herd, leader, v_n, tangent, horizon, above) / bound \
        < above


def test_the_gain_is_alpha_when_the_predicted_herd_runs_down_the_middle():
    k, s = adaptive_gain(STRAIGHT, 10.0, 8.0, 200.0, 0.05, np.array([40.0, 0.0]),
                         np.array([10.0, 0.0]), 1.0, 0.0, 1.0, 1e-4)
    assert (k, s) == (8.0, 10.0)


def test_the_gain_is_zero_when_even_a_stopped_leader_would_lead_the_herd_out():
    """The herd outside the bounds: s_min is 0 whatever the leader does, so it stops."""
    k, s = adaptive_gain(STRAIGHT, 10.0, 8.0, 200.0, 0.05, np.array([40.0, 0.0]),
                         np.array([10.0, 15.0]), 1.0, 0.0, 1.0, 1e-4)
    assert (k, s) == (0.0, 0.0)


def test_the_gain_falls_when_the_leader_rounds_a_corner_ahead_of_the_herd():
    common = dict(points=ELL, bound=30.0, alpha=10.0, horizon=1000.0, v_n=0.05)

    def gain(herd, leader, tangent):
        return adaptive_gain(common["points"], common["bound"], common["alpha"],
                             common["horizon"], common["v_n"], np.array(leader),
                             np.array(herd), *tangent, 1.0, 1e-4)[0]

    before = gain((20.0, 0.0), (80.0, 0.0), (1.0, 0.0))
    after = gain((60.0, 0.0), (100.0, 40.0), (0.0, 1.0))
    assert after < 0.5 * before
