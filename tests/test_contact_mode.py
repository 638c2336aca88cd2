"""Contact mode: cows, robots and fences are rigid bodies; danger regions are sensors."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.engine.substeps import substeps
from herdphys.io.loading import parse_world
from herdphys.run import run_world
from tests.conftest import ROOT, minimal_world, run_cli


def closest_pairs(cows: np.ndarray) -> np.ndarray:
    """Closest centre distance between two cows, per recorded step."""
    diff = cows[:, :, None, :] - cows[:, None, :, :]
    dist = np.sqrt((diff ** 2).sum(axis=-1))
    m = cows.shape[1]
    dist[:, np.arange(m), np.arange(m)] = np.inf
    return dist.min(axis=(1, 2))


def packed_herd(collisions: bool) -> dict:
    """30 cows squeezed around 5 still robots: the herd model pulls them into a tight pack."""
    return minimal_world(
        time={"dt": 1.0, "duration": 600},
        physics={"collisions": collisions},
        herd={"count": 30, "start": {"center": [100, 100], "radius": 6}, "spacing": 1.5},
        robots={"count": 5, "start": {"center": [100, 100], "radius": 1.5}},
        output={"record_every": 2},
    )


def test_contact_mode_keeps_a_packed_herd_from_overlapping():
    got = run_world(parse_world(packed_herd(True), "packed"), record=True)
    cows = got.recorder.arrays()["cows"]
    closest = closest_pairs(cows)
    assert closest.min() >= 1.5 - 0.15          # 2 r minus a small tolerance (10 %)
    assert np.median(closest) >= 1.5 - 0.02     # and most of the time no overlap at all
    assert got.metrics["min_cow_distance"] >= 1.5 - 0.15


def test_the_same_herd_overlaps_freely_in_paper_mode():
    """The control: without contacts the model packs cows far closer than two radii."""
    got = run_world(parse_world(packed_herd(False), "packed"), record=True)
    assert closest_pairs(got.recorder.arrays()["cows"]).min() < 1.0


def fence_world(collisions: bool) -> dict:
    """A herd on the left of a fence, robots holding still on its right."""
    return minimal_world(
        map={"width": 300, "height": 200},
        time={"dt": 1.0, "duration": 2500},
        physics={"collisions": collisions},
        herd={"count": 20, "start": {"center": [100, 100], "radius": 12}},
        robots={"count": 5, "start": {"center": [180, 100], "radius": 2}},
        fences=[{"polyline": [[150, 0], [150, 200]], "thickness": 0.2}],
        output={"record_every": 10},
    )


def test_a_fence_stops_cows_that_are_drawn_to_robots_behind_it():
    got = run_world(parse_world(fence_world(True), "fence"), record=True).recorder.arrays()
    xs = got["cows"][..., 0]
    assert xs.max() <= 150 - 0.1 - 0.75 + 0.05      # fence half-thickness + cow radius
    assert xs[-1].mean() > 140                       # they did walk up to it


def test_fences_are_not_enforced_in_paper_mode():
    got = run_world(parse_world(fence_world(False), "fence"), record=True).recorder.arrays()
    assert got["cows"][-1, :, 0].mean() > 160


def test_a_danger_region_is_a_sensor_that_counts_touches_but_never_pushes():
    def world(collisions: bool) -> dict:
        return minimal_world(
            map={"width": 300, "height": 200},
            time={"dt": 1.0, "duration": 2500},
            physics={"collisions": collisions},
            herd={"count": 10, "start": {"center": [60, 100], "radius": 8}},
            robots={"count": 5, "start": {"center": [200, 100], "radius": 2}},
            danger=[{"name": "bog", "circle": {"center": [120, 100], "radius": 15}}],
            output={"record_every": 10},
        )

    contact = run_world(parse_world(world(True), "sensor"), record=True)
    paper = run_world(parse_world(world(False), "sensor"), record=True)
    bog_contact = contact.metrics["danger"]["bog"]
    bog_paper = paper.metrics["danger"]["bog"]
    # The herd walks straight through the bog toward the robots in both modes.
    assert contact.recorder.arrays()["cows"][-1, :, 0].mean() > 150
    assert bog_contact["entries"] >= 10 and bog_paper["entries"] >= 10
    assert bog_contact["cow_seconds"] > 0 and bog_contact["closest_approach"] == 0.0
    # A body touches the region before its centre is inside: at least one touch per entry.
    assert bog_contact["touches"] >= bog_contact["entries"] - 2
    assert "touches" not in bog_paper


def test_a_robot_drive_is_bounded_so_a_fence_stops_the_leader():
    world = parse_world(minimal_world(
        map={"width": 300, "height": 200},
        time={"dt": 1.0, "duration": 300},
        physics={"collisions": True},
        herd={"count": 5, "start": {"center": [40, 100], "radius": 5}},
        robots={"count": 1, "start": {"center": [60, 100], "radius": 0}},
        path={"waypoints": [[60, 100], [280, 100]], "bound": 20},
        fences=[{"polyline": [[100, 50], [100, 150]], "thickness": 0.2}],
        controller={"method": "fixed_gain", "k_L": 20.0},
        output={"record_every": 1},
    ), "blocked")
    robots = run_world(world, record=True).recorder.arrays()["robots"]
    assert robots[..., 0].max() <= 100 - 0.1 - 0.5 + 0.05
    assert robots[-1, 0, 0] > 95                     # it drove up to the fence and stayed


@pytest.mark.parametrize("clockwise", [False, True], ids=["counter-clockwise", "clockwise"])
def test_a_concave_danger_polygon_is_a_sensor_in_either_winding(clockwise):
    outline = [[110, 80], [140, 80], [140, 120], [125, 95], [110, 120]]
    world = minimal_world(
        map={"width": 300, "height": 200},
        time={"dt": 1.0, "duration": 2500},
        physics={"collisions": True},
        herd={"count": 10, "start": {"center": [60, 100], "radius": 8}},
        robots={"count": 5, "start": {"center": [200, 100], "radius": 2}},
        danger=[{"name": "yard", "polygon": outline[::-1] if clockwise else outline}],
    )
    yard = run_world(parse_world(world, "yard")).metrics["danger"]["yard"]
    assert yard["entries"] > 0 and yard["touches"] >= yard["entries"] // 2


def fast_robot_world(substeps: object) -> dict:
    """A quad-bike robot (10 m/s) driving east at a 0.2 m fence, a cow in front of a second."""
    return minimal_world(
        map={"width": 300, "height": 200},
        time={"dt": 1.0, "duration": 12, "substeps": substeps},
        physics={"collisions": True},
        herd={"positions": [[101.0, 60.0]], "model": {"noise_var": 0.0}},
        robots={"positions": [[60.6, 100], [99.7, 60.0]],
                "drive": {"max_speed": 10.0, "max_accel": 20.0}},
        fences=[{"polyline": [[120, 20], [120, 180]], "thickness": 0.2}],
        controller={"method": "drive", "velocity": [10.0, 0.0]},
        output={"record_every": 1},
        plugins=[str(ROOT / "tests" / "plugins" / "drive.py")],
    )


def test_auto_substeps_keep_a_fast_robot_and_the_cow_it_pushes_on_the_near_side_of_a_fence():
    world = parse_world(fast_robot_world("auto"), "fast")
    assert substeps(world) >= 30
    arrays = run_world(world, record=True).recorder.arrays()
    assert arrays["robots"][..., 0].max() < 120 - 0.1 - 0.5 + 0.05
    assert arrays["cows"][..., 0].max() < 120 - 0.1 - 0.75 + 0.05
    assert arrays["robots"][-1, 0, 0] > 115          # it did drive up to the fence


def test_too_few_substeps_let_the_fast_robot_through_and_check_warns_with_the_safe_number(
        write_world):
    arrays = run_world(parse_world(fast_robot_world(8), "fast"), record=True).recorder.arrays()
    assert arrays["robots"][-1, 0, 0] > 120          # tunnelled: why the warning matters
    done = run_cli("check", write_world(fast_robot_world(8)))
    assert done.returncode == 0
    assert ("time.substeps: 8 lets robots at 10 m/s travel 1.2 m in a substep, so they can "
            "pass through fences[0] (0.2 m thick), which holds them only below 0.3 m a "
            "substep; use 34 substeps or more (or auto)") in done.stdout
    thick = fast_robot_world(8)
    thick["fences"] = [{"polyline": [[60, 20], [60, 180]], "thickness": 3.0},
                       {"polyline": [[120, 20], [120, 180]], "thickness": 0.4}]
    done = run_cli("check", write_world(thick))
    assert "pass through fences[1] (0.4 m thick)" in done.stdout
