"""Where the shepherding controllers send their robots (collect_drive, lead_herd), decided on
states built by hand; the seed statistics are tools/studies/bench_shepherding.py's."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from herdphys.controllers.collect_drive import COLLECT, DRIVE
from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from tests.conftest import minimal_world

GOAL = (180.0, 100.0)


def simulation(controller: dict[str, Any], robots: list[list[float]], cows: int = 16,
               model: dict[str, Any] | None = None, **sections: Any) -> Simulation:
    herd: dict[str, Any] = {"count": cows, "start": {"center": [100, 100], "radius": 8}}
    if model is not None:
        herd["model"] = model
    raw = minimal_world(
        herd=herd,
        robots={"positions": robots}, goal={"center": list(GOAL), "radius": 10},
        controller={"noise": 0.0, **controller}, **sections)
    return Simulation(parse_world(raw, "shepherding"))


def place(sim: Simulation, cows: np.ndarray, robots: np.ndarray) -> None:
    """Put the bodies where a test wants them (the state is the simulation's own arrays)."""
    sim.state.cows[:] = cows
    sim.state.robots[:] = robots
    sim.state.herd_center[:] = cows.mean(axis=0)


def compact_herd(count: int = 16) -> np.ndarray:
    angles = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    return np.column_stack([100 + 3 * np.cos(angles), 100 + 3 * np.sin(angles)])


def test_a_robot_goes_behind_the_farthest_cow_when_one_has_strayed():
    sim = simulation({"method": "collect_drive"}, [[40.0, 40.0]])
    cows = compact_herd()
    cows[5] = (100.0, 160.0)                              # far beyond f(N) north of the herd
    place(sim, cows, np.array([[40.0, 40.0]]))
    c = sim.controller
    c.aim(sim.state)
    L = c.lengths
    g = cows.mean(axis=0)
    away = (cows[5] - g) / np.linalg.norm(cows[5] - g)
    assert c.modes[0] == COLLECT
    assert c.aims[0] == pytest.approx(cows[5] + L.collect_offset * away)
    assert L.spread_limit == pytest.approx(L.r_a * 16 ** (2 / 3))


def test_a_robot_goes_behind_a_gathered_herd_opposite_the_goal():
    sim = simulation({"method": "collect_drive"}, [[40.0, 40.0]])
    cows = compact_herd()
    place(sim, cows, np.array([[40.0, 40.0]]))
    c = sim.controller
    c.aim(sim.state)
    L = c.lengths
    assert c.modes[0] == DRIVE
    assert L.drive_offset == pytest.approx(L.r_a * 4.0)          # r_a sqrt(N)
    assert c.aims[0] == pytest.approx((100.0 - L.drive_offset, 100.0))   # goal due east
    out = np.zeros((1, 2))
    c.command(sim.state, out)
    heading = (c.aims[0] - (40.0, 40.0)) / np.linalg.norm(c.aims[0] - (40.0, 40.0))
    assert out[0] == pytest.approx(L.speed * heading)


def test_a_robot_near_a_cow_stops_as_the_paper_says():
    sim = simulation({"method": "collect_drive"}, [[40.0, 40.0]])
    cows = compact_herd()
    robot = cows[0] + (sim.controller.lengths.stop_distance * 0.9, 0.0)
    place(sim, cows, robot[None, :])
    out = np.ones((1, 2))
    sim.controller.command(sim.state, out)
    assert out[0] == pytest.approx((0.0, 0.0))


@pytest.mark.parametrize("method", ["collect_drive", "lead_herd"])
def test_a_robot_within_f_n_of_the_herd_centre_stops_as_the_authors_shepherd_does(method):
    # A gathered herd (radius 3 m); the robot behind it, farther than 3 r_a from every cow but
    # nearer than f(N) = r_a N^(2/3) to the centre: the 2026 code's shepherd stands there.
    sim = simulation({"method": method}, [[40.0, 40.0]])
    L = sim.controller.lengths
    assert L.stop_distance + 3.0 < 0.5 * (L.stop_distance + 3.0 + L.spread_limit)
    gap = 0.5 * (L.stop_distance + 3.0 + L.spread_limit)      # between the two limits
    robot = np.array([[100.0 - gap, 100.0]])
    place(sim, compact_herd(), robot)
    sim.controller.reset(sim.state)
    out = np.ones((1, 2))
    sim.controller.command(sim.state, out)
    assert out[0] == pytest.approx((0.0, 0.0))
    assert sim.controller.telemetry[1] == 1.0                 # stopped
    # Just outside f(N) it walks on toward its driving point (r_a sqrt(N) behind, inside f(N)).
    place(sim, compact_herd(), np.array([[100.0 - 1.05 * L.spread_limit, 100.0]]))
    sim.controller.command(sim.state, out)
    assert out[0, 0] == pytest.approx(L.speed)


@pytest.mark.parametrize("method", ["collect_drive", "lead_herd"])
def test_stop_near_center_false_stops_only_near_a_cow_as_the_2014_paper_writes(method):
    sim = simulation({"method": method, "stop_near_center": False}, [[40.0, 40.0]])
    L = sim.controller.lengths
    gap = 0.5 * (L.stop_distance + 3.0 + L.spread_limit)
    place(sim, compact_herd(), np.array([[100.0 - gap, 100.0]]))
    sim.controller.reset(sim.state)
    out = np.zeros((1, 2))
    sim.controller.command(sim.state, out)
    assert out[0, 0] > 0.0                                    # on to r_a sqrt(N) behind
    assert sim.controller.telemetry[1] == 0.0


def test_lead_herd_stops_within_f_n_of_the_cows_still_out_for_their_own_count():
    # 8 of 16 cows delivered: f(N) and the centre are the 8 still out's (the 2026 code's
    # shrinking N), so a robot stands nearer the herd than the whole herd's f(N) would allow.
    sim = simulation({"method": "lead_herd"}, [[40.0, 40.0]])
    c = sim.controller
    cows = compact_herd()
    cows[8:] += np.subtract(GOAL, (100.0, 100.0))            # delivered
    whole, out_only = c.lengths.spread_limit, c.lengths_for(8).spread_limit
    assert out_only < whole
    still_out = cows[:8].mean(axis=0)
    robot = still_out - (0.5 * (whole + out_only), 0.0)
    # Nearer the cows still out than the whole herd's f(N), farther than their own f(N).
    place(sim, cows, robot[None, :])
    c.reset(sim.state)
    out = np.zeros((1, 2))
    c.command(sim.state, out)
    assert out[0, 0] > 0.0                                    # outside the 8's f(N): it walks


def test_the_lead_only_robot_seeks_the_herd_centre_but_stops_half_a_follow_radius_short():
    sim = simulation({"method": "lead_herd", "strategy": "lead"}, [[40.0, 40.0]])
    c = sim.controller
    cows = 100.0 + 3.0 * (compact_herd() - 100.0)             # a ring of 9 m: none near G
    place(sim, cows, np.array([[100.0 - c.follow - 0.1, 100.0]]))   # nobody within follow
    c.reset(sim.state)
    out = np.zeros((1, 2))
    c.command(sim.state, out)
    assert not c.leading
    assert c.aims[0] == pytest.approx((100.0 - 0.5 * c.follow, 100.0))
    to_aim = 0.5 * c.follow + 0.1
    assert out[0] == pytest.approx((min(c.lengths.speed, to_aim), 0.0))   # never past it
    place(sim, cows, np.array([[100.0 - 0.4 * c.follow, 100.0]]))
    c.command(sim.state, out)
    assert out[0] == pytest.approx((0.0, 0.0))                # near enough: it stands


def test_on_a_path_the_herd_is_driven_toward_the_path_ahead_not_straight_at_the_goal():
    sim = simulation({"method": "collect_drive"}, [[40.0, 40.0]],
                     path={"waypoints": [[100, 100], [100, 170], [180, 170], [180, 100]],
                           "bound": 10})
    cows = compact_herd()
    place(sim, cows, np.array([[40.0, 40.0]]))
    c = sim.controller
    c.reset(sim.state)
    c.aim(sim.state)
    # The path leaves north first, so the drive point is south of the herd, not west.
    assert c.aims[0][1] < 100.0 - 0.9 * c.lengths.drive_offset
    assert c.aims[0][0] == pytest.approx(100.0, abs=1.0)


def test_several_robots_close_the_herds_back_on_an_arc_and_collect_in_their_own_sectors():
    robots = np.array([[40.0, 60.0], [40.0, 100.0], [40.0, 140.0]])
    sim = simulation({"method": "collect_drive", "flank": 90.0}, robots.tolist())
    cows = compact_herd()
    place(sim, cows, robots)
    c = sim.controller
    c.aim(sim.state)
    assert list(c.modes) == [DRIVE] * 3
    gaps = np.linalg.norm(c.aims - (100.0, 100.0), axis=1)
    assert gaps == pytest.approx([c.lengths.drive_offset] * 3)
    assert np.all(c.aims[:, 0] < 100.0)                       # all behind (west of) the herd
    # Each robot takes the slot on its own side: south to south, north to north.
    assert c.aims[0, 1] < 100.0 - 1.0 and c.aims[2, 1] > 100.0 + 1.0
    assert c.aims[1, 1] == pytest.approx(100.0)
    # A stray ahead of the herd (east, toward the goal) is in the sector opposite "behind":
    # robot 1 of 3 owns [60, 180) degrees from behind, so one robot collects, two drive.
    cows[3] = (170.0, 110.0)
    place(sim, cows, robots)
    c.aim(sim.state)
    assert sorted(c.modes) == [COLLECT, DRIVE, DRIVE]


def test_lead_herd_leads_toward_the_goal_while_a_cow_is_at_the_robot():
    sim = simulation({"method": "lead_herd"}, [[90.0, 100.0]])
    cows = compact_herd()
    cows[0] = (91.0, 100.0)                                   # a follower at the robot
    place(sim, cows, np.array([[90.0, 100.0]]))
    sim.controller.reset(sim.state)
    out = np.zeros((1, 2))
    sim.controller.command(sim.state, out)
    assert sim.controller.leading
    assert out[0, 0] > 0.0 and abs(out[0, 1]) < 1e-9           # east, to the goal


def test_lead_herd_herds_when_nobody_follows():
    sim = simulation({"method": "lead_herd"}, [[40.0, 40.0]])
    cows = compact_herd()
    place(sim, cows, np.array([[40.0, 40.0]]))
    sim.controller.reset(sim.state)
    out = np.zeros((1, 2))
    sim.controller.command(sim.state, out)
    assert not sim.controller.leading
    assert sim.controller.aims[0] == pytest.approx((100.0 - sim.controller.lengths.drive_offset,
                                                    100.0))


def test_cows_already_in_the_goal_are_delivered_and_follow_no_more():
    sim = simulation({"method": "lead_herd"}, [[178.0, 100.0]])
    cows = compact_herd()
    cows[0] = (179.0, 100.0)                                  # at the robot, inside the goal
    place(sim, cows, np.array([[178.0, 100.0]]))
    sim.controller.reset(sim.state)
    sim.controller.command(sim.state, np.zeros((1, 2)))
    assert not sim.controller.leading


@pytest.mark.parametrize("method", ["collect_drive", "lead_herd"])
def test_gentle_stacks_on_the_shepherds_in_contact_mode(method):
    sim = simulation({"method": method, "collision_aware": ["gentle"]},
                     [[60.0, 100.0], [60.0, 106.0]], physics={"collisions": True})
    for _ in range(30):
        sim.step()
    assert "gentle_limited" in sim.controller.telemetry_names
    assert np.all(np.isfinite(sim.state.robots))
    assert np.linalg.norm(sim.state.robots[0] - (60.0, 100.0)) > 5.0     # it moved


def delivered_herd_by_the_robot(stray: tuple[float, float], model: dict[str, Any] | None = None
                                ) -> tuple[Simulation, np.ndarray]:
    """15 cows delivered (each has stood in the goal) now round a robot just outside it, and
    one cow that never was in, at ``stray``; the robot's command for that state."""
    robot = np.array([[192.0, 100.0]])
    sim = simulation({"method": "lead_herd"}, robot.tolist(), model=model)
    cows = compact_herd()
    cows[:15] += np.subtract(GOAL, (100.0, 100.0))          # in the goal: delivered
    cows[15] = stray
    place(sim, cows, robot)
    sim.controller.reset(sim.state)
    sim.controller.command(sim.state, np.zeros((1, 2)))
    cows[:15] += robot[0] - np.asarray(GOAL)                # walked out after the robot
    place(sim, cows, robot)
    out = np.zeros((1, 2))
    sim.controller.command(sim.state, out)
    return sim, out


def test_lead_herd_keeps_its_delivered_followers_in_when_the_strays_cannot_keep_the_centre_out():
    sim, out = delivered_herd_by_the_robot((150.0, 100.0))    # pulls the centre 1.9 m
    assert sim.controller.leading
    assert out[0, 0] < 0.0 and abs(out[0, 1]) < 1e-9          # west, to the goal's centre


def test_lead_herd_fetches_strays_far_enough_to_keep_the_herd_centre_off_the_goal():
    sim, _ = delivered_herd_by_the_robot((40.0, 100.0))       # pulls it 8.75 m, over 5
    assert not sim.controller.leading
    assert sim.controller.aims[0][0] < 40.0                   # behind the stray, away from B


def test_lead_herd_never_holds_cows_that_have_left_the_herd():
    # The 2026 code's removal: delivered sheep stand where they are and cannot follow.
    sim, _ = delivered_herd_by_the_robot((150.0, 100.0),
                                         model={"kind": "strombom", "delivered": "leave"})
    assert not sim.controller.leading
