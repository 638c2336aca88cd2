"""Method 3, potential-field navigation (section VI), on the paper's map from two starts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io.loading import load_world
from herdphys.model.fields import Field
from herdphys.model.geometry import Regions
from herdphys.run import run_world
from tests.conftest import WORLDS

STARTS = {"A": WORLDS / "paper-potential-field.yaml",
          "west": WORLDS / "paper-potential-field-west.yaml"}


def regions(world):
    return Regions.build([(d.name, (*d.circle.center, d.circle.radius), None)
                          for d in world.danger])


@pytest.mark.parametrize("start", STARTS, ids=list(STARTS))
def test_the_straight_line_to_b_would_cross_a_danger_region(start):
    """What makes the start a test of the field: going straight would lead into danger."""
    world = load_world(STARTS[start])
    a, b = np.array(world.herd.start.center), np.array(world.goal.center)
    line = a + np.linspace(0, 1, 2001)[:, None] * (b - a)
    packed = regions(world)
    assert any(packed.contains(k, p) for k in range(len(packed)) for p in line)


@pytest.mark.parametrize(("start", "mode", "seed"), [
    ("A", "paper", 0), ("A", "paper", 1), ("A", "contact", 0),
    ("west", "paper", 0), ("west", "paper", 1), ("west", "contact", 0),
])
def test_the_field_brings_the_herd_to_b_without_its_centre_entering_danger(start, mode, seed):
    world = load_world(STARTS[start], [f"physics.collisions={str(mode == 'contact').lower()}"],
                       seed=seed)
    m = run_world(world, record=False).metrics
    assert m["reached_goal"], m["end_reason"]
    closest = {name: d["closest_approach"] for name, d in m["danger"].items()}
    assert min(closest.values()) > 0.0, closest


def test_the_closest_approach_metric_is_the_herd_centres_smallest_distance_to_each_region():
    world = load_world(STARTS["A"], ["output.record_every=1", "time.duration=6000"])
    result = run_world(world)
    centre = result.recorder.arrays()["herd_center"]
    packed = regions(world)
    for k, name in enumerate(packed.names):
        gaps = [packed.distance(k, p) for p in centre]
        assert result.metrics["danger"][name]["closest_approach"] == pytest.approx(min(gaps))


def test_one_step_puts_the_leader_on_the_fields_line_at_the_regulated_distance():
    """u = p_L1' + p_L2': the leader ends at p_f + (d_fL + k_L / d_fL * dt) n."""
    world = load_world(STARTS["A"], ["robots.count=1"])
    sim = Simulation(world)
    field = Field.from_world(world)
    for _ in range(3):
        centre = sim.state.herd_center.copy()
        leader = sim.state.robots[0].copy()
        d = math.dist(centre, leader)
        n = field.direction([centre])[0]
        sim.step()
        expected = centre + (d + world.controller.k_L / d * world.time.dt) * n
        np.testing.assert_allclose(sim.state.robots[0], expected, atol=1e-9)
        assert sim.controller.telemetry[0] == pytest.approx(d)


def test_as_written_the_regions_attract_beyond_their_radius_and_the_herd_misses_b():
    """Why the cutoff is the default: the paper's formula, applied everywhere, holds the herd
    short of B (every region pulls it back from beyond its influence radius)."""
    cut = run_world(load_world(STARTS["A"]), record=False).metrics
    written = run_world(load_world(STARTS["A"], ["controller.repulsion=as_written"]),
                        record=False).metrics
    assert cut["reached_goal"] and not written["reached_goal"]


def test_a_region_that_repels_only_inside_itself_is_warned_about():
    from herdphys.io.world_warnings import world_warnings

    world = load_world(STARTS["A"], ["danger[2].influence=32"])
    warnings = list(world_warnings(world, "w.yaml"))
    assert len(warnings) == 1 and "danger[2] (D3)" in warnings[0]
    assert "only inside it" in warnings[0]
    assert not list(world_warnings(load_world(STARTS["A"]), "w.yaml"))
