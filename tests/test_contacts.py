"""What a controller senses of the physics: contacts in bulk, blocked robots, fences nearby."""

from __future__ import annotations

import numpy as np
import pymunk.batch as batch
import pytest

from herdphys.engine.bulk import BulkReader
from herdphys.engine.contacts import _FIELDS
from herdphys.engine.sim import Simulation
from herdphys.io import plugins
from herdphys.io.loading import parse_world
from herdphys.model.state import COW, FENCE, ROBOT
from herdphys.run import run_world
from tests.conftest import ROOT, minimal_world

plugins.load(str(ROOT / "tests" / "plugins" / "drive.py"))


def robot_meets_cow(collisions: bool = True, speed: float = 1.0, **changes: object) -> dict:
    """One robot driving east at ``speed`` into a single cow 5 m ahead of it."""
    world = minimal_world(
        map={"width": 200, "height": 200},
        time={"dt": 1.0, "duration": 30},
        physics={"collisions": collisions},
        herd={"positions": [[105, 100]], "model": {"noise_var": 0.0}},
        robots={"positions": [[100, 100]]},
        controller={"method": "drive", "velocity": [speed, 0.0]},
    )
    world.update(changes)
    return world


def test_contacts_are_empty_in_paper_mode_and_everything_else_still_works():
    sim = Simulation(parse_world(robot_meets_cow(collisions=False), "paper"))
    for _ in range(10):
        sim.step()
        assert len(sim.state.contacts) == 0
    assert not sim.state.blocked.any()
    np.testing.assert_array_equal(sim.state.commands, [[1.0, 0.0]])
    assert sim.state.geometry is sim.geometry


def test_a_robot_that_drives_into_a_cow_senses_the_contact_once_new_with_its_normal():
    sim = Simulation(parse_world(robot_meets_cow(), "contact"))
    seen = []
    for _ in range(12):
        sim.step()
        c = sim.state.contacts
        if len(c):
            seen.append((c.kind_a[0], c.kind_b[0], c.a[0], c.b[0], bool(c.new[0]),
                         c.normal[0].copy(), c.impulse[0].copy()))
    assert seen, "the robot never touched the cow"
    kind_a, kind_b, cow, robot, new, normal, impulse = seen[0]
    assert (kind_a, kind_b, cow, robot) == (COW, ROBOT, 0, 0)     # ordered cow < robot
    assert new and not any(s[4] for s in seen[1:])                 # new only when it begins
    np.testing.assert_allclose(normal, [-1.0, 0.0], atol=0.05)   # from the cow (east) to the robot
    assert impulse[0] < 0.0          # the robot, pushing east, is pushed back west by the cow


def test_a_robot_pushing_a_fence_is_blocked_and_its_achieved_velocity_shows_it():
    raw = robot_meets_cow(herd={"positions": [[20, 20]], "model": {"noise_var": 0.0}},
                          fences=[{"polyline": [[103, 50], [103, 150]], "thickness": 0.2}])
    sim = Simulation(parse_world(raw, "fence"))
    for _ in range(20):
        sim.step()
    state = sim.state
    assert state.blocked[0] and state.blocked_seconds[0] >= 10
    assert abs(state.robot_velocities[0, 0]) < 0.05          # commanded 1 m/s east
    np.testing.assert_array_equal(state.commands[0], [1.0, 0.0])
    fence = state.robot_fence
    assert fence.fence[0] == 0 and fence.gaps[0] == pytest.approx(0.0, abs=0.05)
    np.testing.assert_allclose(fence.normals[0], [-1.0, 0.0], atol=1e-6)  # fence -> robot
    np.testing.assert_allclose(fence.points[0], [103.0, state.robots[0, 1]], atol=1e-6)
    c = state.contacts
    assert (c.kind_a[0], c.kind_b[0]) == (ROBOT, FENCE)


def test_the_nearest_fence_is_known_in_paper_mode_too():
    raw = robot_meets_cow(collisions=False,
                          fences=[{"polyline": [[110, 50], [110, 150]], "thickness": 0.4}])
    sim = Simulation(parse_world(raw, "fence"))
    gap = sim.state.robot_fence.gaps[0]
    assert gap == pytest.approx(10.0 - 0.2 - 0.5)       # centre line - half thickness - radius


def test_a_fast_approach_is_a_strike_and_a_slow_one_is_only_a_contact():
    fast = run_world(parse_world(robot_meets_cow(speed=1.0), "fast")).metrics
    slow = run_world(parse_world(robot_meets_cow(speed=0.2), "slow")).metrics
    assert fast["robot_cow_contacts"] == 1 and fast["robot_cow_strikes"] == 1
    assert slow["robot_cow_contacts"] == 1 and slow["robot_cow_strikes"] == 0
    # The impact impulse of an inelastic hit: reduced mass (1 * 1 / 2) times closing speed.
    assert fast["robot_cow_impulse_max"] == pytest.approx(0.5 * 1.0, rel=0.1)
    assert fast["robot_cow_impulse_total"] > 0.0


def test_contact_metrics_are_zero_in_paper_mode():
    m = run_world(parse_world(robot_meets_cow(collisions=False), "paper")).metrics
    for key in ("robot_cow_contacts", "robot_cow_strikes", "robot_cow_impulse_max",
                "robot_cow_impulse_total", "robot_fence_contacts", "cow_fence_seconds",
                "leader_blocked_seconds"):
        assert m[key] == 0, key


def test_a_leader_blocked_by_a_fence_is_counted_and_so_is_its_contact_with_the_fence():
    raw = robot_meets_cow(herd={"positions": [[20, 20]], "model": {"noise_var": 0.0}},
                          fences=[{"polyline": [[103, 50], [103, 150]], "thickness": 0.2}])
    m = run_world(parse_world(raw, "fence")).metrics
    assert m["robot_fence_contacts"] == 1
    assert 20 <= m["leader_blocked_seconds"] <= 30


def test_a_cow_pressed_against_a_fence_counts_cow_seconds_of_fence_contact():
    raw = robot_meets_cow(herd={"positions": [[105.1, 100]], "model": {"noise_var": 0.0}},
                          robots={"positions": [[110, 100]]},
                          fences=[{"polyline": [[106, 50], [106, 150]], "thickness": 0.2}],
                          controller={"method": "drive", "velocity": [0.0, 0.0]})
    m = run_world(parse_world(raw, "pressed")).metrics     # the cow is drawn to the robot
    assert 25 <= m["cow_fence_seconds"] <= 30


def test_the_rigid_formation_keeps_its_slots_in_free_space():
    raw = minimal_world(robots={"count": 4, "start": {"center": [100, 100], "radius": 3}},
                        controller={"method": "drive", "velocity": [0.3, 0.0]})
    m = run_world(parse_world(raw, "free")).metrics
    # Every robot gets the same command, so the followers stay exactly in their slots.
    assert m["formation_error_mean"] == pytest.approx(0.0, abs=1e-9)


def test_the_bulk_reader_reads_what_pymunk_batch_reads():
    raw = minimal_world(physics={"collisions": True}, time={"dt": 1.0, "duration": 50},
                        herd={"count": 30, "start": {"center": [100, 100], "radius": 6},
                              "spacing": 1.5},
                        robots={"count": 5, "start": {"center": [100, 100], "radius": 1.5}})
    sim = Simulation(parse_world(raw, "packed"))
    for _ in range(30):
        sim.step()
    reader = BulkReader(sim.space, _FIELDS)
    for _ in range(3):      # reading again reuses pymunk's buffer
        ints, floats = reader.read()
    buf = batch.Buffer()
    batch.get_space_arbiters(sim.space, _FIELDS, buf)
    layout = batch.get_arbiter_layout(_FIELDS)
    want_i = np.frombuffer(buf.int_buf(), dtype=np.int64).reshape(-1, layout.int_stride)
    want_f = np.frombuffer(buf.float_buf()).reshape(-1, layout.float_stride)
    assert len(want_i) >= 3
    np.testing.assert_array_equal(ints, want_i)
    np.testing.assert_array_equal(floats, want_f)


def test_contacts_come_in_pair_order_whatever_order_pymunk_gives_the_arbiters():
    """pymunk's arbiter order follows memory addresses; the sensor's order is its own."""
    from herdphys.engine import contacts as sensor_module

    world = parse_world(minimal_world(          # followers crowding the robot that leads them
        physics={"collisions": True}, time={"dt": 1.0, "duration": 400},
        herd={"count": 30, "start": {"center": [100, 100], "radius": 12},
              "model": {"kind": "strombom"}, "robots_as": {"mixed": {"followers": 1.0}}},
        robots={"count": 1, "start": {"center": [85, 100], "radius": 0}},
        map={"width": 300, "height": 200}, goal={"center": [280, 100], "radius": 10},
        controller={"method": "lead_herd"}), "crowd")
    sim = Simulation(world)
    while len(sim.state.contacts) < 6 and sim.state.step < 400:
        sim.step()
    sensor = sim.regime._sensor
    raw_ints, raw_floats = (np.array(x) for x in sensor._reader.read())
    assert (raw_ints[:, sensor._iparams[sensor_module.I_COLS + 2]] > 0).sum() >= 6

    def hand_over(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ints = np.zeros_like(sensor.contacts._ints)
        floats = np.zeros_like(sensor.contacts._floats)
        events, tally = np.zeros(sensor_module.N_EVENTS), np.zeros(1, dtype=np.int64)
        assert sensor_module.read_pairs(
            raw_ints[rows], raw_floats[rows], sensor._bodies, sensor._iparams.copy(), ints,
            floats, sensor._keys.copy(), sensor._cow_stamp.copy(), events, tally, 0, 0, 0.0)
        return ints[: tally[0]], floats[: tally[0]], events

    ints, floats, events = hand_over(np.arange(len(raw_ints)))
    keys = [tuple(row) for row in ints[:, [2, 0, 3, 1]]]       # kind a, a, kind b, b
    assert keys == sorted(keys)
    for seed in range(3):
        shuffled = np.random.default_rng(seed).permutation(len(raw_ints))
        other_ints, other_floats, other_events = hand_over(shuffled)
        assert np.array_equal(other_ints, ints)
        assert np.array_equal(other_floats, floats)
        assert np.array_equal(other_events, events)      # the push, summed in that order
