"""Cattle perception: each cow's own flight zone, the point of balance and the blind spot.

The behaviour tests follow Grandin's rules for one cow walking east (heading east at 1 m/s,
no herd noise), a robot standing still inside its 10 m zone: behind its shoulder it speeds the
cow forward, in front of it the cow stops and turns back, in its blind spot nothing changes,
and just inside the zone's edge it moves the cow only when the zone has an ``edge_push``.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.model.perception import Perception, cow_zone, zone_depth
from herdphys.run import run_world
from herdphys.schema.world import BLIND_SPOT, World
from tests.conftest import minimal_world

COW = (100.0, 100.0)


def one_cow(robot: tuple[float, float] | None, steps: int = 30, **threat: object) -> World:
    """One noiseless Schwager cow at ``COW`` that fears a robot standing at ``robot``."""
    zone = {"radius": 10.0, "balance": True, **threat}
    return parse_world(minimal_world(
        herd={"positions": [list(COW)], "robots_as": {"threat": zone},
              "model": {"noise_var": 0.0}},
        robots={"positions": [list(robot if robot is not None else (190.0, 190.0))]},
        time={"dt": 1.0, "duration": steps}), "one cow")


def walk(world: World, speed: float = 1.0) -> tuple[np.ndarray, np.ndarray, dict]:
    """The cow's positions and headings, step by step, when it starts walking east at
    ``speed`` with its heading east; and the run's metrics."""
    sim = Simulation(world)
    sim.state.cow_velocities[0] = (speed, 0.0)
    sim.perception.heading[0] = (1.0, 0.0)
    seen: list[tuple[np.ndarray, np.ndarray]] = []
    result = run_world(world, simulation=sim, observers=[lambda row, s: seen.append(
        (s.state.cows[0].copy(), s.perception.heading[0].copy()))])
    return np.array([p for p, _ in seen]), np.array([h for _, h in seen]), result.metrics


def test_a_robot_behind_the_shoulder_inside_the_zone_speeds_the_cow_forward():
    alone, _, _ = walk(one_cow(None))
    pushed, heading, _ = walk(one_cow((96.0, 103.0)))   # behind and to the left, 5 m away
    assert pushed[-1, 0] > alone[-1, 0] + 1.5        # farther east than walking alone
    gained = pushed[-1] - pushed[1]
    # Forward along its heading (east), not straight away from the robot (south-east).
    assert abs(gained[1]) < 0.1 * gained[0]
    assert heading[-1, 0] > 0.99


def test_a_robot_in_front_of_the_shoulder_stops_the_cow_and_turns_it_back():
    robot = np.array([106.0, 101.0])                   # ahead, 6 m
    track, heading, _ = walk(one_cow(tuple(robot), steps=40), speed=0.6)
    x = track[:, 0]
    assert x.max() < robot[0] - 3.0                    # it stops short of the robot
    assert x[-1] < x[0] - 3.0                          # and goes back the way it came
    facing = (robot - track[-1]) / np.hypot(*(robot - track[-1]))
    assert heading[-1] @ facing > 0.99                 # standing, it faces what it watches


def test_a_robot_in_the_blind_spot_changes_nothing():
    alone, heading_alone, _ = walk(one_cow(None))
    behind, heading, metrics = walk(one_cow((96.0, 100.5)))   # 4 m behind, 7 degrees off
    np.testing.assert_array_equal(behind, alone)
    np.testing.assert_array_equal(heading, heading_alone)
    assert metrics["cow_flight_seconds"] == 0.0
    assert metrics["blind_spot_seconds"] > 0.0


def test_a_robot_just_inside_the_zone_moves_a_standing_cow_only_with_an_edge_push():
    edge = (COW[0], COW[1] + 9.95)                  # 5 cm inside a 10 m zone
    still, _, _ = walk(one_cow(edge), speed=0.0)
    moved, _, _ = walk(one_cow(edge, edge_push=0.5), speed=0.0)
    assert np.hypot(*(still[-1] - still[0])) < 0.1
    assert np.hypot(*(moved[-1] - moved[0])) > 1.0
    assert moved[-1, 1] < COW[1]                    # away from the robot


def test_a_standing_cow_turns_at_the_turn_rate_to_face_a_robot_it_sees():
    _, heading, _ = walk(one_cow((100.0, 118.0)), speed=0.0)   # north, outside the zone
    angles = np.degrees(np.arctan2(heading[:, 1], heading[:, 0]))
    assert angles[1] == pytest.approx(30.0)          # one step, 30 degrees a second
    assert angles[3] == pytest.approx(90.0)          # and then it faces the robot


def test_each_cow_has_its_own_radius_drawn_lognormal_about_the_zones_radius():
    raw = minimal_world(herd={"count": 4000, "start": {"center": [100, 100], "radius": 90},
                              "spacing": 0.0,
                              "robots_as": {"threat": {"radius": 10.0, "radius_sd": 2.5}}})
    radii = Perception(parse_world(raw, "spread")).radii
    assert radii.min() > 0.0
    assert radii.mean() == pytest.approx(10.0, rel=0.02)
    assert radii.std() == pytest.approx(2.5, rel=0.05)
    raw["herd"]["robots_as"] = {"threat": {"radius": 10.0}}
    assert (Perception(parse_world(raw, "one")).radii == 10.0).all()


def test_the_radii_have_a_stream_of_their_own_so_roles_and_noise_keep_their_numbers():
    def run(**zone: object) -> tuple[np.ndarray, np.ndarray]:
        world = parse_world(minimal_world(
            herd={"count": 12, "start": {"center": [100, 100], "radius": 10},
                  "robots_as": {"mixed": {"followers": 0.5, "radius": 3.0, **zone}}},
            robots={"positions": [[190.0, 190.0]]}, time={"dt": 1.0, "duration": 40}), "m")
        sim = Simulation(world)
        run_world(world, simulation=sim, record=False)
        return sim.state.cows.copy(), sim.perception.evader.copy()

    cows, roles = run()
    spread_cows, spread_roles = run(radius_sd=1.0)
    np.testing.assert_array_equal(roles, spread_roles)
    np.testing.assert_array_equal(cows, spread_cows)   # no robot near: nothing else differs


def test_strombom_sheep_take_r_s_as_the_radius_the_cattle_keys_spread_about():
    raw = minimal_world(herd={"count": 50, "start": {"center": [100, 100], "radius": 20},
                              "model": {"kind": "strombom", "r_s": 30.0},
                              "robots_as": {"threat": {"radius_sd": 5.0, "balance": True}}})
    perception = Perception(parse_world(raw, "sheep"))
    assert perception.radius == 30.0
    assert perception.radii.std() > 1.0
    assert perception.blind_cos == pytest.approx(math.cos(math.radians(BLIND_SPOT / 2)))


@pytest.mark.parametrize("collisions", [False, True], ids=["paper", "contact"])
@pytest.mark.parametrize("kind", ["schwager", "strombom"])
def test_balance_runs_and_repeats_bit_for_bit_in_both_modes_for_every_model(kind, collisions):
    def fingerprint() -> str:
        world = parse_world(minimal_world(
            herd={"count": 10, "start": {"center": [100, 100], "radius": 8},
                  "model": {"kind": kind},
                  "robots_as": {"threat": {"radius": 9.0, "radius_sd": 2.0, "balance": True,
                                           "edge_push": 0.2}}},
            physics={"collisions": collisions},
            robots={"count": 2, "start": {"center": [88, 100], "radius": 2}},
            controller={"method": "collect_drive"}, goal={"center": [180, 100], "radius": 10},
            time={"dt": 1.0, "duration": 40}), "repeat")
        recorder = run_world(world).recorder
        assert recorder is not None
        saved = recorder.arrays()
        return hashlib.sha256(saved["cows"].tobytes() + saved["robots"].tobytes()).hexdigest()

    assert fingerprint() == fingerprint()


# --- A world without the new keys: the bits of before --------------------------------------

BEFORE = {
    # sha256 of the recorded cows, cow velocities and robots of these runs, made with the
    # code before the cattle keys existed.
    "schwager-paper":
        "0187540c574306c2e885b28fb6ba94f5b0518f0e655e89cb915e9ac72970bc91",
    "schwager-contact":
        "63c27477b62e60ada30a5a71ec2f305edf9bb0f533aeb7e995d0a40be0337298",
    "strombom-paper":
        "bc880d42d93fa7b7bca9168efba3f104dc6bfd674a40783302ad102dc5df6d34",
    "strombom-contact":
        "a6d8be51d70a2ffedd8b9a909c402efa340ba1d7ac5254394eab23b40d495289",
    "mixed-paper":
        "c913ba4518b15d5e9f3a44f79cd78338ac853250cff4f6cbd7f79da54ded1c2d",
}


def old_world(name: str, **zone: object) -> World:
    kind, mode = name.split("-")
    robots_as: dict = ({"mixed": {"followers": 0.4, "switch_probability": 0.05, **zone}}
                       if kind == "mixed" else {"threat": {"radius": 9.0, **zone}})
    return parse_world(minimal_world(
        herd={"count": 12, "start": {"center": [100, 100], "radius": 8},
              "model": {"kind": "strombom" if kind == "strombom" else "schwager"},
              "robots_as": robots_as},
        physics={"collisions": mode == "contact"},
        robots={"count": 2, "start": {"center": [88, 100], "radius": 2}},
        # The stop near the herd centre came after these hashes; without it, the old bits.
        controller={"method": "collect_drive", "stop_near_center": False},
        goal={"center": [180, 100], "radius": 10},
        time={"dt": 1.0, "duration": 60}), name)


def trajectory_hash(world: World) -> str:
    recorder = run_world(world).recorder
    assert recorder is not None
    saved = recorder.arrays()
    return hashlib.sha256(saved["cows"].tobytes() + saved["cow_velocities"].tobytes()
                          + saved["robots"].tobytes()).hexdigest()


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_a_threat_world_without_the_cattle_keys_moves_as_before_they_existed(name):
    assert trajectory_hash(old_world(name)) == BEFORE[name]


@pytest.mark.parametrize("name", ["schwager-contact", "mixed-paper"])
def test_the_cattle_keys_at_their_defaults_are_the_world_without_them(name):
    given = old_world(name, radius_sd=0.0, edge_push=0.0, balance=False)
    assert trajectory_hash(given) == trajectory_hash(old_world(name))


def test_without_a_heading_the_zone_is_the_old_kernel_bit_for_bit():
    rng = np.random.default_rng(5)
    robots = rng.uniform(-10, 10, (6, 2))
    for x, y in rng.uniform(-10, 10, (200, 2)):
        depth, px, py, _, blind = cow_zone(x, y, 0.0, 0.0, robots, 7.0, 0.0, False, 2.0)
        assert (depth, px, py) == zone_depth(x, y, robots, 7.0) and not blind


# --- Welfare: deep flight and the blind spot -------------------------------------------------

def test_a_robot_deep_in_the_zone_counts_deep_flight_and_one_at_its_edge_does_not():
    _, _, deep = walk(one_cow((COW[0], COW[1] + 3.0), steps=5), speed=0.0)
    _, _, edge = walk(one_cow((COW[0], COW[1] + 8.0), steps=5), speed=0.0)
    assert deep["cow_deep_flight_seconds"] > 0.0
    assert edge["cow_flight_seconds"] > 0.0 and edge["cow_deep_flight_seconds"] == 0.0
