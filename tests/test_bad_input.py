"""Bad input: one line on stderr naming the file and the key, exit 2, and no run folder."""

from __future__ import annotations

import copy

import pytest
import yaml

from tests.conftest import PAPER_WORLD, minimal_world, run_cli

PAPER = yaml.safe_load(PAPER_WORLD.read_text())


def broken(change) -> dict:
    world = copy.deepcopy(PAPER)
    change(world)
    return world


def _set(path: str, value: object):
    def change(world: dict) -> None:
        *parents, last = path.split(".")
        node = world
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
        node[last] = value
    return change


def _drop(section: str):
    return lambda world: world.pop(section)


CASES = [
    ("unknown key", _set("herd.model.dampng", 0.9),
     "herd.model.dampng: unknown key 'dampng' (did you mean 'damping'?)"),
    ("unknown section", _set("robot", {"count": 1}),
     "robot: unknown key 'robot' (did you mean 'robots'?)"),
    ("damping out of range", _set("herd.model.damping", 1.5),
     "herd.model.damping: must be in (0, 1]"),
    ("damping zero", _set("herd.model.damping", 0), "herd.model.damping: must be in (0, 1]"),
    ("number as text", _set("herd.model.theta1", "0.02"),
     "herd.model.theta1: must be a number, got '0.02'"),
    ("count not whole", _set("herd.count", 2.5), "herd.count: must be a whole number"),
    ("negative duration", _set("time.duration", -1), "time.duration: must be > 0"),
    ("bool as number", _set("physics.collisions", 3), "physics.collisions: must be true or false"),
    ("point of three numbers", _set("goal.center", [1, 2, 3]),
     "goal.center: must be a point [x, y], got [1, 2, 3]"),
    ("missing herd", _drop("herd"), "herd: required key is missing"),
    ("unknown method", _set("controller.method", "fixd_gain"),
     "controller.method: unknown method 'fixd_gain' (did you mean 'fixed_gain'?)"),
    ("bad gain", _set("controller.k_L", -3), "controller.k_L: must be > 0"),
    ("unknown controller key", _set("controller.kL", 3),
     "controller.kL: unknown key 'kL' (did you mean 'k_L'?)"),
    ("path needed", _drop("path"), "controller.method: fixed_gain needs a path"),
    ("point outside the map", _set("goal.center", [700, 100]),
     "goal.center: (700, 100) is outside the 600 x 400 map"),
    ("two shapes", _set("danger.0.polygon", [[0, 0], [1, 0], [0, 1]]),
     "danger[0]: give exactly one of circle or polygon"),
    ("duplicate region name", _set("danger.1.name", "D1"),
     "danger[1].name: 'D1' is already the name of danger[0]"),
    ("count and positions disagree", _set("robots.positions", [[80, 50]]),
     "robots.count: is 5 but positions has 1 entries"),
    ("no room for the herd", _set("herd.start.radius", 1),
     "herd.start.radius: cannot place 30 cows at least 1.5 m apart"),
    ("herd started far off the map", _set("herd.start.radius", 1e11),
     "herd.start.radius: 1e+11 m places cows more than 10 map sizes (6000 m) outside the "
     "600 x 400 map; it may be at most 6000 m"),
    ("robots started far off the map", _set("robots.start.radius", 1e11),
     "robots.start.radius: 1e+11 m places robots more than 10 map sizes"),
    ("herd beyond 64 bits", _set("herd.count", 10**400),
     "herd.count: must be at most 9223372036854775807 (2^63 - 1, a 64-bit integer)"),
    ("no robots for a leader", _set("robots.count", 0),
     "robots.count: controller fixed_gain needs at least one robot"),
    ("path of one point", _set("path.waypoints", [[1, 1]]),
     "path.waypoints: needs at least 2 entries, got 1"),
    ("bad formation", _set("robots.formation", "wedge"),
     "robots.formation: must be one of 'paper' or 'rigid', got 'wedge'"),
]


@pytest.mark.parametrize(("change", "message"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_a_broken_world_gives_one_line_naming_the_file_and_key(tmp_path, write_world,
                                                               change, message):
    path = write_world(broken(change), "broken.yaml")
    out = tmp_path / "run"
    done = run_cli(path, "--headless", "--out", out)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1, done.stderr
    assert done.stderr.startswith(f"error: {path}: ")
    assert message in done.stderr
    assert not out.exists()


@pytest.mark.parametrize(("text", "message"), [
    ("name: x\nherd: [1, 2\n", "invalid YAML: expected ',' or ']'"),
    ("name: x\nname: y\n", "key 'name' appears twice"),
    ("- just\n- a list\n", "must be a mapping of sections"),
    ("name: x\n? [1, 2]\n: 3\n", "a key must be a name, not a list or mapping"),
    ("name: &a [*a]\n", "nested more than 32 levels deep (or an alias refers to"),
    ("name: x\nherd: " + "[" * 3000 + "]" * 3000 + "\n", "nested more than 32 levels deep"),
    ("name: x\na0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]\n" for i in range(1, 8)),
     "holds more than 2000000 values once its YAML aliases are expanded"),
    ("name: x\nherd: {positions: [[1, 1]]}\n1: 2\n", "a key must be a name, got 1"),
], ids=["yaml syntax", "duplicate key", "not a mapping", "list as key", "alias inside itself",
        "deep nesting", "alias bomb", "number as key"])
def test_a_file_that_is_not_a_world_gives_one_line(write_world, text, message):
    done = run_cli("check", write_world(text))
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert message in done.stderr


@pytest.mark.parametrize(("args", "message"), [
    (["--set", "herd.model.dampng=0.9"],
     "--set: herd.model.dampng: unknown key 'dampng' (did you mean 'damping'?)"),
    (["--set", "herd.model.damping=2"], "--set: herd.model.damping: must be in (0, 1]"),
    (["--set", "danger[9].name=x"], "--set: danger[9]: no such entry"),
    (["--set", "herd.count"], "is not of the form key.path=value"),
    (["--seed", "-1"], "--seed: must be >= 0"),
    (["--frobnicate"], "unrecognized arguments: --frobnicate"),
], ids=["unknown key", "out of range", "no such entry", "no value", "negative seed",
        "unknown flag"])
def test_a_bad_override_or_flag_gives_one_line(tmp_path, args, message):
    out = tmp_path / "run"
    done = run_cli(PAPER_WORLD, "--headless", "--out", out, *args)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1, done.stderr
    assert message in done.stderr
    assert not out.exists()


def test_a_missing_world_file_gives_one_line(tmp_path):
    done = run_cli(tmp_path / "nope.yaml", "--headless")
    assert done.returncode == 2 and done.stderr.strip().endswith("nope.yaml: no such file")


def test_a_misspelt_world_file_gets_a_did_you_mean_among_its_folder_and_the_shipped_worlds(
        tmp_path, write_world):
    from herdphys.io.loading import load_world
    from herdphys.schema.errors import WorldError

    write_world(minimal_world(), "field.yaml")
    with pytest.raises(WorldError, match=r"feild\.yaml: no such file \(did you mean "
                                         r"'.*field\.yaml'\?\)$"):
        load_world(tmp_path / "feild.yaml")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    done = run_cli("check", "worlds/gaet.yaml", cwd=elsewhere)
    assert done.returncode == 2
    assert done.stderr == ("error: worlds/gaet.yaml: no such file (did you mean "
                           "'worlds/gate.yaml'?)\n")
    with pytest.raises(WorldError, match=r"zzzz\.yaml: no such file$"):
        load_world(tmp_path / "zzzz.yaml")


def test_without_a_display_the_window_mode_suggests_headless(tmp_path):
    done = run_cli(PAPER_WORLD, "--out", tmp_path / "run", "--set", "time.duration=5",
                   display=False)
    assert done.returncode == 2 and "--headless" in done.stderr
    assert done.stderr.count("\n") == 1
    assert not (tmp_path / "run").exists()


def test_check_accepts_every_shipped_world():
    from tests.conftest import WORLDS

    worlds = sorted(WORLDS.glob("*.yaml"))
    done = run_cli("check", *worlds)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("ok: ") == len(worlds)
