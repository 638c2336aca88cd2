"""Error messages: in a user's words, every problem on its own line, and --set switching methods."""

from __future__ import annotations

import contextlib
import io
import pickle

import pytest
import yaml

from herdphys.cli import main as cli_main
from herdphys.io.loading import load_world, parse_world
from herdphys.schema.errors import WorldError
from tests.conftest import PAPER_WORLD, WORLDS, minimal_world

PAPER = yaml.safe_load(PAPER_WORLD.read_text())
PYDANTIC_WORDS = ("function-after", "literal[", "Input should", "Field required", "union",
                  "Interval", "tuple[", "float]", "int]")


def problems(raw: dict, overrides: tuple[str, ...] = ()) -> list[str]:
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "w.yaml", overrides)
    return caught.value.lines()


def cli(*args: str) -> tuple[int, list[str]]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli_main([str(a) for a in args])
    return code, err.getvalue().splitlines()


@pytest.mark.parametrize(("override", "message"), [
    ("time.substeps=0", "time.substeps: must be 'auto' or a whole number >= 1, got 0"),
    ("time.substeps=aut", "time.substeps: must be 'auto' or a whole number >= 1, got 'aut'"),
    ("time.substeps=2.5", "time.substeps: must be 'auto' or a whole number >= 1, got 2.5"),
    ("goal.center=[1]", "goal.center: must be a point [x, y], got [1]"),
    ("herd.start.center=[1, x]", "herd.start.center[1]: must be a number, got 'x'"),
], ids=["substeps zero", "substeps typo", "substeps fraction", "short point", "text in point"])
def test_a_message_names_keys_and_kinds_never_the_validators_internals(override, message):
    lines = problems(PAPER, (override,))
    assert lines == [f"--set: {message}"]


def test_an_adaptive_gain_horizon_says_auto_or_a_positive_number():
    raw = yaml.safe_load((WORLDS / "paper-adaptive-gain.yaml").read_text())
    raw["controller"]["horizon"] = -1
    assert problems(raw) == [
        "w.yaml: controller.horizon: must be 'auto' or a number > 0, got -1"]


def test_no_message_of_a_badly_broken_world_holds_pydantic_words():
    raw = {"name": "", "seed": "one", "map": 3, "time": {"dt": "x", "substeps": -2},
           "physics": {"collisions": "maybe", "iterations": 0.5}, "herd": {"count": [1]},
           "robots": {"formation": 3, "drive": {"max_speed": "fast"}},
           "danger": [{"name": 1, "circle": {"center": [1], "radius": "r"}}, 7],
           "fences": "none", "controller": {"method": "adaptive_gain", "horizon": "later",
                                            "prediction": {"slope": "s"}}}
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "w.yaml")
    texts = [str(p) for p in caught.value.problems]
    assert len(texts) > 10
    for text in texts:
        assert not any(word in text for word in PYDANTIC_WORDS), text
        assert text.startswith("w.yaml: ")


def test_an_unknown_section_is_reported_as_a_typo_not_as_the_missing_one():
    raw = minimal_world()
    raw["hered"] = raw.pop("herd")
    assert problems(raw) == ["w.yaml: hered: unknown key 'hered' (did you mean 'herd'?)"]


def test_unknown_keys_come_before_the_other_problems():
    raw = minimal_world(time={"dt": -1, "duraton": 5})
    assert problems(raw) == [
        "w.yaml: time.duraton: unknown key 'duraton' (did you mean 'duration'?)",
        "w.yaml: time.dt: must be >= 1e-06",
    ]


def test_an_unknown_key_without_a_near_name_lists_the_known_ones():
    raw = minimal_world(output={"every": 3})
    assert problems(raw) == ["w.yaml: output.every: unknown key 'every'; known keys here: "
                             "record_every, record_cows"]


def test_problems_in_the_controller_and_the_sections_are_all_listed_in_file_order():
    raw = yaml.safe_load(PAPER_WORLD.read_text())
    raw["controller"]["k_L"] = -1
    raw["herd"]["model"]["damping"] = 2
    raw["goal"]["center"] = [700, 10]   # consistency is checked once each section is valid
    assert problems(raw) == ["w.yaml: herd.model.damping: must be in (0, 1]",
                             "w.yaml: controller.k_L: must be > 0"]
    raw["controller"]["k_L"] = raw["herd"]["model"]["damping"] = 0.5
    raw["path"]["waypoints"][0] = [-5, 50]
    assert problems(raw) == ["w.yaml: path.waypoints[0]: (-5, 50) is outside the 600 x 400 map",
                             "w.yaml: goal.center: (700, 10) is outside the 600 x 400 map"]


def test_the_command_line_prints_one_error_line_per_problem_and_exits_2(write_world):
    path = write_world(minimal_world(time={"dt": -1, "duration": 0}, seed=-3))
    code, lines = cli("check", path)
    assert code == 2
    assert lines == [f"error: {path}: seed: must be >= 0",
                     f"error: {path}: time.dt: must be >= 1e-06",
                     f"error: {path}: time.duration: must be > 0"]


def test_more_than_five_problems_print_five_lines_the_last_counting_the_rest(write_world):
    path = write_world(minimal_world(
        time={"dt": -1, "duration": 0, "substeps": 0},
        physics={"collisions": False, "friction": -1, "elasticity": 2, "iterations": 0}))
    code, lines = cli("check", path)
    assert code == 2
    assert len(lines) == 5
    assert all(line.startswith(f"error: {path}: ") for line in lines)
    assert lines[-1] == f"error: {path}: and 2 more problems"   # six problems: four shown


def test_one_problem_keeps_the_one_line_form(write_world):
    path = write_world(minimal_world(seed=-3))
    assert cli("check", path) == (2, [f"error: {path}: seed: must be >= 0"])


def test_a_world_error_with_several_problems_survives_pickling_to_a_worker():
    with pytest.raises(WorldError) as caught:
        parse_world(minimal_world(time={"dt": -1, "duration": 0}), "w")
    again = pickle.loads(pickle.dumps(caught.value))
    assert again.problems == caught.value.problems and str(again) == str(caught.value)


def test_setting_another_method_drops_the_old_methods_keys_and_takes_the_new_defaults():
    world = load_world(PAPER_WORLD, ["controller.method=adaptive_gain"])
    assert world.controller.method == "adaptive_gain"
    assert world.controller.alpha == 10.0 and world.controller.horizon == "auto"
    assert not hasattr(world.controller, "k_L")


def test_keys_shared_by_both_methods_keep_the_files_values(write_world):
    raw = yaml.safe_load(PAPER_WORLD.read_text())
    raw["controller"]["min_distance"] = 2.5
    world = load_world(write_world(raw), ["controller.method=potential_field"])
    assert world.controller.method == "potential_field"
    assert world.controller.k_L == 3.0 and world.controller.min_distance == 2.5


def test_keys_set_with_the_new_method_stay_and_are_validated_as_its_own():
    world = load_world(PAPER_WORLD, ["controller.method=adaptive_gain", "controller.alpha=4"])
    assert world.controller.alpha == 4.0
    with pytest.raises(WorldError) as caught:
        load_world(PAPER_WORLD, ["controller.method=adaptive_gain", "controller.k_L=3"])
    assert caught.value.lines() == [
        "--set: controller.k_L: unknown key 'k_L'; known keys here: alpha, horizon, "
        "prediction, min_distance, track_window, collision_aware"]


def test_switching_methods_on_the_command_line_runs(tmp_path):
    code, lines = cli(PAPER_WORLD, "--headless", "--quiet", "--out", tmp_path / "run",
                      "--set", "controller.method=adaptive_gain", "--set", "time.duration=20")
    assert (code, lines) == (0, [])
    resolved = yaml.safe_load((tmp_path / "run" / "world.yaml").read_text())
    assert resolved["controller"]["method"] == "adaptive_gain"
    assert "k_L" not in resolved["controller"]


@pytest.mark.parametrize(("override", "message"), [
    ("path.waypoints=[[50, 50], [50, 50.0000000001], [240, 50]]",
     "path.waypoints: entries 0 and 1 are the same point (less than 1e-06 m apart)"),
    ("danger[0]={name: D1, polygon: [[10, 10], [20, 10], [20, 10], [15, 20]]}",
     "danger[0].polygon: vertices 1 and 2 are the same point (less than 1e-06 m apart)"),
    ("danger[0]={name: D1, polygon: [[10, 10], [20, 20], [30, 30]]}",
     "danger[0].polygon: its vertices lie on one line; a region needs an area"),
    ("goal.center=[1e300, 10]", "goal.center[0]: must be in [-10000000, 10000000]"),
    ("map.width=1e300", "map.width: must be in (0, 10000000]"),
    ("time.dt=1e-300", "time.dt: must be >= 1e-06"),
    ("robots.start.radius=0.1",
     "robots.start.radius: 0.1 m puts 5 robots of radius 0.5 m closer than their size; it "
     "needs at least 1 m"),
    ("robots.positions=[[80, 50], [80.5, 50], [90, 50], [100, 50], [110, 50]]",
     "robots.positions: entries 0 and 1 are 0.5 m apart; robots of radius 0.5 m need 1 m"),
], ids=["waypoints a hair apart", "polygon vertex twice", "flat polygon", "astronomic point",
        "astronomic map", "vanishing step", "robots on top of each other",
        "robot positions too close"])
def test_geometry_the_simulation_cannot_use_is_refused_at_load(override, message):
    assert problems(PAPER, (override,)) == [f"--set: {message}"]
