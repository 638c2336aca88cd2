"""Controllers from plugins: world files, --plugin, entry points, errors, sweeps on workers."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest
import yaml

from herdphys.controllers import CONTROLLERS
from herdphys.experiments.batch.sweep import run_sweep
from herdphys.io import plugins
from herdphys.io.loading import load_world
from tests.conftest import ROOT, minimal_world, run_cli

PLUGINS = ROOT / "tests" / "plugins"


def plugin_world(tmp_path: Path, method: str = "drive", copy: bool = False,
                 **controller: object) -> Path:
    """A world naming the drive plugin: a copy beside it, by a relative path (``copy``; a new
    process only, as a second file registering ``drive`` is refused), or the one in tests/."""
    if copy:
        shutil.copy(PLUGINS / "drive.py", tmp_path / "my_controllers.py")
    ref = "my_controllers.py" if copy else str(PLUGINS / "drive.py")
    world = minimal_world(robots={"count": 1, "start": {"center": [100, 100], "radius": 0}},
                          controller={"method": method, **controller}, plugins=[ref])
    path = tmp_path / "wander.yaml"
    path.write_text(yaml.safe_dump(world, sort_keys=False))
    return path


def test_a_world_file_names_its_plugin_and_the_run_says_which_file_it_imports(tmp_path):
    world = plugin_world(tmp_path, copy=True, velocity=[0.5, 0.0])
    done = run_cli(world, "--headless", "--quiet", "--out", tmp_path / "run", cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert f"plugin: importing {tmp_path / 'my_controllers.py'}" in done.stderr
    resolved = yaml.safe_load((tmp_path / "run" / "world.yaml").read_text())
    assert resolved["plugins"] == [str(tmp_path / "my_controllers.py")]
    # render and plot of the run find the controller through the run's own world.yaml
    assert run_cli("plot", tmp_path / "run", "--out", tmp_path / "figs").returncode == 0


def test_every_command_takes_plugin(tmp_path):
    world = minimal_world(controller={"method": "drive"}, robots={
        "count": 1, "start": {"center": [100, 100], "radius": 0}})
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(world))
    drive = PLUGINS / "drive.py"
    assert run_cli("check", path).returncode == 2          # unknown without the plugin
    checked = run_cli("check", path, "--plugin", drive)
    assert checked.returncode == 0 and "drive" in checked.stdout
    ran = run_cli(path, "--headless", "--quiet", "--out", tmp_path / "run", "--plugin", drive)
    assert ran.returncode == 0, ran.stderr
    swept = run_cli("sweep", path, "--seeds", "2", "--out", tmp_path / "sweep", "--workers",
                    "1", "--quiet", "--plugin", drive)
    assert swept.returncode == 0, swept.stderr


@pytest.mark.parametrize(("plugin", "message"), [
    ("broken.py", "failed to import: ModuleNotFoundError: No module named "
                  "'a_module_that_does_not_exist'"),
    ("takes_fixed_gain.py", "controller 'fixed_gain' is already registered"),
    ("missing.py", "plugin file 'missing.py' not found"),
    ("no.such.module", "no module named 'no.such.module'"),
], ids=["does not import", "name taken", "no such file", "no such module"])
def test_a_plugin_that_cannot_be_loaded_is_a_one_line_error(tmp_path, plugin, message):
    ref = plugin if "." in plugin and not plugin.endswith(".py") else str(PLUGINS / plugin)
    if plugin == "missing.py":
        ref = "missing.py"
    done = run_cli("check", ROOT / "worlds" / "paper-fixed-gain.yaml", "--plugin", ref,
                   cwd=tmp_path)
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and message in errors[0], done.stderr
    assert "Traceback" not in done.stderr


def test_a_controller_that_raises_is_a_fault_naming_it_and_the_step_with_its_traceback(tmp_path):
    world = minimal_world(robots={"count": 1, "start": {"center": [100, 100], "radius": 0}},
                          controller={"method": "explode", "at_step": 5})
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(world))
    done = run_cli(path, "--headless", "--quiet", "--out", tmp_path / "run", "--plugin",
                   PLUGINS / "misbehaving.py")
    assert done.returncode == 1
    assert "Traceback" in done.stderr and "misbehaving.py" in done.stderr
    assert ("error: simulation fault at step 5: controller 'explode' raised in command(): "
            "ZeroDivisionError: the user's own bug") in done.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["complete"] is False and metrics["end_reason"] == "fault"


def test_a_sweep_on_worker_processes_ships_a_file_plugin_to_them(tmp_path):
    world = plugin_world(tmp_path, velocity=[0.2, 0.0])
    serial = run_sweep(world, {"controller.velocity": ["[0.1, 0.0]", "[0.3, 0.0]"]}, seeds=2,
                       executor="serial")
    pooled = run_sweep(world, {"controller.velocity": ["[0.1, 0.0]", "[0.3, 0.0]"]}, seeds=2,
                       executor="processes", workers=2)
    assert pooled.failed == 0
    assert [r["mean_lead_distance"] for r in pooled.rows] == [
        r["mean_lead_distance"] for r in serial.rows]
    assert [r["cows"] for r in pooled.rows] == [10, 10, 10, 10]


def test_a_sweep_on_dask_ships_a_file_plugin_to_its_workers(tmp_path):
    pytest.importorskip("distributed")
    world = plugin_world(tmp_path)
    result = run_sweep(world, seeds=2, executor="dask-local", workers=1)
    assert result.failed == 0 and len(result.rows) == 2


def test_an_installed_package_registers_through_the_entry_point_group(tmp_path, monkeypatch):
    package = tmp_path / "site"
    (package / "herd_extras").mkdir(parents=True)
    (package / "herd_extras" / "__init__.py").write_text(
        (PLUGINS / "drive.py").read_text().replace('"drive"', '"drive_installed"'))
    dist = package / "herd_extras-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: herd-extras\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(
        "[herdphys.controllers]\ndrive_installed = herd_extras\n")
    monkeypatch.syspath_prepend(str(package))
    monkeypatch.setattr(plugins, "_entry_points_loaded", False)
    world = tmp_path / "w.yaml"
    world.write_text(yaml.safe_dump(minimal_world(
        robots={"count": 1, "start": {"center": [100, 100], "radius": 0}},
        controller={"method": "drive_installed"})))
    loaded = load_world(world)
    assert loaded.controller.method == "drive_installed"
    assert "drive_installed" in CONTROLLERS
    CONTROLLERS.remove("drive_installed")
    monkeypatch.delitem(sys.modules, "herd_extras")


def test_a_subclass_of_method_3_draws_and_steers_by_its_own_field():
    from typing import Literal

    from herdphys.controllers import register
    from herdphys.controllers.potential_field import PotentialField, PotentialFieldSpec
    from herdphys.io.loading import parse_world
    from herdphys.model.fields import Field

    class StrongGoalSpec(PotentialFieldSpec):
        method: Literal["strong_goal"] = "strong_goal"   # type: ignore[assignment]
        k_goal: float = 7.0

    if "strong_goal" not in CONTROLLERS:
        register(StrongGoalSpec, PotentialField)
    raw = minimal_world(robots={"count": 1, "start": {"center": [100, 100], "radius": 0}},
                        goal={"center": [180, 100], "radius": 10},
                        controller={"method": "strong_goal"})
    world = parse_world(raw, "subclass")
    assert Field.from_world(world).k_goal == 7.0
    from herdphys.render.scene import field_direction_for

    assert field_direction_for(world) is not None
