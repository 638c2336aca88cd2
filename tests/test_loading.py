"""World files: defaults, overrides (--set) and the resolved world that reruns a run."""

from __future__ import annotations

import pytest
import yaml

from herdphys.engine.substeps import substeps
from herdphys.io.loading import apply_override, dump_world, load_world, parse_world
from herdphys.schema.errors import WorldError
from tests.conftest import PAPER_WORLD, minimal_world


def test_defaults_are_the_papers_values():
    world = parse_world(minimal_world(), "w")
    model = world.herd.model
    assert (model.damping, model.theta1, model.theta2, model.noise_var) == (
        0.9294, 0.0225, 0.0732, 0.0122)
    assert world.time.dt == 1.0
    assert world.physics.collisions is False       # as the minimal world says


def test_collisions_default_to_on_and_substeps_follow_the_mode():
    raw = minimal_world()
    del raw["physics"]
    world = parse_world(raw, "w")
    assert world.physics.collisions is True and substeps(world) == 8
    assert substeps(parse_world(minimal_world(), "w")) == 1
    explicit = parse_world({**raw, "time": {"substeps": 3}}, "w")
    assert substeps(explicit) == 3


def test_set_reads_its_value_as_yaml_and_reaches_into_lists():
    world = load_world(PAPER_WORLD, [
        "physics.collisions=true",
        "danger[1].circle.radius=12.5",
        "danger.2.name=bog",
        "path.waypoints=[[50, 50], [550, 340]]",
        "controller.k_L=7",
    ])
    assert world.physics.collisions is True
    assert world.danger[1].circle.radius == 12.5
    assert world.danger[2].name == "bog"
    assert world.path.waypoints == [(50, 50), (550, 340)]
    assert world.controller.k_L == 7.0


def test_set_creates_missing_sections():
    raw = minimal_world()
    del raw["physics"]
    apply_override(raw, "physics.friction=0.1")
    assert raw["physics"] == {"friction": 0.1}


def test_the_resolved_world_holds_every_default_and_loads_to_the_same_world(tmp_path):
    world = load_world(PAPER_WORLD, ["controller.k_L=4.5"], seed=11)
    text = dump_world(world)
    data = yaml.safe_load(text)
    assert data["seed"] == 11 and data["controller"] == {
        "method": "fixed_gain", "collision_aware": [], "k_L": 4.5, "min_distance": 1.0,
        "track_window": 20.0}
    assert data["physics"]["collision_slop"] == 0.01
    path = tmp_path / "world.yaml"
    path.write_text(text)
    assert load_world(path) == world


def test_an_error_names_the_key_path_with_list_indices():
    raw = yaml.safe_load(PAPER_WORLD.read_text())
    raw["danger"][2]["circle"]["radius"] = -4
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "paper.yaml")
    assert str(caught.value) == "paper.yaml: danger[2].circle.radius: must be > 0"


def test_every_problem_of_a_world_is_its_own_line():
    raw = minimal_world(time={"dt": -1, "duration": -1})
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "w")
    assert caught.value.lines() == ["w: time.dt: must be >= 1e-06",
                                    "w: time.duration: must be > 0"]


def test_polygon_danger_regions_and_fences_are_accepted():
    world = parse_world(minimal_world(
        danger=[{"name": "pond", "polygon": [[10, 10], [30, 10], [30, 30], [20, 15], [10, 30]]}],
        fences=[{"polygon": [[0, 0], [200, 0], [200, 200], [0, 200]]}],
    ), "w")
    assert world.fences[0].points[-1] == world.fences[0].points[0]


def test_a_danger_polygon_that_crosses_itself_is_refused():
    bowtie = [[110, 80], [140, 120], [140, 80], [110, 120]]
    with pytest.raises(WorldError, match=r"danger\[0\].polygon: edges 0 and 2 cross"):
        parse_world(minimal_world(danger=[{"name": "x", "polygon": bowtie}]), "w")


def test_exponent_numbers_without_a_dot_are_numbers_as_in_yaml_1_2():
    world = load_world(PAPER_WORLD, ["controller.k_L=1e1", "herd.model.noise_var=1.22E-2"])
    assert world.controller.k_L == 10.0 and world.herd.model.noise_var == 0.0122
