"""Every world file shipped in worlds/ loads and runs a few hundred steps, in its own mode."""

from __future__ import annotations

import math

import pytest

from herdphys.io.loading import load_world
from herdphys.run import run_world
from tests.conftest import WORLDS

SHIPPED = sorted(WORLDS.glob("*.yaml"))


def test_there_are_shipped_worlds():
    names = {p.stem for p in SHIPPED}
    assert {"paper-fixed-gain", "calibration", "paper-fenced-lane"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_shipped_world_runs_a_few_hundred_steps(path):
    world = load_world(path, ["time.duration=300"])
    metrics = run_world(world, record=True).metrics
    assert metrics["complete"] and metrics["steps"] == 300
    assert metrics["min_cow_distance"] is None or math.isfinite(metrics["min_cow_distance"])


def test_the_fenced_lane_keeps_a_high_gain_herd_in_its_lane():
    """Contact mode's fences hold the herd that Method 1 at k_L = 8 lets cut the corners."""
    world = load_world(WORLDS / "paper-fenced-lane.yaml", ["time.duration=6000"])
    metrics = run_world(world).metrics
    assert metrics["mode"] == "contact"
    assert metrics["max_path_deviation"] < 20.0
