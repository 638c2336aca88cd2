"""One world and one seed give the same bits: in one process, across processes, from world.yaml."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import load_world
from herdphys.io.record import load_trajectory
from herdphys.run import run_world
from tests.conftest import PAPER_WORLD, run_cli

ARRAYS = ("cows", "cow_velocities", "robots", "robot_velocities", "herd_center", "gain")


def first_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> str | None:
    """Name the first recorded step at which two trajectories differ, or None."""
    for key in ARRAYS:
        if a[key].shape != b[key].shape:
            return f"{key}: shapes {a[key].shape} and {b[key].shape}"
        rows = np.flatnonzero((a[key] != b[key]).reshape(len(a[key]), -1).any(axis=1))
        if rows.size:
            return f"{key} first differs at step {a['step'][rows[0]]}"
    return None


@pytest.mark.parametrize("collisions", [False, True], ids=["paper mode", "contact mode"])
def test_two_runs_with_one_seed_are_identical(collisions):
    overrides = [f"physics.collisions={str(collisions).lower()}", "time.duration=1500"]
    a = run_world(load_world(PAPER_WORLD, overrides), record=True).recorder.arrays()
    b = run_world(load_world(PAPER_WORLD, overrides), record=True).recorder.arrays()
    assert first_difference(a, b) is None


def test_another_seed_gives_another_run():
    a = run_world(load_world(PAPER_WORLD, ["time.duration=50"], seed=1), record=True)
    b = run_world(load_world(PAPER_WORLD, ["time.duration=50"], seed=2), record=True)
    assert first_difference(a.recorder.arrays(), b.recorder.arrays()) is not None


def test_runs_in_separate_processes_and_the_resolved_world_agree(tmp_path):
    """Run the paper world in contact mode from the CLI, then rerun its own world.yaml."""
    first, second = tmp_path / "first", tmp_path / "second"
    args = ("--headless", "--quiet", "--set", "physics.collisions=true",
            "--set", "time.duration=800", "--seed", "7")
    assert run_cli(PAPER_WORLD, "--out", first, *args).returncode == 0
    rerun = run_cli(first / "world.yaml", "--headless", "--quiet", "--out", second)
    assert rerun.returncode == 0, rerun.stderr
    a, b = load_trajectory(first), load_trajectory(second)
    assert first_difference(a, b) is None
    assert a["cows"].shape[0] > 50
