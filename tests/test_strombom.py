"""Strömbom et al. 2014's sheep (``herd.model.kind: strombom``): paper mode is the paper's
discrete update to the last bit, contact mode reaches its velocities through forces.

The reference below is written from the paper's section 2 alone, with plain arrays and brute
force neighbours: for every sheep near a feared robot, ``H' = h H + c C + rho_a R_a + rho_s
R_s + e eps`` (unit vectors), ``P' = P + delta H' / |H'|``; a grazing sheep moves with
probability p along ``h H + rho_a R_a + e eps``. It shares with herdphys only the random stream
(the seed's generator: the starting headings, then each step's noise angles and grazing
draws) and the robots' positions, read from the trajectory.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io import plugins
from herdphys.io.loading import parse_world
from herdphys.model.neighbours import nearest_centres, repulsion
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from tests.conftest import ROOT, minimal_world
from tools.studies.strombom_2026 import world as strombom_2026_trial
from tools.studies.strombom_trials import trial

plugins.load(str(ROOT / "tests" / "plugins" / "drive.py"))


def unit(v: np.ndarray) -> np.ndarray:
    norm = np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(norm > 0, v / norm, 0.0)


def reference_sheep(p0: np.ndarray, robots: np.ndarray, steps: int, seed: int, n: int,
                    given: np.ndarray | None = None, r_a=2.0, rho_a=2.0, c=1.05, h=0.5,
                    e=0.3, delta=1.0, r_s=65.0, rho_s=1.0, graze=0.05) -> np.ndarray:
    """Positions (steps + 1, m, 2) of the paper's sheep, one feared robot per step given.

    With ``given`` (positions per step), each step starts from ``given[k]``: the result is
    the paper's one-step update of every state of a trajectory (the model is chaotic, so two
    sums of the same terms in another order part after some tens of steps)."""
    rng = np.random.default_rng(seed)
    m = len(p0)
    p = p0.astype(float).copy()
    angles = rng.uniform(-math.pi, math.pi, m)
    heading = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    out = [p.copy()]
    for k in range(steps):
        if given is not None:
            p = given[k].copy()
        noise = rng.uniform(-math.pi, math.pi, m)
        draws = rng.random(m)
        eps = np.stack([np.cos(noise), np.sin(noise)], axis=1)
        new_p = p.copy()
        for i in range(m):
            diff = p[i] - p                                   # from every other sheep to i
            dist = np.hypot(diff[:, 0], diff[:, 1])
            close = (dist < r_a) & (dist > 0)
            r_away = unit((diff[close] / dist[close, None]).sum(axis=0))
            others = np.argsort(np.where(np.arange(m) == i, np.inf, dist), kind="stable")[:n]
            attract = unit(p[others].mean(axis=0) - p[i])
            away = p[i] - robots[k, 0]
            d_robot = math.hypot(*away)
            if d_robot < r_s:
                new = (h * heading[i] + rho_a * r_away + e * eps[i]) + c * attract \
                    + rho_s * unit(away)
            elif draws[i] < graze:
                new = h * heading[i] + rho_a * r_away + e * eps[i]
            else:
                continue
            heading[i] = unit(new)
            new_p[i] = p[i] + delta * heading[i]
        p = new_p
        out.append(p.copy())
    return np.array(out)


def sheep_world(steps: int, contact: bool = False, n: int | None = None, **herd: object
                ) -> dict:
    jitter = np.random.default_rng(7).uniform(-0.4, 0.4, (20, 2))   # no exact symmetries
    sheep = [[60.0 + 2.1 * (i % 5) + jitter[i, 0], 60.0 + 1.7 * (i // 5) + jitter[i, 1]]
             for i in range(20)]
    model: dict = {"kind": "strombom"}
    if n is not None:
        model["n"] = n
    return minimal_world(
        map={"width": 150, "height": 150},
        time={"dt": 1.0, "duration": steps},
        physics={"collisions": contact},
        herd={"positions": sheep, "model": model, **herd},
        robots={"positions": [[40.0, 40.0]]},
        controller={"method": "hold"},
    )


@pytest.mark.parametrize("n", [None, 6], ids=["global n = N - 1", "local n = 6"])
def test_paper_mode_moves_every_sheep_by_the_papers_discrete_update(n):
    steps = 60
    world = parse_world(sheep_world(steps, n=n), "strombom")
    got = run_world(world, record=True).recorder.arrays()
    start = np.array(world.herd.positions)
    robots, k = got["robots"], 19 if n is None else n
    assert np.abs(got["cows"][-1] - start).max() > 5.0, "the robot within r_s must scare them"
    # Every step of the run is the paper's update of the step before, to rounding ...
    one_step = reference_sheep(start, robots, steps, world.seed, k, given=got["cows"])
    np.testing.assert_allclose(got["cows"], one_step, rtol=0, atol=1e-12)
    # ... and the first steps are the paper's trajectory itself.
    whole = reference_sheep(start, robots, 10, world.seed, k)
    np.testing.assert_allclose(got["cows"][:11], whole, rtol=0, atol=1e-9)


def test_sheep_with_no_robot_near_graze_at_the_papers_rate():
    world = parse_world(sheep_world(200, robots_as={"threat": {"radius": 1.0}}), "graze")
    got = run_world(world, record=True).recorder.arrays()
    moves = (np.abs(np.diff(got["cows"], axis=0)) > 0).any(axis=2)   # (steps, m)
    assert moves.mean() == pytest.approx(0.05, abs=0.015)
    step = np.hypot(*np.diff(got["cows"], axis=0)[moves].T)
    np.testing.assert_allclose(step, 1.0, rtol=1e-12)


def test_contact_mode_reaches_the_papers_speed_through_forces():
    world = parse_world(sheep_world(40, contact=True), "contact")
    got = run_world(world, record=True).recorder.arrays()
    speed = np.hypot(*got["cow_velocities"][-1].T)
    fleeing = speed > 0.5
    assert fleeing.sum() >= 15
    assert np.median(speed[fleeing]) == pytest.approx(1.0, abs=0.1)


def test_the_n_nearest_centres_and_close_repulsion_match_brute_force():
    rng = np.random.default_rng(3)
    points = rng.uniform(0, 30, (200, 2))
    points[:40] *= 0.1                                        # a dense knot and a sparse rest
    for n in (1, 5, 37, 199):
        got = np.zeros((200, 2))
        nearest_centres(points, n, got)
        for i in range(0, 200, 17):
            d = np.hypot(*(points - points[i]).T)
            d[i] = np.inf
            want = points[np.argsort(d, kind="stable")[:n]].mean(axis=0)
            np.testing.assert_allclose(got[i], want, rtol=0, atol=1e-12)
    apart = np.zeros((200, 2))
    repulsion(points, 2.0, apart)
    for i in range(0, 200, 13):
        diff = points[i] - points
        d = np.hypot(*diff.T)
        close = (d < 2.0) & (d > 0)
        np.testing.assert_allclose(apart[i], unit((diff[close] / d[close, None]).sum(axis=0)),
                                   atol=1e-12)


def test_strombom_sheep_fear_robots_by_default_and_schwager_cows_take_them_as_members():
    strombom = parse_world(sheep_world(10), "s")
    schwager = parse_world(minimal_world(), "c")
    assert strombom.herd.perception == "threat"
    assert schwager.herd.perception == "member"
    assert strombom.herd.model.flight_zone() == (65.0, 1.0)


@pytest.mark.parametrize("delivered", ["stay", "leave"])
def test_a_delivered_sheep_leaves_the_herd_when_the_world_says_so(delivered):
    # Two sheep 1 m apart, the first inside the goal; a grazing step is only the repulsion
    # (h = e = 0, grazing always): a sheep the other still feels pushes it away.
    raw = minimal_world(
        time={"dt": 1.0, "duration": 3},
        herd={"positions": [[100.0, 100.0], [101.0, 100.0]],
              "model": {"kind": "strombom", "h": 0.0, "e": 0.0, "graze_probability": 1.0,
                        "delivered": delivered}},
        goal={"center": [99.0, 100.0], "radius": 1.5})
    got = run_world(parse_world(raw, "goal"), record=True).recorder.arrays()
    first, second = got["cows"][:, 0], got["cows"][:, 1]
    if delivered == "leave":
        np.testing.assert_array_equal(first, first[:1].repeat(len(first), axis=0))
        np.testing.assert_array_equal(second, second[:1].repeat(len(second), axis=0))
    else:
        assert first[-1, 0] < 100.0 and second[-1, 0] > 101.0    # they push each other apart


def test_delivered_sheep_leaving_needs_a_goal():
    raw = minimal_world(herd={"count": 5, "start": {"center": [100, 100], "radius": 5},
                              "model": {"kind": "strombom", "delivered": "leave"}})
    with pytest.raises(WorldError, match=r"herd\.model\.delivered: needs a goal"):
        parse_world(raw, "nogoal")


@pytest.mark.parametrize("order", ["simultaneous", "robots_first"])
def test_a_sheep_flees_the_robot_where_the_step_order_says_it_is(order):
    # Two sheep too far apart to feel each other, moved by the robot alone (h = c = e = 0);
    # the robot drives north past them at 3 m/s. Simultaneous: a sheep flees the robot where
    # the step starts; robots first (the 2026 code's order): where the step takes it.
    raw = minimal_world(
        time={"dt": 1.0, "duration": 5, "order": order},
        herd={"positions": [[100.0, 100.0], [100.0, 150.0]],
              "model": {"kind": "strombom", "h": 0.0, "c": 0.0, "e": 0.0}},
        robots={"positions": [[90.0, 100.0]]},
        controller={"method": "drive", "velocity": [0.0, 3.0]})
    sim = Simulation(parse_world(raw, "order"))
    sim.step()
    assert sim.state.robots[0] == pytest.approx((90.0, 103.0), abs=0.0)   # moved once
    seen = (90.0, 100.0) if order == "simultaneous" else (90.0, 103.0)
    away = np.subtract((100.0, 100.0), seen)
    expected = np.add((100.0, 100.0), away / np.linalg.norm(away))
    np.testing.assert_allclose(sim.state.cows[0], expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", [3007, 5007])
def test_the_2026_lead_only_trials_that_swapped_with_their_last_agent_now_deliver_it(seed):
    # The tool's trials 3 and 5 at p = 1: the robot walked onto the last agent's place while the
    # agent stepped to the robot's, for 5 000 steps, one agent's step apart (1 + 4e-15 > the
    # follow radius 1): the world's update order and the seek that stops short end it.
    world = strombom_2026_trial("lead", 1.0, 0.0, seed, False, 6000.0, "leave")
    assert world.time.order == "robots_first"
    outcome = trial(world, 2000.0)
    assert outcome.complete
