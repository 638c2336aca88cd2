"""The map's edge: ``map.edge: open | fence``, the metrics of leaving the map, and the
controllers that keep robots on it."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
import yaml

from herdphys import cli
from herdphys.engine.sim import Simulation
from herdphys.engine.substeps import safe_substeps
from herdphys.io.loading import dump_world, load_world, parse_world
from herdphys.io.maps import MapOptions, random_map
from herdphys.io.world_warnings import world_warnings
from herdphys.model.fields import Field
from herdphys.model.mapedge import keep_on_map
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from tests.conftest import minimal_world

FEARED = {"threat": {"radius": 20.0, "strength": 0.5}}


def by_the_west_edge(edge: str, contact: bool, steps: int = 150) -> dict[str, Any]:
    """Ten cows 6 m from the west border and a feared robot standing east of them: they flee
    west, across the border unless a fence stands on it."""
    return minimal_world(
        map={"width": 200.0, "height": 200.0, "edge": edge},
        physics={"collisions": contact},
        herd={"count": 10, "start": {"center": [6.0, 100.0], "radius": 4.0},
              "robots_as": FEARED},
        robots={"positions": [[14.0, 100.0]]},
        time={"dt": 1.0, "duration": steps})


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = cli.main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def metrics_of(raw: dict[str, Any]) -> dict[str, Any]:
    return run_world(parse_world(raw, "edge.yaml"), record=False).metrics


# --- the key -------------------------------------------------------------------------------


def test_an_open_map_resolves_as_before_the_key_existed_and_has_no_edge_fences():
    world = parse_world(minimal_world(), "w")
    assert world.map.edge == "open"
    assert "edge" not in yaml.safe_load(dump_world(world))["map"]
    assert world.all_fences == []


def test_a_fenced_map_has_four_fences_on_its_border_after_the_worlds_own():
    own = {"polyline": [[50.0, 20.0], [50.0, 80.0]]}
    world = parse_world(minimal_world(map={"width": 300.0, "height": 200.0, "edge": "fence"},
                                      fences=[own]), "w")
    assert yaml.safe_load(dump_world(world))["map"]["edge"] == "fence"
    fences = world.all_fences
    assert len(fences) == 5 and fences[0] == world.fences[0]
    assert [f.points for f in fences[1:]] == [
        [(0.0, 0.0), (300.0, 0.0)], [(300.0, 0.0), (300.0, 200.0)],
        [(300.0, 200.0), (0.0, 200.0)], [(0.0, 200.0), (0.0, 0.0)]]


def test_a_misspelt_edge_is_one_line_naming_the_key(write_world, capsys):
    path = write_world(minimal_world(map={"width": 200.0, "height": 200.0, "edge": "fenced"}))
    code, _, err = run_cli(["check", str(path)], capsys)
    assert code == 2 and err.count("\n") == 1
    assert f"{path}: map.edge: " in err and "'open'" in err and "'fence'" in err


def test_a_misspelt_edge_key_gets_did_you_mean(write_world, capsys):
    path = write_world(minimal_world(map={"width": 200.0, "height": 200.0, "egde": "fence"}))
    code, _, err = run_cli(["check", str(path)], capsys)
    assert code == 2
    assert f"{path}: map.egde: unknown key 'egde' (did you mean 'edge'?)" in err


def test_a_herd_start_across_a_fenced_border_is_one_line_naming_the_key(write_world, capsys):
    raw = by_the_west_edge("fence", True)
    raw["herd"]["start"] = {"center": [3.0, 100.0], "radius": 4.0}
    path = write_world(raw)
    code, _, err = run_cli(["check", str(path)], capsys)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {path}: herd.start.radius: a disc of 4 m about (3, 100) "
                          "puts cows across the fenced border of the 200 x 200 map")
    raw["map"]["edge"] = "open"        # an open border is a line: the start may straddle it
    parse_world(raw, "w")


def test_a_robot_start_across_a_fenced_border_or_outside_any_map_is_refused():
    raw = by_the_west_edge("fence", True)
    raw["robots"] = {"positions": [[14.0, 100.0], [0.2, 50.0]]}
    with pytest.raises(WorldError, match=r"robots\.positions\[1\]: \(0\.2, 50\) puts a robot "
                                         "across the fenced border"):
        parse_world(raw, "w")
    raw["map"]["edge"] = "open"
    raw["robots"] = {"positions": [[14.0, 100.0], [-1.0, 50.0]]}
    with pytest.raises(WorldError, match=r"robots\.positions\[1\]: \(-1, 50\) is outside"):
        parse_world(raw, "w")


# --- the fence holds, and is counted -------------------------------------------------------


def test_cows_fleeing_across_an_open_border_leave_the_map_and_the_metrics_say_how_far():
    out = metrics_of(by_the_west_edge("open", True))
    assert out["cows_outside_map_seconds"] > 100.0
    assert out["max_outside_map_distance"] > 5.0
    assert out["robot_outside_map_seconds"] == 0.0
    assert out["cow_fence_seconds"] == 0.0


def test_a_fenced_border_holds_them_in_contact_mode_and_counts_as_a_fence():
    out = metrics_of(by_the_west_edge("fence", True))
    assert out["cows_outside_map_seconds"] == 0.0
    assert out["max_outside_map_distance"] == 0.0
    assert out["cow_fence_seconds"] > 100.0


def test_in_paper_mode_a_fenced_border_is_drawn_and_reported_as_not_enforced():
    world = parse_world(by_the_west_edge("fence", False), "w")
    assert any("the map's edge fence (map.edge: fence) is not enforced in paper mode" in line
               for line in world_warnings(world, "w.yaml"))
    assert metrics_of(by_the_west_edge("fence", False))["cows_outside_map_seconds"] > 0.0
    assert not list(world_warnings(parse_world(by_the_west_edge("open", False), "w"), "w"))


def test_the_substeps_check_counts_the_border_fences():
    open_ = safe_substeps(parse_world(by_the_west_edge("open", True), "w"))
    fenced = safe_substeps(parse_world(by_the_west_edge("fence", True), "w"))
    assert fenced.obstacle < open_.obstacle       # half the border fence is the thinnest
    assert fenced.substeps >= open_.substeps


def test_a_fenced_map_makes_an_open_maps_bits_where_nobody_nears_the_border():
    """Inside, far from the border, the fence changes nothing a cow feels."""
    far = minimal_world(physics={"collisions": True}, time={"dt": 1.0, "duration": 30},
                        herd={"count": 8, "start": {"center": [100.0, 100.0], "radius": 5.0}})
    fenced = {**far, "map": {**far["map"], "edge": "fence"}, "time": {
        **far["time"], "substeps": safe_substeps(parse_world(far, "w")).substeps}}
    far["time"] = fenced["time"]
    a = run_world(parse_world(far, "a"), record=True).recorder.arrays()["cows"]
    b = run_world(parse_world(fenced, "b"), record=True).recorder.arrays()["cows"]
    assert np.array_equal(a, b)


# --- the metrics are every step's ----------------------------------------------------------


def test_the_outside_metrics_are_summed_every_step_not_from_the_recorded_rows():
    raw = by_the_west_edge("open", False, steps=60)
    raw["output"] = {"record_every": 25}
    sim = Simulation(parse_world(raw, "w"), jit=False)
    seconds, farthest = 0.0, 0.0
    while sim.step_count < 60:
        sim.step()
        x = sim.state.cows[:, 0]
        seconds += float(np.count_nonzero(x < 0.0))
        farthest = max(farthest, float(max(-x.min(), 0.0)))
    assert seconds > 0.0
    metrics = sim.metrics.results()
    assert metrics["cows_outside_map_seconds"] == seconds
    assert metrics["max_outside_map_distance"] == pytest.approx(farthest, abs=1e-12)


def test_the_terminal_summary_shows_the_outside_metrics(write_world, capsys):
    path = write_world(by_the_west_edge("open", False, steps=40))
    code, out, _ = run_cli([str(path), "--headless", "--out", str(path.parent / "run")], capsys)
    assert code == 0
    for label in ("cows outside map", "max outside map", "robots outside map"):
        assert label in out


# --- map random ----------------------------------------------------------------------------


def test_map_random_with_a_fenced_edge_is_the_open_map_with_edge_fence():
    open_ = random_map(MapOptions(seed=3))
    fenced = random_map(MapOptions(seed=3, edge="fence"))
    assert fenced.raw["map"] == {**open_.raw["map"], "edge": "fence"}
    assert {k: v for k, v in fenced.raw.items() if k != "map"} == \
        {k: v for k, v in open_.raw.items() if k != "map"}
    text = fenced.yaml(MapOptions(seed=3, edge="fence"))
    assert "--edge fence" in text.splitlines()[0]
    assert parse_world(yaml.safe_load(text), "m").map.edge == "fence"


def test_map_random_refuses_an_unknown_edge(capsys):
    code, _, err = run_cli(["map", "random", "--seed", "1", "--edge", "wall"], capsys)
    assert code == 2 and "--edge" in err


# --- controllers keep robots on the map ----------------------------------------------------


def test_a_command_that_would_leave_the_map_is_cut_at_the_side_and_others_kept_bit_for_bit():
    positions = np.array([[1.0, 50.0], [50.0, 98.0], [50.0, 50.0], [-2.0, 50.0]])
    commands = np.array([[-3.0, 0.7], [0.3, 5.0], [0.123456789, -0.3], [-1.0, 0.0]])
    kept = commands[2].copy()
    keep_on_map(positions, commands, 100.0, 100.0, 1.0)
    assert commands[0].tolist() == [-1.0, 0.7]           # stops on x = 0, keeps its y
    assert commands[1].tolist() == [0.3, 2.0]            # stops on y = 100
    assert np.array_equal(commands[2], kept)
    assert commands[3].tolist() == [2.0, 0.0]            # beyond: sent back to the side


def test_method_3s_field_turns_the_herd_from_the_edge_and_is_unchanged_far_from_it():
    raw = minimal_world(map={"width": 600.0, "height": 400.0},
                        herd={"count": 30, "start": {"center": [100.0, 200.0], "radius": 10.0}},
                        robots={"count": 1, "start": {"center": [110.0, 200.0], "radius": 0.0}},
                        goal={"center": [500.0, 200.0], "radius": 20.0},
                        controller={"method": "potential_field"})
    field = Field.from_world(parse_world(raw, "w"))
    bare = Field(goal=field.goal, centers=field.centers, influence=field.influence,
                 k_obst=field.k_obst, attraction="conical")
    middle = [[300.0, 200.0]]
    assert np.array_equal(field.force(middle), bare.force(middle))
    near_south, beyond_south = field.force([[300.0, 3.0], [300.0, -20.0]])
    assert near_south[1] > 0.0 and beyond_south[1] > near_south[1]   # back onto the map
    assert math.isfinite(beyond_south[1])
    # The goal is never inside a band: a goal 10 m from the north edge is still reached.
    raw["goal"] = {"center": [500.0, 390.0], "radius": 5.0}
    by_edge = Field.from_world(parse_world(raw, "w"))
    assert by_edge.direction([[500.0, 385.0]])[0].tolist() == pytest.approx([0.0, 1.0])


def test_method_1_leading_along_the_border_keeps_its_formation_on_the_map():
    """The path runs 1 m inside the west border and the leader's ring of followers is 3 m
    wide: the slots west of the leader lie beyond the border. Their commands are cut there,
    so every robot is on the map from the first step on, while the leader follows the path."""
    raw = minimal_world(herd={"count": 6, "start": {"center": [8.0, 30.0], "radius": 3.0}},
                        robots={"count": 5, "start": {"center": [1.0, 40.0], "radius": 3.0}},
                        path={"waypoints": [[1.0, 40.0], [1.0, 190.0]], "bound": 20.0},
                        controller={"method": "fixed_gain"},
                        time={"dt": 1.0, "duration": 200})
    sim = Simulation(parse_world(raw, "w"), jit=False)
    assert sim.state.robots[:, 0].min() < -1.0            # a follower starts beyond
    sim.step()
    lowest = []
    while sim.step_count < 200:
        sim.step()
        lowest.append(float(sim.state.robots[:, 0].min()))
    assert min(lowest) >= 0.0
    assert sim.state.robots[0, 1] > 45.0
    assert sim.metrics.results()["robot_outside_map_seconds"] == 0.0


def test_a_plugin_controller_is_not_cut_at_the_edge():
    from herdphys.controllers.base import Controller

    assert Controller.keeps_robots_on_map is False


def test_method_3_without_its_edge_band_is_the_papers_field_to_the_bit():
    raw = minimal_world(map={"width": 600.0, "height": 400.0},
                        herd={"count": 30, "start": {"center": [100.0, 200.0], "radius": 10.0}},
                        robots={"count": 1, "start": {"center": [110.0, 200.0], "radius": 0.0}},
                        goal={"center": [500.0, 200.0], "radius": 20.0},
                        controller={"method": "potential_field", "edge": False,
                                    "attraction": "conical"})
    field = Field.from_world(parse_world(raw, "w"))
    assert field.edge is None
    bare = Field(goal=field.goal, centers=field.centers, influence=field.influence,
                 k_obst=field.k_obst, attraction="conical")
    points = [[300.0, 3.0], [300.0, -20.0], [2.0, 399.0]]
    assert np.array_equal(field.force(points), bare.force(points))
    for name in ("paper-potential-field.yaml", "paper-potential-field-west.yaml"):
        assert load_world(f"worlds/{name}").controller.edge is False   # type: ignore[attr-defined]
