"""Installed anywhere: the shipped worlds are package data, found from any folder; paths in a
world are read from its own folder; ``--version``."""

from __future__ import annotations

import contextlib
import importlib.metadata
import importlib.resources
import io
import json
import sysconfig
import tomllib
from pathlib import Path

import pytest

from herdphys.cli import main as cli_main
from herdphys.experiments.paper.methods import PAPER_WORLDS, worlds_folder
from herdphys.io.loading import dump_world, load_world
from herdphys.schema.errors import WorldError
from herdphys.schema.paths import find_world, shipped_worlds
from tests.conftest import ROOT, WORLDS, run_cli

ADAPTIVE = WORLDS / "paper-adaptive-gain.yaml"


def cli(*args: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli_main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def installed_worlds() -> dict[str, bytes]:
    """The world files the installed herdphys holds: those a wheel install recorded (the tests
    may import herdphys from the source tree beside it), else, for an editable install, what
    its finder maps ``herdphys.worlds`` to."""
    site = sysconfig.get_paths()["purelib"]    # not a source tree's herdphys.egg-info
    dist = next(iter(importlib.metadata.distributions(name="herdphys", path=[site])))
    recorded = [f for f in dist.files or ()
                if tuple(f.parts[:2]) == ("herdphys", "worlds") and f.suffix == ".yaml"]
    if recorded:
        return {f.name: Path(str(dist.locate_file(f))).read_bytes() for f in recorded}
    packaged = importlib.resources.files("herdphys.worlds")
    return {p.name: p.read_bytes() for p in packaged.iterdir() if p.name.endswith(".yaml")}


def test_the_package_data_holds_every_world_of_the_worlds_folder_byte_for_byte():
    names = sorted(p.name for p in WORLDS.glob("*.yaml"))
    assert set(PAPER_WORLDS) <= set(names)
    installed = installed_worlds()
    assert sorted(installed) == names
    for name in names:
        assert installed[name] == (WORLDS / name).read_bytes()


def test_the_build_maps_the_worlds_folder_into_the_package_and_finds_every_other_package():
    setup = (ROOT / "setup.py").read_text()
    assert 'package_dir={"herdphys.worlds": "worlds"}' in setup
    assert 'find_packages(include=["herdphys", "herdphys.*"])' in setup
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "packages" not in config      # setup.py's list, so a new package is never left out
    assert config["package-data"]["herdphys.worlds"] == ["*.yaml"]


def test_the_paper_finds_its_worlds_from_an_unrelated_folder(tmp_path, monkeypatch):
    from herdphys.experiments.paper.run import PaperSettings, plan_paper

    monkeypatch.chdir(tmp_path)
    folder = worlds_folder()
    assert folder.resolve() == shipped_worlds().resolve()
    plan = plan_paper(PaperSettings.choose(True), folder)
    assert plan.size > 0


def test_calibrate_runs_from_an_unrelated_folder_on_the_shipped_world(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("calibrate", "--leaders", "1", "2", "--runs", "1", "--workers", "1",
                       "--set", "herd.count=8", "--out", "cal", "--quiet")
    assert (code, err) == (0, "")
    data = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert data["slope"] > 0


def test_a_docs_world_path_names_the_shipped_world_when_the_folder_has_none(tmp_path,
                                                                            monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert find_world("worlds/paper-fixed-gain.yaml") == str(
        shipped_worlds() / "paper-fixed-gain.yaml")
    code, out, _ = cli("check", "worlds/paper-fixed-gain.yaml")
    assert code == 0 and "paper-fixed-gain: 30 cows" in out
    (tmp_path / "worlds").mkdir()     # a file of that name here is the one used
    (tmp_path / "worlds" / "paper-fixed-gain.yaml").write_text("name: mine\n")
    assert find_world("worlds/paper-fixed-gain.yaml") == "worlds/paper-fixed-gain.yaml"
    assert find_world("elsewhere/paper-fixed-gain.yaml") == "elsewhere/paper-fixed-gain.yaml"
    code, _, err = cli("check", "nope.yaml")
    assert code == 2 and err == "error: nope.yaml: no such file\n"


def test_python_finds_the_shipped_worlds_from_any_folder_as_the_command_line_does(tmp_path,
                                                                                 monkeypatch):
    pytest.importorskip("gymnasium")
    pytest.importorskip("pettingzoo")
    import gymnasium

    from herdphys.envs import parallel_env
    monkeypatch.chdir(tmp_path)
    assert load_world("worlds/crossing.yaml").name == load_world(WORLDS / "crossing.yaml").name
    assert load_world("crossing.yaml").herd.count == load_world(WORLDS / "crossing.yaml").herd.count
    env = gymnasium.make("herdphys/Herding-v0", world="worlds/rl-bend.yaml")
    assert env.reset(seed=0)[0] is not None
    env.close()
    assert parallel_env(world="worlds/rl-bend.yaml").reset(seed=0)[0]
    with pytest.raises(WorldError, match=r"nope\.yaml"):
        load_world("worlds/nope.yaml")


def write_adaptive(folder, prediction: str):
    folder.mkdir(parents=True, exist_ok=True)
    text = ADAPTIVE.read_text().replace("prediction: {slope: 0.0102, intercept: -0.0013}",
                                        f"prediction: {prediction}")
    path = folder / "world.yaml"
    path.write_text(text)
    return path


def test_a_calibration_file_named_in_a_world_is_read_beside_the_world(tmp_path, monkeypatch):
    world_path = write_adaptive(tmp_path / "study", "calibration.json")
    (tmp_path / "study" / "calibration.json").write_text('{"slope": 0.011, "intercept": -0.001}')
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    world = load_world(world_path)
    prediction = world.controller.prediction
    assert (prediction.slope, prediction.intercept) == (0.011, -0.001)
    assert prediction.calibration == str(tmp_path / "study" / "calibration.json")
    # The resolved world (a run folder's world.yaml) holds the numbers: it reruns from anywhere.
    resolved = tmp_path / "run" / "world.yaml"
    resolved.parent.mkdir()
    resolved.write_text(dump_world(world))
    (tmp_path / "study" / "calibration.json").unlink()
    monkeypatch.chdir(tmp_path)
    assert load_world(resolved) == world


def test_a_calibration_file_given_with_set_is_read_from_the_current_folder(tmp_path,
                                                                           monkeypatch):
    (tmp_path / "cal.json").write_text('{"slope": 0.012, "intercept": 0.0}')
    monkeypatch.chdir(tmp_path)
    world = load_world(ADAPTIVE, ["controller.prediction=cal.json"])
    assert world.controller.prediction.slope == 0.012
    assert world.controller.prediction.calibration == str(tmp_path / "cal.json")


def test_a_calibration_file_missing_beside_the_world_names_where_it_was_looked_for(tmp_path):
    world_path = write_adaptive(tmp_path / "study", "calibration.json")
    with pytest.raises(WorldError) as caught:
        load_world(world_path)
    assert caught.value.lines() == [
        f"{world_path}: controller.prediction: calibration file "
        f"'{tmp_path / 'study' / 'calibration.json'}' does not exist"]


def test_version_prints_the_installed_version():
    expected = f"herdphys {importlib.metadata.version('herdphys')}\n"
    assert cli("--version") == (0, expected, "")
    done = run_cli("--version")
    assert (done.returncode, done.stdout) == (0, expected)

