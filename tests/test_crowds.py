"""Among cows that press in: ``gentle`` keeps a robot's progress while it closes on no touching
cow, and the strikes a robot commanded are told from those the herd shoved it into."""

from __future__ import annotations

import math

import numpy as np
import pytest

from herdphys.controllers.layers.gentle import Gentle, closest_allowed
from herdphys.engine.sim import Simulation
from herdphys.io import plugins
from herdphys.io.loading import parse_world
from herdphys.run import run_world
from tests.conftest import ROOT, minimal_world

plugins.load(str(ROOT / "tests" / "plugins" / "drive.py"))

CONTACT = 0.75 + 0.5          # a cow's radius plus a robot's: the centre distance at touch
TOUCH_SPEED = 0.15            # gentle's default


def robot_amid(cows: list[tuple[float, float]], velocity: tuple[float, float] = (1.0, 0.0),
               **gentle: object) -> tuple[Simulation, Gentle]:
    """A robot at (100, 100) commanded ``velocity``, with cows at the given (bearing in
    degrees, surface gap in m) about it, standing; gentle on it."""
    positions = [[100 + (CONTACT + gap) * math.cos(math.radians(bearing)),
                  100 + (CONTACT + gap) * math.sin(math.radians(bearing))]
                 for bearing, gap in cows]
    raw = minimal_world(
        physics={"collisions": True},
        herd={"positions": positions, "model": {"noise_var": 0.0}},
        robots={"positions": [[100, 100]]},
        controller={"method": "drive", "velocity": list(velocity),
                    "collision_aware": [{"name": "gentle", **gentle}]})
    sim = Simulation(parse_world(raw, "amid"))
    layer = sim.controller.layers[0]           # type: ignore[attr-defined]
    assert isinstance(layer, Gentle)
    return sim, layer


def adjusted(sim: Simulation, layer: Gentle, velocity: tuple[float, float]) -> np.ndarray:
    commands = np.array([velocity], dtype=float)
    layer.adjust(sim.state, commands)
    return commands[0]


def closing_on(sim: Simulation, u: np.ndarray) -> np.ndarray:
    """The command's speed toward each cow."""
    d = sim.state.cows - sim.state.robots[0]
    return (d / np.hypot(d[:, 0], d[:, 1])[:, None]) @ u


def test_between_two_touching_cows_ahead_a_robot_goes_straight_on_as_fast_as_both_allow():
    # Cows touching it 50 degrees either side of its way: the most it may make toward either
    # is the touch speed, so straight ahead it may make touch_speed / cos 50.
    sim, layer = robot_amid([(50, 0.0), (-50, 0.0)])
    u = adjusted(sim, layer, (1.0, 0.0))
    assert u[1] == pytest.approx(0.0, abs=1e-9)                 # not turned aside
    assert u[0] == pytest.approx(TOUCH_SPEED / math.cos(math.radians(50)), rel=1e-6)
    assert closing_on(sim, u).max() <= TOUCH_SPEED + 1e-9


def test_amid_cows_the_command_keeps_most_progress_and_closes_on_no_cow_too_fast():
    # A crowd: touching cows ahead-left, right and behind, nearer and farther ones ahead.
    cows = [(30, 0.0), (-80, 0.0), (170, 0.0), (-20, 0.6), (5, 2.0), (60, 1.2)]
    sim, layer = robot_amid(cows)
    asked = np.array([1.5, 0.0])
    u = adjusted(sim, layer, (1.5, 0.0))
    # Every bound holds: toward a touching cow no faster than the touch speed, toward the
    # others no faster than the braking curve allows (all at least the touch speed).
    toward = closing_on(sim, u)
    touching = np.array([gap == 0.0 for _, gap in cows])
    assert toward[touching].max() <= TOUCH_SPEED + 1e-9
    # It is the best such command: no allowed command (on a fine grid, within the asked
    # speed) loses less progress, with sideways change weighted by gentle's `sideways`.
    bounds = np.array([layer_bound(sim, layer, j) for j in range(len(cows))])
    assert np.all(toward <= bounds + 1e-9)

    def cost(v: np.ndarray) -> np.ndarray:
        return (v[..., 0] - asked[0]) ** 2 + 0.25 * v[..., 1] ** 2

    g = np.linspace(-1.5, 1.5, 601)
    grid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    grid = grid[np.hypot(grid[:, 0], grid[:, 1]) <= 1.5]
    d = sim.state.cows - sim.state.robots[0]
    d = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    allowed = np.all(grid @ d.T <= bounds + 1e-12, axis=1)
    assert cost(u) <= cost(grid[allowed]).min() + 1e-9
    assert u[0] > 0.2                             # still under way


def layer_bound(sim: Simulation, layer: Gentle, j: int) -> float:
    """The speed gentle allows toward standing cow j (the module's braking curve)."""
    d = sim.state.cows[j] - sim.state.robots[0]
    gap = max(float(np.hypot(d[0], d[1])) - CONTACT, 0.0)
    b, dt, ts = layer.braking, layer.dt, layer.touch_speed
    return max(ts, -b * dt + math.sqrt((b * dt) ** 2 + ts ** 2 + 2 * b * gap))


def test_away_from_cows_and_away_from_every_cow_the_command_is_untouched():
    sim, layer = robot_amid([(0, 3.0)])
    np.testing.assert_array_equal(adjusted(sim, layer, (0.2, 0.1)), [0.2, 0.1])  # slow
    np.testing.assert_array_equal(adjusted(sim, layer, (-1.5, 0.3)), [-1.5, 0.3])  # away


def test_a_robot_already_closing_too_fast_is_asked_to_brake_below_the_bound():
    sim, layer = robot_amid([(0, 0.3)])          # a cow 0.3 m ahead
    still = adjusted(sim, layer, (1.0, 0.0))
    sim.state.robot_velocities[0] = (0.8, 0.0)   # already closing at 0.8 m/s
    moving = adjusted(sim, layer, (1.0, 0.0))
    assert still[0] > TOUCH_SPEED                  # from standing it may close at the bound
    assert moving[0] == pytest.approx(max(2 * still[0] - 0.8, 0.0), abs=1e-9)
    assert moving[0] < still[0]


def test_the_nearest_allowed_point_is_exact_for_any_set_of_half_planes():
    rng = np.random.default_rng(4)
    buf = np.zeros((4, 20))
    g = np.linspace(-4, 4, 401)
    grid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    for _ in range(40):
        k = int(rng.integers(1, 9))
        angles = rng.uniform(0, 2 * math.pi, k)
        normals = np.stack([np.cos(angles), np.sin(angles)], axis=1) * rng.uniform(0.3, 2, (k, 1))
        bounds = rng.uniform(0.0, 1.0, k)
        target = rng.uniform(-2, 2, 2)
        x, y = closest_allowed(normals, bounds, k, target[0], target[1], buf)
        assert np.all(normals @ [x, y] <= bounds + 1e-9)
        ok = np.all(grid @ normals.T <= bounds + 1e-12, axis=1)
        best = np.hypot(*(grid[ok] - target).T).min()
        assert math.hypot(x - target[0], y - target[1]) <= best + 1e-9


def shoved(command: tuple[float, float], cow_a_speed: float) -> dict:
    """A robot between two standing cows 0.1 m off either side, commanded ``command``; the
    west cow is thrown at it at ``cow_a_speed`` m/s east."""
    raw = minimal_world(
        physics={"collisions": True}, time={"dt": 1.0, "duration": 3},
        herd={"positions": [[100 - CONTACT - 0.1, 100], [100 + CONTACT + 0.1, 100]],
              "model": {"noise_var": 0.0}},
        robots={"positions": [[100, 100]]},
        controller={"method": "drive", "velocity": list(command)})
    world = parse_world(raw, "shoved")
    sim = Simulation(world)
    sim.regime.bodies.cows[0].velocity = (cow_a_speed, 0.0)
    return run_world(world, record=False, simulation=sim).metrics


def test_a_robot_the_herd_shoves_onto_a_cow_strikes_it_but_did_not_command_it():
    m = shoved((0.0, 0.0), 2.0)                 # standing, hit from the west
    assert m["robot_cow_strikes"] == 1 and m["robot_cow_strikes_commanded"] == 0


def test_a_robot_that_drives_into_a_cow_commanded_its_strike():
    m = shoved((1.0, 0.0), 0.0)                 # driving east into the east cow
    assert m["robot_cow_strikes"] == 1 and m["robot_cow_strikes_commanded"] == 1


def test_gentle_on_the_followers_only_leaves_the_leaders_command_to_the_method():
    # Two robots, each with a cow touching it dead ahead: with `applies_to: followers` the
    # leader (robot 0) keeps the method's command, the follower is held to the touch speed;
    # with the default both are.
    robots = [[100.0, 100.0], [100.0, 120.0]]
    cows = [[r[0] + CONTACT, r[1]] for r in robots]

    def commands(**gentle: object) -> np.ndarray:
        raw = minimal_world(
            physics={"collisions": True},
            herd={"positions": cows, "model": {"noise_var": 0.0}},
            robots={"positions": robots},
            controller={"method": "drive", "velocity": [1.0, 0.0],
                        "collision_aware": [{"name": "gentle", **gentle}]})
        sim = Simulation(parse_world(raw, "two"))
        layer = sim.controller.layers[0]           # type: ignore[attr-defined]
        out = np.ones((2, 2)) * [1.0, 0.0]
        layer.adjust(sim.state, out)
        return out

    both = commands()
    np.testing.assert_allclose(both[:, 0], TOUCH_SPEED, rtol=1e-9)
    followers = commands(applies_to="followers")
    np.testing.assert_array_equal(followers[0], [1.0, 0.0])
    np.testing.assert_allclose(followers[1], both[1], rtol=1e-12)
