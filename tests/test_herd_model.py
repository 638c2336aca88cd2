"""The Schwager herd model's properties, as the paper states them (section II.A)."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import parse_world
from herdphys.model.herd import (
    equilibrium_distance,
    herd_forces,
    pair_force_magnitude,
    stationary_speed_spread,
)
from herdphys.run import run_world
from tests.conftest import minimal_world

THETA1, THETA2 = 0.0225, 0.0732


def bare_forces(cows: np.ndarray, robots: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    cows = np.ascontiguousarray(cows, dtype=float)
    robots = np.zeros((0, 2)) if robots is None else np.ascontiguousarray(robots, dtype=float)
    out = np.zeros_like(cows)
    closest = herd_forces(cows, robots, THETA1, THETA2, np.zeros_like(cows), 0.0, 1.0, out)
    return out, closest


def test_two_cows_feel_no_force_at_theta2_over_theta1():
    r0 = equilibrium_distance(THETA1, THETA2)
    assert r0 == pytest.approx(3.2533, abs=1e-4)
    forces, _ = bare_forces([[0.0, 0.0], [r0, 0.0]])
    assert np.abs(forces).max() < 1e-15


def test_cows_repel_inside_and_attract_beyond_the_equilibrium_distance():
    near, _ = bare_forces([[0.0, 0.0], [2.0, 0.0]])
    far, _ = bare_forces([[0.0, 0.0], [10.0, 0.0]])
    assert near[0, 0] < 0 < near[1, 0]      # pushed apart
    assert far[0, 0] > 0 > far[1, 0]        # pulled together
    # Divided by m = 2: (theta1 - theta2 / r) / 2, as Fig. 1's curve over the herd size.
    assert far[0, 0] == pytest.approx((THETA1 - THETA2 / 10.0) / 2)
    assert pair_force_magnitude(np.array([10.0]), THETA1, THETA2)[0] == pytest.approx(
        THETA1 - THETA2 / 10.0)


def test_forces_obey_newtons_third_law_and_are_divided_by_the_number_of_cows():
    rng = np.random.default_rng(3)
    cows = rng.uniform(0, 50, size=(40, 2))
    forces, _ = bare_forces(cows)
    np.testing.assert_allclose(forces.sum(axis=0), 0.0, atol=1e-15)
    direct = np.zeros(2)
    for j in range(1, 40):
        d = cows[j] - cows[0]
        r = np.hypot(*d)
        direct += (THETA1 - THETA2 / r) * d / r
    np.testing.assert_allclose(forces[0], direct / 40, rtol=1e-12)


def test_robots_pull_cows_as_herd_members_but_feel_nothing_back():
    forces, _ = bare_forces([[0.0, 0.0]], robots=[[20.0, 0.0]])
    assert forces[0, 0] == pytest.approx(THETA1 - THETA2 / 20.0)   # m = 1 cow


def test_the_kernel_reports_the_closest_pair_of_cows():
    _, closest = bare_forces([[0.0, 0.0], [5.0, 0.0], [5.0, 1.5]], robots=[[5.0, 0.5]])
    assert closest == pytest.approx(1.5)


def test_an_isolated_cows_velocity_spread_is_sqrt_var_over_one_minus_a_squared():
    """v' = a v + w reaches a per-axis spread of sqrt(noise_var / (1 - a^2)) ~ 0.299 m/s.

    Interactions are switched off (theta1 = theta2 = 0) so each of the 100 cows is an isolated
    cow; 100 cows x 3000 steps give the spread to well under a percent.
    """
    world = parse_world(minimal_world(
        map={"width": 1000, "height": 1000},
        time={"dt": 1.0, "duration": 3000},
        herd={"count": 100, "start": {"center": [500, 500], "radius": 100},
              "model": {"theta1": 0.0, "theta2": 0.0}},
        output={"record_every": 5},
    ), "isolated")
    velocities = run_world(world, record=True).recorder.arrays()["cow_velocities"]
    settled = velocities[40:]                       # after 200 s, a^200 ~ 1e-6
    expected = stationary_speed_spread(0.9294, 0.0122)
    assert expected == pytest.approx(0.2993, abs=1e-4)
    for axis in (0, 1):
        assert settled[..., axis].std() == pytest.approx(expected, rel=0.03)
        assert abs(settled[..., axis].mean()) < 0.01


def test_the_herd_centre_approaches_still_robots_at_about_the_predicted_speed():
    """n theta1 / (m (1 - a)) ~ 0.053 m/s for 5 robots and 30 cows (DESIGN's sanity figure).

    The herd centre's own noise (about 0.05 m/s per axis) is as large as the drift, so the speed
    is averaged over 16 seeds; far from the robots (> 100 m) theta2 / r is negligible.
    """
    speeds = []
    for seed in range(16):
        world = parse_world(minimal_world(
            seed=seed,
            map={"width": 400, "height": 400},
            time={"dt": 1.0, "duration": 1500},
            herd={"count": 30, "start": {"center": [50, 200], "radius": 25}},
            robots={"count": 5, "start": {"center": [350, 200], "radius": 2}},
            output={"record_every": 10},
        ), "approach")
        got = run_world(world, record=True).recorder.arrays()
        separation = np.hypot(*(got["herd_center"] - np.array([350.0, 200.0])).T)
        late = got["t"] > 100
        speeds.append(-np.polyfit(got["t"][late], separation[late], 1)[0])
    assert np.mean(speeds) == pytest.approx(5 * THETA1 / (30 * (1 - 0.9294)), rel=0.1)
    assert np.all(np.isfinite(speeds))
