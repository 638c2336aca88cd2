"""Where the stockman stands, decided on states built by hand, and that it moves cattle; the
target run's numbers (the paper's map, 5 seeds) are tools/studies/stockman_target.py's."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from herdphys.controllers.stockman import (
    COLLECT,
    DRIVE,
    ROUND,
    Stockman,
    edge_distance,
    forward_push,
)
from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.run import run_world
from tests.conftest import minimal_world

GOAL = (180.0, 100.0)
CATTLE = {"threat": {"radius": 10.0, "balance": True}}


def simulation(robots: list[list[float]], controller: dict[str, Any] | None = None,
               robots_as: Any = CATTLE, cows: int = 12, **sections: Any) -> Simulation:
    raw = minimal_world(
        herd={"count": cows, "start": {"center": [100, 100], "radius": 6},
              "robots_as": robots_as},
        robots={"positions": robots}, goal={"center": list(GOAL), "radius": 10},
        controller={"method": "stockman", **(controller or {})}, **sections)
    return Simulation(parse_world(raw, "stockman"))


def stockman(sim: Simulation) -> Stockman:
    controller = getattr(sim.controller, "base", sim.controller)
    assert isinstance(controller, Stockman)
    return controller


def place(sim: Simulation, cows: np.ndarray, robots: np.ndarray) -> None:
    sim.state.cows[:] = cows
    sim.state.robots[:] = robots
    sim.state.herd_center[:] = cows.mean(axis=0)


def compact_herd(count: int = 12) -> np.ndarray:
    angles = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    return np.column_stack([100 + 3 * np.cos(angles), 100 + 3 * np.sin(angles)])


def three_robots() -> list[list[float]]:
    return [[70.0, 95.0], [70.0, 100.0], [70.0, 105.0]]


def test_robots_stand_behind_a_standing_herd_inside_its_zone_and_no_nearer_than_the_edge():
    sim = simulation(three_robots())
    cows = compact_herd()
    place(sim, cows, np.array(three_robots()))
    c = stockman(sim)
    c.reset(sim.state)
    c.aim(sim.state)
    assert (c.modes == DRIVE).all()
    pressure = c.spec.pressure
    assert c.depth == pytest.approx(pressure)        # the herd stands: full pressure
    nearest = np.array([np.hypot(*(cows - aim).T).min() for aim in c.aims])
    assert (nearest < 10.0).all() and (nearest > 10.0 * (1 - pressure) - 1e-9).all()
    assert (c.aims[:, 0] < cows[:, 0].min()).all()   # all behind the herd, opposite the goal


def test_pressure_is_released_when_the_herd_moves_as_fast_as_wanted():
    sim = simulation(three_robots())
    cows = compact_herd()
    place(sim, cows, np.array(three_robots()))
    c = stockman(sim)
    c.reset(sim.state)
    for _ in range(200):                             # the herd walks to the goal at 0.25 m/s
        cows = cows + np.array([0.25, 0.0])
        place(sim, cows, np.array(three_robots()))
        c.aim(sim.state)
    assert c.depth == 0.0
    nearest = np.array([np.hypot(*(cows - aim).T).min() for aim in c.aims])
    assert (nearest >= 10.0 - 1e-9).all()            # at the zone's edge, not in it


def test_a_herd_heading_off_its_line_is_pressed_from_the_flank_outside_the_turn():
    sim = simulation([[70.0, 100.0]], {"sweep_period": 1e9})
    cows = compact_herd()
    c = stockman(sim)
    place(sim, cows, np.array([[70.0, 100.0]]))
    c.reset(sim.state)
    for _ in range(200):                             # walking north-east, the goal is east
        cows = cows + np.array([0.1, 0.1])
        place(sim, cows, np.array([[70.0, 100.0]]))
        c.aim(sim.state)
    g = cows.mean(axis=0)
    assert c.aims[0, 1] > g[1] + 5.0                 # from the north: turned south, to B


def test_a_stray_is_collected_from_beyond_it_no_deeper_than_half_its_zone():
    sim = simulation(three_robots())
    cows = compact_herd()
    cows[4] = (100.0, 150.0)
    place(sim, cows, np.array(three_robots()))
    c = stockman(sim)
    c.reset(sim.state)
    c.aim(sim.state)
    assert np.count_nonzero(c.modes == COLLECT) == 1
    k = int(np.flatnonzero(c.modes == COLLECT)[0])
    g = cows.mean(axis=0)
    away = (cows[4] - g) / np.linalg.norm(cows[4] - g)
    assert c.aims[k] == pytest.approx(cows[4] + 10.0 * (1 - min(c.depth, 0.5)) * away)


def test_a_robot_on_the_far_side_goes_round_the_herd_outside_every_zone():
    sim = simulation([[130.0, 100.0]])                # between the herd and the goal
    cows = compact_herd()
    robot = np.array([[130.0, 100.0]])
    place(sim, cows, robot)
    c = stockman(sim)
    c.reset(sim.state)
    out = np.zeros((1, 2))
    closest = math.inf
    went_round = False
    for _ in range(300):
        c.command(sim.state, out)
        if c.modes[0] == ROUND:
            went_round = True
            closest = min(closest, float(np.hypot(*(cows - robot[0]).T).min()))
        robot = robot + out
        place(sim, cows, robot)
    assert went_round and closest > 10.0              # never inside a cow's zone
    assert robot[0, 0] < cows[:, 0].min()             # and it ends behind the herd


def test_it_reads_the_herds_mean_radius_from_the_world_not_each_cows():
    spread = {"threat": {"radius": 10.0, "radius_sd": 3.0, "balance": True}}
    sim = simulation(three_robots(), robots_as=spread)
    assert not (sim.perception.radii == 10.0).all()
    assert stockman(sim).R == 10.0
    assert stockman(simulation(three_robots(), robots_as="member")).R > 0.0


@pytest.mark.parametrize("robots", [[[80.0, 100.0]], three_robots()], ids=["one", "three"])
def test_one_robot_or_several_move_cattle_toward_the_goal(robots):
    # A quiet herd: the paper's noise moves a 12-cow herd's centre by some 12 m over such a
    # run, as much as one robot's pressure does; the target run (tools/studies/stockman_target.py)
    # has the paper's.
    world = parse_world(minimal_world(
        herd={"count": 12, "start": {"center": [100, 100], "radius": 6}, "robots_as": CATTLE,
              "model": {"noise_var": 0.003}},
        robots={"positions": robots}, goal={"center": list(GOAL), "radius": 10},
        controller={"method": "stockman"}, time={"dt": 1.0, "duration": 1000}), "drive")
    start = np.array([100.0, 100.0])
    sim = Simulation(world)
    run_world(world, simulation=sim, record=False)
    gained = sim.state.herd_center - start
    assert gained[0] > 25.0 and abs(gained[1]) < 0.5 * gained[0]


def test_it_runs_under_the_collision_aware_layers_in_contact_mode():
    world = parse_world(minimal_world(
        herd={"count": 12, "start": {"center": [100, 100], "radius": 6}, "robots_as": CATTLE},
        physics={"collisions": True},
        robots={"positions": three_robots()}, goal={"center": list(GOAL), "radius": 10},
        controller={"method": "stockman", "collision_aware": ["gentle", "unblock"]},
        time={"dt": 1.0, "duration": 200}), "layers")
    result = run_world(world, record=False)
    assert result.error is None
    assert result.metrics["mean_pressure"] > 0.0


def test_it_drives_toward_the_paths_next_waypoint_not_straight_at_the_goal():
    sim = simulation(three_robots(), path={"waypoints": [[100, 100], [100, 180], [180, 180]],
                                           "bound": 20})
    cows = compact_herd()
    place(sim, cows, np.array(three_robots()))
    c = stockman(sim)
    c.reset(sim.state)
    c.aim(sim.state)
    assert (c.aims[:, 1] < cows[:, 1].min()).all()   # from the south: the path goes north


@pytest.mark.parametrize(("robots", "radius", "cows", "chooses"), [
    (1, 10.0, 30, True),      # a lone robot's share is the whole arc, six zones wide
    (5, 10.0, 30, False),     # five robots' shares are narrower than a zone: they sweep
    (5, 5.0, 30, True),       # zones small against the herd: the sweep would press few cows
    (5, 2.0, 30, False),      # half a 2 m zone is within touching: no place keeps off the cows
], ids=["one-robot", "five-robots", "five-robots-5m", "five-robots-2m"])
def test_a_robot_chooses_its_place_where_its_share_of_the_arc_is_wider_than_a_zone(
        robots, radius, cows, chooses):
    positions = [[60.0, 80.0 + 10.0 * k] for k in range(robots)]
    sim = simulation(positions, robots_as={"threat": {"radius": radius, "balance": True}},
                     cows=cows)
    assert stockman(sim).choose is chooses


def test_a_herd_that_takes_the_robots_as_members_is_never_worked_by_choosing():
    assert stockman(simulation([[70.0, 100.0]], robots_as="member")).choose is False


def test_a_lone_robot_works_the_herds_body_not_a_straggler_behind_it():
    # Ten cows close together and one behind them off to the side (not far enough to be a
    # stray): sweeping the arc puts the robot behind the straggler half the time; choosing,
    # it stands where its zone reaches the herd's body, and no deeper than half the zone.
    sim = simulation([[60.0, 100.0]], cows=11)
    body = np.column_stack([100 + 2 * np.cos(np.arange(10)), 100 + 2 * np.sin(np.arange(10))])
    cows = np.vstack([body, [[88.0, 112.0]]])
    place(sim, cows, np.array([[60.0, 100.0]]))
    c = stockman(sim)
    c.reset(sim.state)
    c.aim(sim.state)
    assert c.choose and c.modes[0] == DRIVE
    reach = np.hypot(*(body - c.aims[0]).T)
    assert np.count_nonzero(reach < 10.0) >= 5
    assert np.hypot(*(cows - c.aims[0]).T).min() >= 5.0 - 1e-9
    assert c.aims[0, 0] < body[:, 0].min()           # behind the herd, opposite the goal


def test_edge_distance_is_where_the_nearest_cow_on_the_ray_is_gap_away():
    rel = np.array([[5.0, 0.0], [-3.0, 0.0]])
    rays = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    # Along +x the cow at 5 is 2 away at 7; along -x the cow at -3 at 5; up the +y ray no
    # cow is within 2 of it, so the place is 2 beyond the farthest along it (the centre).
    assert edge_distance(rel, rays, 2.0) == pytest.approx([7.0, 5.0, 2.0])


def test_forward_push_counts_cows_pushed_the_wrong_way_against():
    cows = np.array([[4.0, 0.0], [-4.0, 0.0], [8.0, 0.0], [-6.0, 5.0]])
    u = np.array([1.0, 0.0])
    # Behind the herd at -6: the cow at -4 (2 m: 0.8, straight ahead) and the one 5 m to
    # the side (0.5, pushed across: 0); the others beyond the 10 m zone.
    behind = forward_push(np.array([[-6.0, 0.0]]), cows, u, 10.0)
    # Among the cows at 0: the cows at 4 and 8 are pushed ahead (0.6, 0.2), the one at -4
    # back (-0.6), the one at (-6, 5) (7.8 m) back and across.
    among = forward_push(np.array([[0.0, 0.0]]), cows, u, 10.0)
    assert behind[0] == pytest.approx(0.8)
    back = (1.0 - math.hypot(6.0, 5.0) / 10.0) * 6.0 / math.hypot(6.0, 5.0)
    assert among[0] == pytest.approx(0.6 + 0.2 - 0.6 - back)


def test_one_robot_brings_a_small_loose_herd_it_did_not_choose_into_the_goal():
    # Twenty cows at the paper's noise, spread over a 10 m disc, 10 m zones, one robot
    # starting off to the side: it gets the herd 60 m into the goal's disc.
    world = parse_world(minimal_world(
        seed=4, map={"width": 300, "height": 200},
        herd={"count": 20, "start": {"center": [80, 100], "radius": 10}, "robots_as": CATTLE},
        robots={"positions": [[70.0, 60.0]]}, goal={"center": [140.0, 100.0], "radius": 10},
        controller={"method": "stockman"}, time={"dt": 1.0, "duration": 8000}), "lone")
    result = run_world(world, record=False)
    assert result.metrics["reached_goal"] is True
    assert result.metrics["cows_apart_at_end"] == 0


def test_five_robots_move_a_herd_with_small_zones_toward_the_goal():
    # 5 m zones on 30 cows: each robot chooses its place and the herd walks toward B.
    world = parse_world(minimal_world(
        seed=2, map={"width": 300, "height": 200},
        herd={"count": 30, "start": {"center": [80, 100], "radius": 15},
              "robots_as": {"threat": {"radius": 5.0, "balance": True}}},
        robots={"positions": [[50.0, 80.0 + 10.0 * k] for k in range(5)]},
        goal={"center": [250.0, 100.0], "radius": 10},
        controller={"method": "stockman"}, time={"dt": 1.0, "duration": 1500}), "small")
    sim = Simulation(world)
    start = np.array(sim.state.herd_center)
    run_world(world, simulation=sim, record=False)
    gained = sim.state.herd_center - start
    assert stockman(sim).choose
    assert gained[0] > 30.0 and abs(gained[1]) < 0.5 * gained[0]
