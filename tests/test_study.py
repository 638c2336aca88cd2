"""The collision-aware study's pieces: the numbers taken from a trajectory, the gain limit,
the sweeps in both modes on the same seeds, and the report's cells."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from herdphys.experiments.batch.executors import SerialExecutor
from herdphys.experiments.paper.findings import gain_limit, paired_differences
from herdphys.experiments.paper.methods import FIXED_GAIN
from herdphys.experiments.paper.report import interval
from herdphys.experiments.paper.study import (
    FIXED_KEY,
    StudySweep,
    TableRow,
    plan_study,
    run_study,
)
from herdphys.experiments.paper.trajectory_metrics import herd_shape, sharp_turns, turn_speed_ratio
from herdphys.io.loading import load_world
from herdphys.model.geometry import Path
from tests.conftest import PAPER_WORLD, WORLDS


@pytest.fixture(scope="module")
def paper_world():
    return load_world(PAPER_WORLD)


def test_the_sharp_turns_of_the_paper_path_are_its_two_right_angles(paper_world):
    path = Path.from_waypoints(paper_world.path.waypoints, paper_world.path.bound)
    np.testing.assert_allclose(sharp_turns(path), [190.0, 380.0])   # not the 40-degree bend


def leader_along_path(world, speed_at):
    """A leader walking the path at ``speed_at(s)`` m/s, sampled every metre of arc length."""
    path = Path.from_waypoints(world.path.waypoints, world.path.bound)
    s = np.arange(0.0, path.length, 1.0)
    robots = np.array([path.point_at(x) for x in s])[:, None, :]
    tangents = np.array([path.tangent_at(x) for x in s])
    velocities = (tangents * np.array([speed_at(x) for x in s])[:, None])[:, None, :]
    return {"robots": robots, "robot_velocities": velocities}


def test_the_turn_speed_ratio_is_the_leaders_speed_at_the_turns_over_the_straights(paper_world):
    near_a_turn = lambda s: any(t - 10 < s < t + 40 for t in (190.0, 380.0))  # noqa: E731
    slow = leader_along_path(paper_world, lambda s: 0.5 if near_a_turn(s) else 2.0)
    even = leader_along_path(paper_world, lambda s: 1.0)
    assert turn_speed_ratio(paper_world, slow) == pytest.approx(0.25)
    assert turn_speed_ratio(paper_world, even) == pytest.approx(1.0)
    pathless = paper_world.model_copy(update={"path": None})
    assert turn_speed_ratio(pathless, even) is None


def test_the_herd_shape_counts_rows_with_cows_touching_and_overlapping():
    row = lambda gap: [[0.0, 0.0], [gap, 0.0], [100.0, 0.0]]  # noqa: E731
    cows = np.array([row(10.0), row(1.2), row(0.5), row(0.0)])   # radius 0.75: 1.5 m apart
    shape = herd_shape(cows, radius=0.75)
    assert shape["touch_share"] == pytest.approx(3 / 4)
    assert shape["overlap_share"] == pytest.approx(2 / 4)
    nearest = [(10 + 10 + 90) / 3, (1.2 + 1.2 + 98.8) / 3, (0.5 + 0.5 + 99.5) / 3,
               (0 + 0 + 100) / 3]
    assert shape["nearest_neighbour"] == pytest.approx(np.mean(nearest))


def fake_study(outside_by_gain):
    """Just enough of a Study for gain_limit: per gain, each seed's time outside the bounds."""
    def runs(name, mode, gain):
        return [{"fraction_outside_bounds": f, "max_path_deviation": 40.0 + 10 * f}
                for f in outside_by_gain[gain]]

    return SimpleNamespace(
        sweeps={"m": SimpleNamespace(gain_key=FIXED_KEY)},
        gains=lambda name: tuple(outside_by_gain),
        runs=runs, summary=lambda name, mode, gain: {})


def test_the_gain_limit_is_the_last_gain_before_the_first_that_lets_a_seed_out():
    limit = gain_limit(fake_study({3: [0, 0], 5: [0, 0.01], 8: [0, 0], 10: [0.1, 0.2]}),
                       "m", "paper")
    assert limit["highest_within"] == 3 and limit["lowest_outside"] == 5
    assert [g["runs_outside"] for g in limit["per_gain"]] == [0, 1, 0, 2]
    none_out = gain_limit(fake_study({3: [0, 0], 5: [0, 0]}), "m", "paper")
    assert none_out["highest_within"] == 5 and none_out["lowest_outside"] is None


def test_a_study_sweep_runs_both_modes_on_the_same_seeds_with_the_trajectory_numbers(tmp_path):
    sweeps = [StudySweep("m1", "Method 1", FIXED_GAIN, FIXED_KEY, (3.0,))]
    plans = plan_study(WORLDS, sweeps, seeds=2)
    study = run_study(sweeps, plans, executor=SerialExecutor(), out=tmp_path)
    paper, contact = study.runs("m1", "paper", 3.0), study.runs("m1", "contact", 3.0)
    assert [r["seed"] for r in paper] == [r["seed"] for r in contact] == list(study.seeds)
    assert all(r["mode"] == "paper" for r in paper) and all(r["mode"] == "contact"
                                                          for r in contact)
    for r in (*paper, *contact):
        assert 0.5 < r["turn_speed_ratio"] < 1.5 and r["closest_approach"] > 0
        assert 5 < r["herd_radius"] < 30
    row = study.summary("m1", "contact", 3)
    assert row["min_cow_distance.n"] == 2
    assert row["min_cow_distance.ci95_low"] <= row["min_cow_distance.mean"]
    paired = paired_differences(study, [TableRow("Method 1", "m1", 3.0)])[0]
    assert paired["pairs"] == 2
    radius = paired["metrics"]["herd_radius"]
    expected = [c["herd_radius"] - p["herd_radius"] for p, c in zip(paper, contact, strict=True)]
    assert radius["mean"] == pytest.approx(np.mean(expected)) and radius["n"] == 2
    header = (tmp_path / "m1" / "results.csv").read_text().splitlines()[0]
    assert "turn_speed_ratio" in header and "overlap_share" in header
    assert "controller.k_L" in header.split(",")[:3]


@pytest.mark.parametrize(("stat", "digits", "unit", "text"), [
    ({"mean": 55.71, "low": 54.12, "high": 57.3, "n": 20}, 1, "", "55.7 [54.1, 57.3]"),
    ({"mean": 1.0, "low": None, "high": None, "n": 1}, 0, "%", "1%"),
    ({"mean": None, "low": None, "high": None, "n": 0}, 1, "", "-"),
    (None, 1, "", "-"),
])
def test_a_table_cell_is_the_mean_and_its_interval(stat, digits, unit, text):
    assert interval(stat, digits, unit) == text
