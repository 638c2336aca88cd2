"""collect_drive and lead_herd on an open map: the herd is not driven over the edge, and no
robot is sent beyond it; far from the edge the rules change nothing."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from herdphys.controllers.herding_edge import HerdingEdge
from herdphys.io.loading import parse_world
from herdphys.run import run_world
from tests.conftest import minimal_world


def by_the_north_edge(method: str = "collect_drive", edge: bool = True,
                      **sections: Any) -> dict[str, Any]:
    """20 of Strömbom's sheep 22 m from the north side of a 200 m field, the robot south of
    them, between the herd and the goal: coming straight at the herd it pushes it north."""
    raw = minimal_world(
        map={"width": 200.0, "height": 200.0},
        time={"dt": 1.0, "duration": 700},
        herd={"count": 20, "start": {"center": [100.0, 178.0], "radius": 6.0},
              "model": {"kind": "strombom"}},
        robots={"count": 1, "start": {"center": [100.0, 110.0], "radius": 0.0}},
        goal={"center": [100.0, 40.0], "radius": 12.0},
        controller={"method": method, "edge": edge},
        output={"record_every": 10})
    raw.update(sections)
    return raw


def outcome(raw: dict[str, Any]) -> dict[str, Any]:
    return dict(run_world(parse_world(raw, "edge.yaml"), record=False).metrics)


@pytest.mark.parametrize("method", ["collect_drive", "lead_herd"])
def test_a_herd_started_near_an_open_edge_stays_on_the_map(method: str) -> None:
    metrics = outcome(by_the_north_edge(method))
    assert metrics["cows_outside_map_seconds"] == 0.0
    assert metrics["max_outside_map_distance"] == 0.0
    assert metrics["robot_outside_map_seconds"] == 0.0
    assert metrics["reached_goal"]


def test_without_the_edge_rules_the_same_robot_drives_that_herd_off_the_map() -> None:
    """Strömbom's rules as written, on the same field: the robot walks at the herd from the
    goal's side and the herd flees over the north edge."""
    metrics = outcome(by_the_north_edge(edge=False))
    assert metrics["cows_outside_map_seconds"] > 0.0
    assert metrics["max_outside_map_distance"] > 5.0


def test_in_contact_mode_no_cow_leaves_and_the_herd_arrives() -> None:
    raw = by_the_north_edge()
    raw["physics"] = {"collisions": True}
    metrics = outcome(raw)
    assert metrics["cows_outside_map_seconds"] == 0.0
    assert metrics["reached_goal"]


def test_far_from_every_side_the_edge_rules_change_no_bit() -> None:
    """A herd that stays far inside a large field: the run is the same to the bit with the
    edge rules on and off."""
    def field(edge: bool) -> dict[str, Any]:
        raw = by_the_north_edge(edge=edge)
        raw["map"] = {"width": 600.0, "height": 600.0}
        raw["herd"]["start"]["center"] = [300.0, 330.0]
        raw["robots"]["start"]["center"] = [300.0, 420.0]
        raw["goal"]["center"] = [300.0, 240.0]
        raw["time"]["duration"] = 300
        return raw

    on = run_world(parse_world(field(True), "far.yaml"), record=True)
    off = run_world(parse_world(field(False), "far.yaml"), record=True)
    assert on.recorder is not None and off.recorder is not None
    a, b = on.recorder.arrays(), off.recorder.arrays()
    assert np.array_equal(a["cows"], b["cows"]) and np.array_equal(a["robots"], b["robots"])


def test_a_robot_whose_push_runs_toward_a_near_side_goes_round_the_herd() -> None:
    """Herd centre 20 m below the north side (the band pushes it south); a robot south of it
    would push it north, so it heads round (never closer to the side's side of the herd than
    a tangent); a robot north of it pushes it south and goes straight."""
    push = (0.0, -1.0)
    center = (100.0, 180.0)
    aim = (100.0, 195.0)                       # the driving point, between herd and side
    heading = HerdingEdge.round_heading((100.0, 100.0), center, aim, push, 30.0)
    assert heading is not None
    hx, hy = heading
    assert math.hypot(hx, hy) == pytest.approx(1.0)
    assert math.degrees(math.atan2(abs(hx), hy)) == pytest.approx(
        math.degrees(math.asin(30.0 / 80.0)))  # along the tangent to the 30 m circle
    inside = HerdingEdge.round_heading((80.0, 170.0), center, aim, push, 30.0)
    assert inside is not None                  # inside the circle: along it, not at the herd
    assert inside[0] * 20.0 + inside[1] * 10.0 == pytest.approx(0.0, abs=1e-12)
    assert inside[1] > 0.0                     # the shorter way round, toward the aim
    assert HerdingEdge.round_heading((70.0, 180.0), center, aim, push, 30.0) is None
    assert HerdingEdge.round_heading((100.0, 199.0), center, aim, push, 30.0) is None


def test_aims_are_on_the_map_and_the_robot_is_kept_there() -> None:
    world = parse_world(by_the_north_edge(), "edge.yaml")
    edge = HerdingEdge(world, (100.0, 40.0))
    assert edge.onto_map(-5.0, 230.0) == (0.0, 200.0)
    assert edge.onto_map(50.0, 60.0) == (50.0, 60.0)
    from herdphys.engine.sim import Simulation

    assert Simulation(world).controller.keeps_robots_on_map
    raw = by_the_north_edge(edge=False)
    assert not Simulation(parse_world(raw, "edge.yaml")).controller.keeps_robots_on_map


def half_followers_by_the_north_edge(edge: bool, seed: int) -> dict[str, Any]:
    """The same field with half the sheep followers (they walk to a robot within 65 m, the
    others flee it), for ``lead_herd``."""
    raw = by_the_north_edge("lead_herd", edge=edge)
    raw["herd"]["robots_as"] = {"mixed": {"followers": 0.5}}
    raw["time"]["duration"] = 1500
    raw["seed"] = seed
    return raw


def test_lead_herd_with_the_edge_rules_keeps_a_mixed_herd_nearer_the_map() -> None:
    """With ``edge: true`` the robot leads the followers in and herds the evaders, going round the
    herd rather than pushing it over the side; with Strömbom's rules as written the evaders
    spend more than twice the cow-seconds off the map. Four seeds (about 2 s), because a
    mixed herd's runs differ much from seed to seed and the rules do not keep every stray
    on (docs/shepherding.md; here 2 of the 4 reach the goal within 1 500 s with them, 3
    without)."""
    seeds = range(4)
    on = [outcome(half_followers_by_the_north_edge(True, seed)) for seed in seeds]
    off = [outcome(half_followers_by_the_north_edge(False, seed)) for seed in seeds]
    assert all(m["robot_outside_map_seconds"] == 0.0 for m in on)
    outside_on = sum(m["cows_outside_map_seconds"] for m in on)
    outside_off = sum(m["cows_outside_map_seconds"] for m in off)
    assert 2.0 * outside_on < outside_off


def test_a_lead_herd_robot_by_the_stray_it_collects_does_not_go_round_the_herd() -> None:
    """The round rule governs every driving robot and every collecting robot whose stray is
    farther from it than the driving offset; a stray nearer it, far from the herd, is a cow
    that walked out to it: the robot stands for it, to lead it."""
    from herdphys.controllers.collect_drive import COLLECT, DRIVE
    from herdphys.controllers.lead_herd import LeadHerd
    from herdphys.engine.sim import Simulation

    raw = by_the_north_edge("lead_herd")
    raw["robots"] = {"count": 3, "start": {"center": [100.0, 110.0], "radius": 10.0}}
    controller = Simulation(parse_world(raw, "edge.yaml")).controller
    assert isinstance(controller, LeadHerd)
    offset = controller.lengths.drive_offset
    robots = np.array([[100.0, 100.0], [60.0, 100.0], [140.0, 100.0]])
    controller.modes[:] = (DRIVE, COLLECT, COLLECT)
    controller.strays[:] = ([0.0, 0.0],                        # a driver's row is not read
                            [60.0 + 0.5 * offset, 100.0],      # beside its robot
                            [140.0, 100.0 + 2.0 * offset])     # well away from it
    assert controller.goes_round(robots).tolist() == [True, False, True]
