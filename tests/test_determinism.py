"""One world and one seed give the same bits: in one process, across processes, from world.yaml."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from herdphys.io.loading import load_world
from herdphys.io.record import load_trajectory
from herdphys.run import run_world
from tests.conftest import PAPER_WORLD, ROOT, run_cli

ARRAYS = ("cows", "cow_velocities", "robots", "robot_velocities", "herd_center", "gain")


def first_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> str | None:
    """Name the first recorded step at which two trajectories differ, or None."""
    for key in ARRAYS:
        if key not in a and key not in b:         # not recorded for this controller
            continue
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


# A crowd: a half-follower Strömbom herd walks into one robot that leads it under every shipped
# layer, so contacts are many and `unblock` sums over them every step.
CROWD = {
    "name": "crowd", "seed": 1,
    "map": {"width": 320, "height": 160},
    "time": {"dt": 1.0, "duration": 300},
    "physics": {"collisions": True},
    "herd": {"count": 30, "start": {"center": [80, 80], "radius": 12},
             "model": {"kind": "strombom"}, "robots_as": {"mixed": {"followers": 0.5}}},
    "robots": {"count": 1, "start": {"center": [60, 80], "radius": 0}},
    "goal": {"center": [280, 80], "radius": 15},
    "controller": {"method": "lead_herd", "collision_aware": ["unblock", "slide", "gentle"]},
    "output": {"record_every": 1},
}
# Before the run, each process allocates a different amount, so that pymunk's bodies and
# arbiters land at other addresses (and Python's string hashes differ): what changes between
# processes that a user starts.
SCATTERED_RUN = ("import sys; junk = [bytearray(i) for i in range(int(sys.argv[1]))]; "
                 "from herdphys.cli import main; sys.exit(main(sys.argv[2:]))")
TIMING_KEYS = {"wall_time_s", "steps_per_second"}


def run_scattered(world, out, scatter: int, hash_seed: int) -> None:
    env = {**os.environ, "PYTHONHASHSEED": str(hash_seed), "SDL_VIDEODRIVER": "dummy"}
    done = subprocess.run(
        [sys.executable, "-c", SCATTERED_RUN, str(scatter), "run", str(world), "--headless",
         "--quiet", "--out", str(out)], capture_output=True, text=True, cwd=ROOT, env=env)
    assert done.returncode == 0, done.stderr


def test_a_crowd_in_contact_mode_gives_the_same_bytes_in_every_process(tmp_path, write_world):
    """Contacts reach the layers and the metrics in an order of their own, not pymunk's."""
    world = write_world(CROWD)
    outs = [tmp_path / f"run{i}" for i in range(3)]
    for i, (out, scatter) in enumerate(zip(outs, (0, 4_000, 25_000), strict=True)):
        run_scattered(world, out, scatter, hash_seed=i)
    first = load_trajectory(outs[0])
    reference = (outs[0] / "trajectory.npz").read_bytes()
    metrics = json.loads((outs[0] / "metrics.json").read_text())
    assert metrics["robot_cow_contacts"] > 20 and first["contacts"].mean() > 1   # a crowd
    for out in outs[1:]:
        assert first_difference(first, load_trajectory(out)) is None
        assert (out / "trajectory.npz").read_bytes() == reference
        other = json.loads((out / "metrics.json").read_text())
        assert {k: v for k, v in other.items() if k not in TIMING_KEYS} == \
            {k: v for k, v in metrics.items() if k not in TIMING_KEYS}
