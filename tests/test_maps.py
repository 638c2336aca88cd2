"""Generated maps: ``herdphys map random`` writes valid, solvable worlds, alike per seed."""

from __future__ import annotations

import pytest
from shapely.geometry import LineString, Point, Polygon

from herdphys import cli
from herdphys.io.loading import load_world
from herdphys.io.maps import MapOptions, random_map
from herdphys.run import run_world


def generate(tmp_path, *args: str, name: str = "world.yaml"):
    out = tmp_path / name
    assert cli.main(["map", "random", *args, "--out", str(out)]) == 0
    return out


def test_the_same_seed_gives_the_same_bytes_and_another_seed_another_map(tmp_path, capsys):
    first = generate(tmp_path, "--seed", "7", "--fences", name="a.yaml")
    again = generate(tmp_path, "--seed", "7", "--fences", name="b.yaml")
    other = generate(tmp_path, "--seed", "8", "--fences", name="c.yaml")
    assert first.read_bytes() == again.read_bytes()
    assert first.read_bytes() != other.read_bytes()
    assert "wrote " in capsys.readouterr().out


def test_without_out_the_world_goes_to_standard_output(tmp_path, capsys):
    written = generate(tmp_path, "--seed", "3")
    capsys.readouterr()
    assert cli.main(["map", "random", "--seed", "3"]) == 0
    assert capsys.readouterr().out == written.read_text()


def test_a_generated_world_is_planned_on_load_and_keeps_the_default_clearance(tmp_path):
    world = load_world(generate(tmp_path, "--seed", "5", "--regions", "5"))
    assert len(world.danger) == 5 and world.goal is not None
    planned = world.path.planned
    assert planned.plan.method == "visibility"
    line = LineString(world.path.waypoints)
    for region in world.danger:
        shape = (Point(region.circle.center).buffer(region.circle.radius, quad_segs=64)
                 if region.circle else Polygon(region.polygon))
        assert shape.distance(line) >= planned.plan.clearance - 0.01
    assert world.path.waypoints[0] == world.herd.start.center
    assert world.path.waypoints[-1] == world.goal.center


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_generated_path_and_its_ends_keep_the_clearance_from_the_maps_edge(seed):
    world = random_map(MapOptions(seed=seed)).world
    planned = world.path.planned
    w, h = world.map.width, world.map.height
    assert min(min(x, y, w - x, h - y) for x, y in world.path.waypoints) \
        >= planned.plan.clearance
    assert planned.edge_clearance >= planned.plan.clearance


def test_generated_maps_mix_circles_and_polygons_of_varied_sizes():
    kinds, sizes = set(), []
    for seed in range(4):
        for region in random_map(MapOptions(seed=seed)).world.danger:
            kinds.add("circle" if region.circle else "polygon")
            sizes.append(region.circle.radius if region.circle else
                         Polygon(region.polygon).length / 6)
    assert kinds == {"circle", "polygon"}
    assert max(sizes) > 1.5 * min(sizes)


def test_fences_have_gates_the_path_goes_through_in_contact_mode():
    world = random_map(MapOptions(seed=2, fences=True)).world
    assert world.mode == "contact" and world.fences
    line = LineString(world.path.waypoints)
    clearance = world.path.planned.plan.fence_clearance
    for fence in world.fences:
        assert LineString(fence.points).distance(line) - fence.thickness / 2 >= clearance - 0.01


@pytest.mark.parametrize("mode", ["paper", "contact"])
def test_a_generated_world_runs_a_few_hundred_steps_with_method_1(tmp_path, mode):
    path = generate(tmp_path, "--seed", "11", "--fences", "--cows", "8", "--mode", mode)
    world = load_world(path, ["time.duration=300"])
    assert world.mode == mode and world.controller.method == "fixed_gain"
    metrics = run_world(world).metrics
    assert metrics["complete"] and metrics["steps"] == 300
    assert metrics["danger_entries"] == 0


def test_the_method_option_chooses_the_controller(tmp_path):
    world = load_world(generate(tmp_path, "--seed", "1", "--method", "potential_field"))
    assert world.controller.method == "potential_field"


@pytest.mark.parametrize("args, message", [
    (["--size", "600by400"], "--size 600by400: must be WIDTHxHEIGHT in metres"),
    (["--regions", "40", "--size", "200x200"], "no solvable map with 40 regions on 200 x 200 m"),
    (["--seed", "-1"], "--seed -1: must be >= 0"),
    (["--size", "150x150"], "--size 150x150: the start and the goal keep 76.2 m from every edge"),
])
def test_bad_map_options_are_one_line(tmp_path, capsys, args, message):
    out = tmp_path / "world.yaml"
    assert cli.main(["map", "random", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_an_existing_out_file_is_kept_without_force(tmp_path, capsys):
    out = tmp_path / "world.yaml"
    out.write_text("mine")
    assert cli.main(["map", "random", "--out", str(out)]) == 2
    assert out.read_text() == "mine"
    assert cli.main(["map", "random", "--out", str(out), "--force"]) == 0
    assert load_world(out).name == "random-0"
