"""Unicycle robots: the tracking layer follows commanded velocities, paper mode moves a unicycle
by the exact kinematic update, the limits hold, terrain caps speeds, headings are recorded."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pytest
from pydantic import Field

from herdphys.controllers.base import Controller, register
from herdphys.controllers.tracking import PathFollower
from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.io.record import load_trajectory
from herdphys.model.geometry import Path
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from herdphys.schema.world import ControllerSpec, Positive, Vec2

PAPER_PATH = [[50.0, 50.0], [240.0, 50.0], [240.0, 240.0], [430.0, 240.0], [550.0, 340.0]]


class ReferenceSpec(ControllerSpec):
    method: Literal["follow_reference"] = "follow_reference"
    kind: Literal["line", "circle", "path", "constant"] = "line"
    speed: Positive = 0.5
    start: Vec2 = (10.0, 10.0)
    radius: Positive = 20.0
    waypoints: list[Vec2] = Field(default_factory=list)
    velocity: Vec2 = (0.0, 0.0)


class Reference(Controller):
    """Leads robot 0 along a reference as the paper's controllers lead: each step it commands
    the velocity that would put the robot where the reference is one step on (a straight line
    east from ``start``, a circle of ``radius`` counter-clockwise from ``start``), or along a
    polyline at a fixed speed (Methods 1 and 2's path follower), or a ``constant`` velocity."""

    def __init__(self, spec: ReferenceSpec, context) -> None:
        super().__init__(spec, context)
        if spec.kind == "path":
            path = Path.from_waypoints(spec.waypoints, 1.0)
            self.follower = PathFollower(path.points, path.cum, 20.0)

    def reset(self, state) -> None:
        if self.spec.kind == "path":
            self.follower.reset(float(state.robots[0, 0]), float(state.robots[0, 1]))

    def where(self, t: float) -> np.ndarray:
        s = self.spec
        if s.kind == "line":
            return np.array(s.start) + np.array([s.speed * t, 0.0])
        turn = s.speed / s.radius * t
        return np.array(s.start) + s.radius * np.array([math.sin(turn), 1.0 - math.cos(turn)])

    def command(self, state, out: np.ndarray) -> None:
        out[:] = 0.0
        s = self.spec
        if s.kind == "path":
            out[0] = self.follower.velocity(float(state.robots[0, 0]),
                                            float(state.robots[0, 1]), s.speed, self.dt)
        elif s.kind == "constant":
            out[0] = s.velocity
        else:
            out[0] = (self.where(state.t + self.dt) - state.robots[0]) / self.dt


register(ReferenceSpec, Reference)


class _Ref:
    """A stand-in with a spec, to evaluate Reference.where without a simulation."""

    def __init__(self, spec: dict) -> None:
        self.spec = ReferenceSpec.model_validate(spec)


def unicycle_world(controller: dict, start: list[float], heading: float, steps: int,
                   contact: bool, **changes: object) -> dict:
    """One unicycle on an open field, and one cow far off (robots do not feel cows)."""
    robots = {"positions": [start], "dynamics": "unicycle", "unicycle": {"heading": heading}}
    world = {
        "name": "unicycle", "seed": 3, "map": {"width": 600, "height": 400},
        "time": {"dt": 1.0, "duration": steps}, "physics": {"collisions": contact},
        "herd": {"positions": [[590.0, 390.0]]}, "robots": robots,
        "controller": controller, "output": {"record_every": 1},
    }
    world.update(changes)
    return world


def run(world: dict) -> tuple[dict, dict]:
    result = run_world(parse_world(world, "unicycle"), record=True)
    assert result.error is None
    assert result.recorder is not None
    return result.recorder.arrays(), result.metrics


MODES = pytest.mark.parametrize("contact", [False, True], ids=["paper mode", "contact mode"])


@MODES
def test_a_unicycle_starting_2_m_off_a_straight_line_and_facing_away_joins_it_within_1_cm(
        contact):
    spec = {"method": "follow_reference", "kind": "line", "speed": 0.5, "start": [10, 10]}
    traj, _ = run(unicycle_world(spec, [10.0, 12.0], 1.5, 200, contact))
    reference = np.array([Reference.where(_Ref(spec), t) for t in traj["t"]])
    error = np.hypot(*(traj["robots"][:, 0] - reference).T)
    assert error[0] == pytest.approx(2.0)
    assert error[60:].max() < 0.01                   # joined within a minute, and stays


@MODES
def test_a_unicycle_follows_a_20_m_circle_at_half_a_metre_a_second_within_3_cm(contact):
    spec = {"method": "follow_reference", "kind": "circle", "speed": 0.5, "start": [200, 100],
            "radius": 20.0}
    traj, _ = run(unicycle_world(spec, [200.0, 98.0], 1.5, 600, contact))
    reference = np.array([Reference.where(_Ref(spec), t) for t in traj["t"]])
    error = np.hypot(*(traj["robots"][:, 0] - reference).T)
    assert error[60:].max() < 0.03
    turned = traj["robot_headings"][-1, 0] - traj["robot_headings"][60, 0]
    assert turned == pytest.approx(0.5 / 20.0 * (traj["t"][-1] - traj["t"][60]), rel=0.02)


@MODES
def test_a_unicycle_follows_the_papers_path_within_40_cm_and_stops_at_its_end(contact):
    spec = {"method": "follow_reference", "kind": "path", "speed": 0.5,
            "waypoints": PAPER_PATH}
    traj, metrics = run(unicycle_world(spec, PAPER_PATH[0], 0.0, 1600, contact))
    path = Path.from_waypoints(PAPER_PATH, 1.0)
    off = path.distances(traj["robots"][:, 0])
    assert off.max() < 0.4                           # the worst is at the 90 degree corners
    assert np.median(off) < 0.001                    # and on the straights it is on the path
    assert np.hypot(*(traj["robots"][-1, 0] - PAPER_PATH[-1])) < 0.05
    assert metrics["tracking_error_mean"] < 0.01


def test_paper_mode_moves_a_unicycle_by_the_exact_kinematic_update_within_its_limits():
    spec = {"method": "follow_reference", "kind": "circle", "speed": 1.5, "start": [200, 100],
            "radius": 6.0}
    limits = {"max_speed": 1.0, "max_turn_rate": 0.3, "max_accel": 0.2, "max_turn_accel": 0.1}
    world = unicycle_world(spec, [200.0, 95.0], 2.5, 300, False)
    world["robots"]["unicycle"].update(limits)
    sim = Simulation(parse_world(world, "unicycle"))
    state, dynamics = sim.state, sim.dynamics
    vw_before = np.zeros(2)
    speed_limited = turn_limited = 0
    for _ in range(300):
        p, th = state.robots[0].copy(), float(state.robot_headings[0])
        sim.step()
        v, w = dynamics.vw[0]                        # what the robot did this step
        want = p + np.array([v * math.cos(th), v * math.sin(th)]) * sim.dt
        assert np.array_equal(state.robots[0], want)             # bit for bit
        assert state.robot_headings[0] == th + w * sim.dt
        assert abs(v) <= limits["max_speed"] and abs(w) <= limits["max_turn_rate"]
        assert abs(v - vw_before[0]) <= limits["max_accel"] * sim.dt + 1e-15
        assert abs(w - vw_before[1]) <= limits["max_turn_accel"] * sim.dt + 1e-15
        vw_before = np.array([v, w])
        speed_limited += bool(state.speed_limited[0])
        turn_limited += bool(state.turn_limited[0])
    assert speed_limited > 100 and turn_limited > 0   # the limits were binding


def test_contact_mode_keeps_a_unicycle_within_its_top_speed_and_turn_rate():
    spec = {"method": "follow_reference", "kind": "circle", "speed": 1.5, "start": [200, 100],
            "radius": 6.0}
    limits = {"max_speed": 1.0, "max_turn_rate": 0.3, "max_accel": 0.2, "max_turn_accel": 0.1}
    world = unicycle_world(spec, [200.0, 95.0], 2.5, 300, True)
    world["robots"]["unicycle"].update(limits)
    traj, metrics = run(world)
    speed = np.hypot(*traj["robot_velocities"][:, 0].T)
    turn = np.abs(np.diff(traj["robot_headings"][:, 0])) / 1.0
    assert speed.max() <= limits["max_speed"] * 1.001
    assert turn.max() <= limits["max_turn_rate"] * 1.001
    assert speed.max() > 0.99 * limits["max_speed"]   # it did reach them
    assert metrics["leader_speed_limited_seconds"] > 100
    assert metrics["leader_turn_limited_seconds"] > 0


def _mud(factor: float = 0.2, cows: float = 1.0) -> list[dict]:
    return [{"name": "mud", "polygon": [[40, 0], [60, 0], [60, 100], [40, 100]],
             "speed_factor": factor, "cow_speed_factor": cows}]


@pytest.mark.parametrize("dynamics", ["holonomic", "unicycle"])
@MODES
def test_terrain_caps_a_robots_speed_inside_and_lets_it_go_outside(dynamics, contact):
    spec = {"method": "follow_reference", "kind": "constant", "velocity": [1.0, 0.0]}
    world = unicycle_world(spec, [20.0, 50.0], 0.0, 90, contact, terrain=_mud(0.2))
    world["robots"]["dynamics"] = dynamics
    traj, metrics = run(world)
    x = traj["robots"][:, 0, 0]
    speed = np.hypot(*traj["robot_velocities"][:, 0].T)
    inside = (x > 45) & (x < 55)
    assert inside.sum() > 10
    assert speed[inside].max() <= 0.2 * 2.0 * 1.001      # 0.2 of the 2 m/s top speed
    assert speed[x > 75].min() == pytest.approx(1.0, abs=0.01)
    assert metrics["leader_speed_limited_seconds"] >= inside.sum()
    assert metrics["tracking_error_mean"] > 0.0


def test_terrain_damps_the_cows_inside_to_the_documented_velocity_update():
    world = unicycle_world({"method": "hold"}, [30.0, 50.0], 0.0, 200, False,
                           terrain=_mud(0.5, cows=0.5))
    world["herd"] = {"positions": [[50.0, 60.0]], "model": {"noise_var": 0.0}}
    parsed = parse_world(world, "mud")
    traj, _ = run(world)
    model = parsed.herd.model
    a = model.damping
    a_mud = 1.0 - (1.0 - a) / 0.5
    p, v = traj["cows"][:, 0], traj["cow_velocities"][:, 0]
    robot = traj["robots"][0, 0]
    checked = {True: 0, False: 0}
    for k in range(len(p) - 1):
        d = robot - p[k]
        r = math.hypot(*d)
        force = (model.theta1 - model.theta2 / r) * d / r     # one cow: F = f_cow,robot
        inside = 40 < p[k, 0] < 60 and 0 < p[k, 1] < 100
        want = (a_mud if inside else a) * v[k] + force
        assert v[k + 1] == pytest.approx(want, rel=1e-9, abs=1e-15)
        checked[inside] += 1
    assert checked[True] > 50 and checked[False] > 50     # in the mud, then out of it


def test_headings_are_recorded_in_trajectory_npz_and_are_nan_for_holonomic_robots(tmp_path):
    spec = {"method": "follow_reference", "kind": "line", "speed": 0.5, "start": [10, 10]}
    world = unicycle_world(spec, [10.0, 12.0], 1.5, 50, False)
    world["output"] = {"record_every": 10}
    run_world(parse_world(world, "w"), out=tmp_path / "unicycle")
    saved = load_trajectory(tmp_path / "unicycle")
    assert saved["robot_headings"].shape == (6, 1)
    assert saved["robot_headings"][0, 0] == 1.5
    assert np.isfinite(saved["robot_headings"]).all()
    assert abs(saved["robot_headings"][-1, 0]) < 0.05         # turned onto the line, east
    world["robots"]["dynamics"] = "holonomic"
    run_world(parse_world(world, "w"), out=tmp_path / "holonomic")
    assert np.isnan(load_trajectory(tmp_path / "holonomic")["robot_headings"]).all()


@pytest.mark.parametrize("shape, reach", [
    ({"shape": "circle"}, 0.5),
    ({"shape": "box", "length": 2.0, "width": 1.0}, 1.0),
], ids=["circle of radius 0.5", "box 2 m long"])
def test_a_unicycle_driving_into_a_fence_stops_at_its_footprints_reach(shape, reach):
    spec = {"method": "follow_reference", "kind": "constant", "velocity": [0.5, 0.0]}
    world = unicycle_world(spec, [90.0, 50.0], 0.0, 60, True,
                           fences=[{"polyline": [[100, 0], [100, 100]], "thickness": 0.2}])
    world["robots"]["unicycle"].update(shape)
    traj, metrics = run(world)
    gap = 100.0 - 0.1 - traj["robots"][-1, 0, 0]
    assert gap == pytest.approx(reach, abs=0.05)
    assert abs(traj["robot_headings"][-1, 0]) < 0.01       # it hit square on: no turn
    assert metrics["leader_blocked_seconds"] > 30


def test_a_box_unicycle_struck_off_centre_turns():
    """A box has rotational inertia: a cow walking into its corner turns it."""
    spec = {"method": "hold"}
    world = unicycle_world(spec, [100.0, 50.0], 0.0, 40, True)
    world["robots"]["unicycle"].update(shape="box", length=3.0, width=1.0)
    world["herd"] = {"positions": [[101.3, 56.0]], "model": {"noise_var": 0.0, "theta2": 0.0,
                                                               "theta1": 0.5}}
    traj, _ = run(world)
    assert abs(traj["robot_headings"][-1, 0]) > 0.01


@pytest.mark.parametrize("change, message", [
    ({"unicycle": {"shape": "box", "length": 2.0}},
     "robots.unicycle.width: a box needs a length and a width"),
    ({"unicycle": {"length": 2.0}}, "robots.unicycle.length: only a box has a length"),
    ({"unicycle": {"heading": [0.0, 1.0]}},
     "robots.unicycle.heading: has 2 entries for 1 robots"),
    ({"dynamics": "unicylce"}, "robots.dynamics: unknown robot dynamics 'unicylce'; did you "
                                 "mean 'unicycle'?"),
    ({"unicycle": {"max_turn_rate": 0}}, "robots.unicycle.max_turn_rate: must be > 0"),
    ({"unicycle": {"max_sped": 1.0}},
     "robots.unicycle.max_sped: unknown key 'max_sped' (did you mean 'max_speed'?)"),
], ids=["box without width", "circle with length", "headings", "dynamics", "turn rate",
        "typo"])
def test_bad_robot_settings_are_one_line_errors_naming_the_key(change, message):
    world = unicycle_world({"method": "hold"}, [10.0, 10.0], 0.0, 10, False)
    for key, value in change.items():
        if isinstance(value, dict):
            world["robots"][key].update(value)
        else:
            world["robots"][key] = value
    with pytest.raises(WorldError) as err:
        parse_world(world, "bad.yaml")
    assert str(err.value).startswith(f"bad.yaml: {message}")
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("terrain, message", [
    ([{"name": "mud", "speed_factor": 0.5}], "terrain[0]: give exactly one of circle or polygon"),
    ([{"name": "mud", "circle": {"center": [1, 1], "radius": 1}, "speed_factor": 0}],
     "terrain[0].speed_factor: must be in (0, 1]"),
    ([{"name": "mud", "circle": {"center": [1, 1], "radius": 1}, "speed_factor": 0.5,
       "cow_speed_factor": 0.05}],
     "terrain[0].cow_speed_factor: must be > 1 - herd.model.damping = 0.0706"),
    ([{"name": "mud", "circle": {"center": [1, 1], "radius": 1}, "speed_factor": 0.5},
      {"name": "mud", "circle": {"center": [5, 5], "radius": 1}, "speed_factor": 0.5}],
     "terrain[1].name: 'mud' is already the name of terrain[0]"),
], ids=["no shape", "zero speed", "cows too slow", "same name"])
def test_bad_terrain_is_a_one_line_error_naming_the_key(terrain, message):
    world = unicycle_world({"method": "hold"}, [10.0, 10.0], 0.0, 10, False, terrain=terrain)
    with pytest.raises(WorldError) as err:
        parse_world(world, "bad.yaml")
    assert str(err.value).startswith(f"bad.yaml: {message}")
