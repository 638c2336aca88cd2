"""The collision-aware layers do what they say, each on a small world (a benchmark, the layer
study, measures how much: docs/collision-aware.md)."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io import plugins
from herdphys.io.loading import load_world, parse_world
from herdphys.run import run_world
from tests.conftest import ROOT, WORLDS, minimal_world

plugins.load(str(ROOT / "tests" / "plugins" / "drive.py"))


def crossing(layers: str, seconds: int = 400) -> dict:
    world = load_world(WORLDS / "crossing.yaml", [f"time.duration={seconds}",
                                                 f"controller.collision_aware={layers}"])
    return run_world(world).metrics


def test_gentle_robots_strike_far_fewer_cows_when_they_pass_the_herd():
    bare, gentle = crossing("[]"), crossing("[gentle]")
    assert bare["robot_cow_strikes"] >= 10          # passing the herd, robots strike cows
    assert gentle["robot_cow_strikes"] * 3 <= bare["robot_cow_strikes"]
    assert gentle["robot_cow_impulse_max"] < bare["robot_cow_impulse_max"]
    assert gentle["robot_cow_contacts"] > 0         # they still pass through: gently


def gate(layers: str) -> dict:
    world = load_world(WORLDS / "gate.yaml", ["time.duration=1500",
                                             f"controller.collision_aware={layers}"])
    return run_world(world).metrics


@pytest.mark.parametrize("layer", ["slide", "unblock"])
def test_followers_wider_than_the_gate_get_through_it_and_back_into_their_slots(layer):
    bare, helped = gate("[]"), gate(f"[{layer}]")
    # Without a layer a follower presses the fence beside the gate for a long time.
    assert bare["robot_blocked_seconds"] > 500 and bare["formation_error_mean"] > 3.0
    assert helped["robot_blocked_seconds"] < 60
    assert helped["formation_error_mean"] < 0.5


def test_followers_on_the_trail_do_not_box_in_a_leader_pressed_into_a_corner():
    # Method 3 drives its leader into the lane's first corner; followers cut off from their
    # slots keep their distance instead of closing on it, so the leader gets out again.
    world = load_world(WORLDS / "paper-fenced-lane.yaml", [
        "controller={method: potential_field, k_L: 3.0, collision_aware: [slide]}",
        "time.duration=4000"])
    metrics = run_world(world).metrics
    assert metrics["leader_blocked_seconds"] < 1000       # 2546 s when they closed in


def test_slide_removes_a_followers_push_into_a_fence_and_keeps_the_rest():
    raw = minimal_world(
        physics={"collisions": True}, time={"dt": 1.0, "duration": 40},
        herd={"positions": [[20, 20]], "model": {"noise_var": 0.0}},
        robots={"positions": [[100, 100], [100, 105]]},
        fences=[{"polyline": [[0, 106.6], [200, 106.6]], "thickness": 0.2}],
        controller={"method": "drive", "velocity": [0.4, 0.4],
                    "collision_aware": [{"name": "slide", "reform": False}]})
    sim = Simulation(parse_world(raw, "slide"))
    for _ in range(40):
        sim.step()
    follower = sim.state.robots[1]
    assert follower[1] < 106.6 - 0.1 - 0.5 + 0.05          # never through the fence
    assert follower[0] == pytest.approx(100 + 0.4 * 40, abs=1.0)   # slid along it east


def test_a_blocked_robot_with_unblock_slides_along_the_fence_it_was_driven_at():
    def run(layers: list[str]) -> tuple[np.ndarray, dict]:
        raw = minimal_world(
            physics={"collisions": True}, time={"dt": 1.0, "duration": 60},
            herd={"positions": [[20, 20]], "model": {"noise_var": 0.0}},
            robots={"positions": [[100, 100]]},
            fences=[{"polyline": [[103, 50], [103, 150]], "thickness": 0.2}],
            controller={"method": "drive", "velocity": [1.0, 0.0],
                        "collision_aware": layers})
        result = run_world(parse_world(raw, "unblock"), record=True)
        return result.recorder.arrays()["robots"][:, 0], result.metrics

    stuck, bare = run([])
    slid, helped = run(["unblock"])
    assert abs(stuck[-1, 1] - 100) < 0.5 and bare["leader_blocked_seconds"] > 50
    assert abs(slid[-1, 1] - 100) > 20
    assert helped["leader_blocked_seconds"] < bare["leader_blocked_seconds"] / 2
    assert slid[:, 0].max() < 103 - 0.1 - 0.5 + 0.05


def test_with_a_pressed_herd_out_of_its_sight_the_leader_steps_back_and_waits():
    raw = minimal_world(
        map={"width": 200, "height": 200},
        herd={"positions": [[95, 100], [95, 104], [95, 96]]},
        robots={"positions": [[97, 145]]},
        fences=[{"polyline": [[100, 60], [100, 140]], "thickness": 0.2}],
        controller={"method": "drive", "collision_aware": ["unblock"]})
    sim = Simulation(parse_world(raw, "pressed"))
    unblock = sim.controller.layers[0]  # type: ignore[attr-defined]
    state = sim.state
    unblock.trail = [(97.0, 145.0), (99.0, 145.0), (101.0, 145.0), (103.0, 145.0)]
    state.cows_on_fences = 2                  # the herd is pressed against the fence
    state.robots[0] = (105.0, 145.0)          # past the fence's end: the herd cannot see it
    commands = np.array([[0.5, 0.0]])
    unblock.adjust(state, commands)
    np.testing.assert_allclose(commands[0], [-0.5, 0.0])   # back toward (99, 145), in sight
    assert unblock.telemetry[2] == 1.0
    state.robots[0] = (99.8, 145.0)           # in sight, but the next step would leave it
    commands = np.array([[1.0, 0.0]])
    unblock.adjust(state, commands)
    np.testing.assert_allclose(commands[0], [0.0, 0.0])    # so it waits
    assert unblock.telemetry[2] == 2.0
    state.cows_on_fences = 0                  # no longer pressed: the method goes on
    commands = np.array([[1.0, 0.0]])
    unblock.adjust(state, commands)
    np.testing.assert_allclose(commands[0], [1.0, 0.0])
    assert unblock.telemetry[2] == 0.0


def led_on(cows: list[tuple[float, float]], cow_velocity: tuple[float, float],
           method: str = "fixed_gain") -> tuple[np.ndarray, Simulation]:
    """The commands of two robots after ``unblock`` (leader at (100, 100) on a path east,
    commanded 0.3 m/s east and 0.1 m/s north; a follower beside it), with cows at the given
    places all walking at ``cow_velocity``."""
    controller: dict = {"method": method, "collision_aware": ["unblock"]}
    raw = minimal_world(
        physics={"collisions": True},
        herd={"positions": [list(c) for c in cows]},
        robots={"positions": [[100, 100], [100, 106]]},
        path={"waypoints": [[50, 100], [190, 100]], "bound": 30},
        goal={"center": [185, 100], "radius": 10},
        controller=controller)
    sim = Simulation(parse_world(raw, "led on"))
    sim.state.cow_velocities[:] = cow_velocity
    commands = np.array([[0.3, 0.1], [0.35, 0.1]])
    sim.controller.layers[0].adjust(sim.state, commands)  # type: ignore[attr-defined]
    return commands, sim


def test_a_leader_that_cows_walk_after_faster_than_it_goes_walks_on_ahead_at_their_pace():
    # A cow 2 m behind (surface gap 0.75 m) walking east at 1 m/s would reach a leader going
    # 0.3 m/s within a second: the leader's speed along the path becomes the cow's.
    commands, sim = led_on([(97.0, 100.0)], (1.0, 0.0))
    np.testing.assert_allclose(commands, [[1.0, 0.1], [1.05, 0.1]])  # the follower keeps its place
    assert sim.controller.layers[0].telemetry[3] == pytest.approx(0.7)  # type: ignore[attr-defined]


def test_cows_ahead_far_behind_or_slower_than_the_leader_leave_its_command_alone():
    untouched = [[0.3, 0.1], [0.35, 0.1]]
    ahead, _ = led_on([(103.0, 100.0)], (1.0, 0.0))            # walking away in front
    far, _ = led_on([(80.0, 100.0)], (1.0, 0.0))               # 18.75 m off: 27 s away
    slower, _ = led_on([(97.0, 100.0)], (0.2, 0.0))            # never catches up
    for commands in (ahead, far, slower):
        np.testing.assert_allclose(commands, untouched)


def test_a_method_without_a_way_on_keeps_its_commands_among_cows_walking_after_it():
    commands, sim = led_on([(97.0, 100.0)], (1.0, 0.0), method="drive")
    assert sim.controller.way_on(sim.state) is None
    np.testing.assert_allclose(commands, [[0.3, 0.1], [0.35, 0.1]])


def test_method_3_leads_on_along_its_fields_direction_at_the_herd_centre():
    _, sim = led_on([(97.0, 100.0)], (0.0, 0.0), method="potential_field")
    base = sim.controller.base  # type: ignore[attr-defined]
    np.testing.assert_allclose(sim.controller.way_on(sim.state), [base.nx, base.ny])
    assert np.hypot(base.nx, base.ny) == pytest.approx(1.0)


def test_methods_1_and_2_lead_on_along_their_path_until_its_end():
    _, sim = led_on([(97.0, 100.0)], (0.0, 0.0))
    np.testing.assert_allclose(sim.controller.way_on(sim.state), [1.0, 0.0])
    sim.controller.base.follower.s = 140.0  # type: ignore[attr-defined]
    assert sim.controller.way_on(sim.state) is None


def test_layers_apply_in_order_and_their_telemetry_is_recorded_by_name():
    world = load_world(WORLDS / "crossing.yaml", [
        "time.duration=30", "controller.collision_aware=[unblock, slide, gentle]"])
    sim = Simulation(world)
    assert sim.controller.telemetry_names == (
        "gain", "unblock_sliding", "unblock_backing_off", "unblock_waiting", "unblock_ahead",
        "slide_sliding", "slide_on_trail", "gentle_limited")
    assert [type(layer).__name__ for layer in sim.controller.layers] == [  # type: ignore[attr-defined]
        "Unblock", "Slide", "Gentle"]
    metrics = run_world(world).metrics
    assert "mean_gentle_limited" in metrics


def test_an_unknown_layer_is_a_one_line_error_with_a_suggestion():
    from herdphys.schema.errors import WorldError

    with pytest.raises(WorldError, match=r"controller\.collision_aware\[0\]\.name: unknown "
                                         r"layer 'gentel' \(did you mean 'gentle'\?\)"):
        load_world(WORLDS / "crossing.yaml", ["controller.collision_aware=[gentel]"])


FIRM = '''
from typing import Literal
from herdphys.controllers import Layer, register_layer
from herdphys.world import LayerSpec

class FirmSpec(LayerSpec):
    name: Literal["firm"] = "firm"

class Firm(Layer):
    goes_last = "nothing after it can undo its cap"

    def adjust(self, state, commands):
        commands[:] = commands.clip(-0.5, 0.5)

register_layer(FirmSpec, Firm)
'''


def test_layers_out_of_the_order_they_declare_are_a_warning_not_a_refusal(tmp_path):
    from tests.conftest import run_cli

    stack = "controller.collision_aware=[gentle, unblock, slide]"
    done = run_cli("check", WORLDS / "crossing.yaml", "--set", stack)
    warning, ok = done.stdout.splitlines()
    assert done.returncode == 0 and ok.startswith("ok:")
    assert warning == (
        f"warning: {WORLDS / 'crossing.yaml'}: controller.collision_aware: [gentle, unblock, "
        "slide]: gentle goes last, so that no layer after it can speed a robot toward a cow "
        "again (the layers run in the order given); [unblock, slide, gentle] puts it there")
    done = run_cli(WORLDS / "crossing.yaml", "--headless", "--quiet", "--set", stack, "--set",
                   "time.duration=5", "--out", tmp_path / "run")
    assert done.returncode == 0 and "gentle goes last" in done.stderr
    assert "warning" not in run_cli("check", WORLDS / "crossing.yaml", "--set",
                                    "controller.collision_aware=[unblock, slide, gentle]").stdout
    # The order is the classes' to declare: a plugin's layer asks for it the same way.
    (tmp_path / "firm.py").write_text(FIRM)
    done = run_cli("check", WORLDS / "crossing.yaml", "--plugin", tmp_path / "firm.py",
                   "--set", "controller.collision_aware=[firm, gentle, unblock]")
    assert done.returncode == 0, done.stderr
    assert ("[firm, gentle, unblock]: firm goes last, so that nothing after it can undo its "
            "cap (the layers run in the order given); [unblock, firm, gentle] puts it there"
            ) in done.stdout
