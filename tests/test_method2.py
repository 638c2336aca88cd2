"""Method 2, the adaptive-gain leader (section V), on the paper's map."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import load_world
from herdphys.model.geometry import Path
from herdphys.run import run_world
from tests.conftest import PAPER_WORLD, WORLDS, run_cli

ADAPTIVE = WORLDS / "paper-adaptive-gain.yaml"
ALPHA = 10.0
SEEDS = (0, 1, 2)


def metrics(path, overrides=(), seed=0):
    return run_world(load_world(path, list(overrides), seed=seed), record=False).metrics


@pytest.fixture(scope="module")
def comparison():
    """Method 1 at k_L = alpha and Method 2 at alpha over the same seeds."""
    fixed = [metrics(PAPER_WORLD, [f"controller.k_L={ALPHA}"], s) for s in SEEDS]
    adaptive = [metrics(ADAPTIVE, [f"controller.alpha={ALPHA}"], s) for s in SEEDS]
    return fixed, adaptive


def test_the_adaptive_gain_leaves_the_bounds_less_often_than_the_fixed_gain(comparison):
    fixed, adaptive = comparison
    outside_fixed = np.mean([m["fraction_outside_bounds"] for m in fixed])
    outside_adaptive = np.mean([m["fraction_outside_bounds"] for m in adaptive])
    assert outside_fixed > 0.01            # at this gain Method 1 lets the herd out at turns
    assert outside_adaptive < outside_fixed / 4
    assert sum(m["danger_entries"] for m in adaptive) < sum(m["danger_entries"] for m in fixed)
    assert all(m["reached_goal"] for m in fixed + adaptive)


def test_the_adaptive_gain_trades_scouting_distance_for_it(comparison):
    fixed, adaptive = comparison
    lead_fixed = np.mean([m["mean_lead_distance"] for m in fixed])
    lead_adaptive = np.mean([m["mean_lead_distance"] for m in adaptive])
    assert lead_adaptive < lead_fixed
    assert all(0 < m["mean_gain"] < ALPHA and 0 < m["mean_s_min"] < 48 for m in adaptive)


def leader_speed_near_turns(world_path, overrides=(), seed=0):
    """The leader's mean speed near the two right-angle turns over that on the straights.

    Near: leader 10 m before to 40 m past a turn (by arc length). Straights: more than 60 m
    from every turn and past the first 100 m (where the leader starts close to the herd).
    """
    world = load_world(world_path, list(overrides), seed=seed)
    got = run_world(world).recorder.arrays()
    path = Path.from_waypoints(world.path.waypoints, world.path.bound)
    s = np.array([path.project(p)[1] for p in got["robots"][:, 0]])
    speed = np.hypot(*got["robot_velocities"][:, 0].T)
    turns = path.cum[1:-1]
    near = np.zeros(len(s), dtype=bool)
    for turn in turns[:2]:
        near |= (s > turn - 10) & (s < turn + 40)
    far = (s > 100) & (np.abs(s[:, None] - turns[None, :]).min(axis=1) > 60)
    far &= s < path.length - 20
    return speed[near].mean() / speed[far].mean(), got


def test_the_leader_slows_down_at_the_turns_to_wait_for_the_herd():
    """The paper's Fig. 10 finding; Method 1's leader, for contrast, does not slow there."""
    adaptive, got = leader_speed_near_turns(ADAPTIVE)
    fixed, _ = leader_speed_near_turns(PAPER_WORLD, [f"controller.k_L={ALPHA}"])
    assert adaptive < 0.7
    assert fixed > 0.9
    # The gain and s_min are recorded per step, and the gain is alpha * s_min / d (the
    # bisection stops within 0.1% of alpha of the fixed point, from below).
    excess = ALPHA * got["s_min"] / 48.0 - got["gain"]
    assert excess.min() >= 0.0 and excess.max() < 0.01 * ALPHA
    gain = got["gain"][1:]                  # row 0 is the start, before any command
    assert gain.min() < 0.5 * np.median(gain) and gain.max() > 0.9 * ALPHA


def test_it_runs_in_contact_mode_from_the_same_world():
    m = metrics(ADAPTIVE, ["physics.collisions=true", "time.duration=3000"])
    assert m["mode"] == "contact" and m["complete"]
    assert m["mean_gain"] > 0 and "touches" in m["danger"]["D1"]


def test_a_world_in_paper_mode_with_fences_runs_with_a_warning(tmp_path):
    fenced = load_world(WORLDS / "paper-fenced-lane.yaml")
    overrides = ["physics.collisions=false", "time.duration=200",
                 "controller={method: adaptive_gain}"]
    done = run_cli(WORLDS / "paper-fenced-lane.yaml", "--headless", "--quiet",
                   "--out", tmp_path / "run", *(f"--set={o}" for o in overrides))
    assert fenced.fences
    assert done.returncode == 0, done.stderr
    assert "fences are not enforced in paper mode" in done.stderr


def test_the_prediction_comes_from_the_world_or_a_calibration_file(tmp_path):
    world = load_world(ADAPTIVE)
    assert (world.controller.prediction.slope, world.controller.prediction.intercept) == (
        0.0102, -0.0013)
    calibration = tmp_path / "calibration.json"
    calibration.write_text('{"slope": 0.011, "intercept": -0.001, "r2": 0.99}')
    world = load_world(ADAPTIVE, [f"controller.prediction={calibration}"])
    assert world.controller.prediction.slope == 0.011
    # v_n sets the default horizon: d / v_n.
    from herdphys.engine.sim import Simulation

    assert Simulation(world).controller.horizon == pytest.approx(48.0 / (0.011 * 5 - 0.001))


@pytest.mark.parametrize(("content", "message"), [
    (None, "does not exist"),
    ("not json", "is not JSON"),
    ('{"slope": 0.01}', "no numeric 'intercept'"),
    ('{"slope": -0.01, "intercept": 0.0}', "does not follow"),
], ids=["missing", "not json", "no intercept", "herd does not follow"])
def test_a_bad_calibration_file_is_a_one_line_error_naming_the_key(tmp_path, content, message):
    calibration = tmp_path / "calibration.json"
    if content is not None:
        calibration.write_text(content)
    world = tmp_path / "world.yaml"
    text = ADAPTIVE.read_text().replace("prediction: {slope: 0.0102, intercept: -0.0013}",
                                        f"prediction: {calibration}")
    world.write_text(text)
    done = run_cli("check", world)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: {world}: controller.prediction: ")
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1
