"""Paper mode is the paper's difference equation, to the last bit.

The reference below is written from section II of the paper alone, with plain arrays: for every
cow, ``F_i = (1/m) sum_{j != i} f_ij + w_i`` over the other cows and the robots,
``p' = p + dt v``, ``v' = a v + F``. It shares nothing with herdphys but the random stream
(the seed's numpy generator, standard normals scaled by sqrt(noise_var), one (m, 2) draw per
step) and the robots' positions, which it reads from the simulated trajectory: the robots are an
input to the herd. With dt = 1 s, mass 1 and one substep the two must agree exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.io.loading import parse_world
from herdphys.run import run_world
from tests.conftest import minimal_world


def reference_herd(cows0: np.ndarray, robots: np.ndarray, steps: int, seed: int,
                   a: float, theta1: float, theta2: float, noise_var: float,
                   dt: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (steps + 1, m, 2) of the paper's model, robots given per step."""
    rng = np.random.default_rng(seed)
    sigma = math.sqrt(noise_var)
    m = len(cows0)
    p = cows0.astype(float).copy()
    v = np.zeros_like(p)
    ps, vs = [p.copy()], [v.copy()]
    for k in range(steps):
        total = np.zeros_like(p)
        agents = [*p, *robots[k]]
        for j, pj in enumerate(agents):
            diff = pj - p                                   # p_j - p_i for every cow i
            dist = np.sqrt(diff[:, 0] * diff[:, 0] + diff[:, 1] * diff[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                n_ij = diff / dist[:, None]
                f_ij = (theta1 - theta2 / dist)[:, None] * n_ij
            if j < m:
                f_ij[j] = 0.0                               # no force of a cow on itself
            total += f_ij
        w = sigma * rng.standard_normal((m, 2))
        force = total / m + w
        p = p + v * dt
        v = a * v + force
        ps.append(p.copy())
        vs.append(v.copy())
    return np.array(ps), np.array(vs)


def paper_world(controller: dict, steps: int, **changes: object) -> dict:
    cows = [[40.0 + 7.0 * (i % 6) + 0.3 * i, 60.0 + 6.0 * (i // 6)] for i in range(24)]
    world = minimal_world(
        map={"width": 400, "height": 200},
        time={"dt": 1.0, "duration": steps},
        herd={"positions": cows},
        robots={"positions": [[90, 80], [92, 82], [92, 78]], "formation": "rigid"},
        path={"waypoints": [[60, 80], [200, 80], [300, 150]], "bound": 30},
        controller=controller,
    )
    world.update(changes)
    return world


@pytest.mark.parametrize("controller", [
    {"method": "hold"},
    {"method": "fixed_gain", "k_L": 4.0},
], ids=["still robots", "method 1 leading"])
def test_pymunk_step_equals_the_papers_difference_equation_bit_for_bit(controller):
    steps = 400
    world = parse_world(paper_world(controller, steps), "exactness")
    result = run_world(world, record=True)
    got = result.recorder.arrays()
    model = world.herd.model

    want_p, want_v = reference_herd(
        np.array(world.herd.positions), got["robots"], steps, world.seed,
        model.damping, model.theta1, model.theta2, model.noise_var,
    )

    assert got["cows"].shape == want_p.shape
    differ = np.flatnonzero((got["cows"] != want_p).any(axis=(1, 2)))
    assert differ.size == 0, f"positions first differ at step {differ[0]}"
    assert np.array_equal(got["cow_velocities"], want_v)
    if controller["method"] == "fixed_gain":
        assert np.abs(np.diff(got["robots"][:, 0, 0])).max() > 0.01, "the leader must move"


def test_paper_robots_are_single_integrators_exactly():
    """p' = p + u * dt, with u the commanded velocity of that step (recorded after it)."""
    world = parse_world(paper_world({"method": "fixed_gain", "k_L": 4.0}, 200), "exactness")
    got = run_world(world, record=True).recorder.arrays()
    p, u = got["robots"], got["robot_velocities"]
    assert np.array_equal(p[1:], p[:-1] + u[1:] * world.time.dt)


def test_exactness_holds_for_a_time_step_and_mass_that_are_powers_of_two():
    steps = 150
    raw = paper_world({"method": "hold"}, steps)
    raw["time"] = {"dt": 0.5, "duration": steps * 0.5}
    raw["herd"]["mass"] = 4.0
    world = parse_world(raw, "exactness")
    got = run_world(world, record=True).recorder.arrays()
    model = world.herd.model
    # The paper's a is the damping per step of dt; pymunk receives a ** (1 / dt) per second.
    want_p, _ = reference_herd(np.array(world.herd.positions), got["robots"], steps, world.seed,
                               model.damping, model.theta1, model.theta2, model.noise_var,
                               dt=0.5)
    np.testing.assert_allclose(got["cows"], want_p, rtol=0, atol=1e-9)
