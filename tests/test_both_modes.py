"""Every method's world runs in paper mode and in contact mode, from the same file."""

from __future__ import annotations

import pytest

from herdphys.io.loading import load_world
from herdphys.run import run_world
from tests.conftest import WORLDS

METHOD_WORLDS = ["paper-fixed-gain", "paper-adaptive-gain", "paper-potential-field",
                 "paper-potential-field-west"]


@pytest.mark.parametrize("mode", ["paper", "contact"])
@pytest.mark.parametrize("name", METHOD_WORLDS)
def test_a_method_world_runs_in_either_mode(name, mode):
    collisions = "true" if mode == "contact" else "false"
    world = load_world(WORLDS / f"{name}.yaml",
                       [f"physics.collisions={collisions}", "time.duration=400"])
    result = run_world(world, record=True)
    m = result.metrics
    assert (m["mode"], m["complete"], m["steps"]) == (mode, True, 400)
    for key in result.recorder.telemetry_names:
        assert f"mean_{key}" in m
    assert result.recorder.arrays()["robots"].shape[1] == 5
