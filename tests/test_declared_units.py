"""A plugin's metric and a plugin controller's telemetry describe themselves once (unit, label,
which way is better), and every table, figure, report and summary reads that declaration."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
import yaml

from herdphys.io.loading import load_world
from herdphys.io.record import load_trajectory
from herdphys.run import run_world
from herdphys.schema.rows import telemetry_names
from tests.conftest import minimal_world, run_cli

PLUGIN = '''
from typing import Literal

from herdphys import Controller, ControllerSpec, Reporter, Telemetry, register, register_metric


@register_metric
class QuietSeconds(Reporter):
    """Seconds the leader stood still: a metric only this file knows."""

    name = "leader_quiet_seconds"
    unit = "quiet s"
    label = "leader quiet"
    better = "higher"
    meaning = "the time the leader stood still"

    def reset(self, state):
        self.total = 0.0

    def observe(self, state):
        if state.robots.size and not state.robot_velocities[0].any():
            self.total += state.dt

    def result(self):
        return self.total


class CreepSpec(ControllerSpec):
    method: Literal["creep"] = "creep"
    speed: float = 0.5


class Creep(Controller):
    """The leader creeps east, then stands; its telemetry is how far it has gone."""

    telemetry_names = (Telemetry("crept", unit="m", label="crept so far", tex="crept $c$"),)

    def reset(self, state):
        self.start = float(state.robots[0, 0])

    def leader_velocity(self, state):
        self.telemetry[0] = float(state.robots[0, 0]) - self.start
        return (self.spec.speed if state.t < 20 else 0.0, 0.0)


register(CreepSpec, Creep)
'''


def creep_world(tmp_path: Path, speed: float = 0.5) -> Path:
    (tmp_path / "creep.py").write_text(PLUGIN)
    world = minimal_world(plugins=["creep.py"], time={"dt": 1.0, "duration": 40},
                          robots={"count": 1, "start": {"center": [60, 100], "radius": 1}},
                          controller={"method": "creep", "speed": speed})
    path = tmp_path / "creep.yaml"
    path.write_text(yaml.safe_dump(world, sort_keys=False))
    return path


def test_a_plugin_metric_s_unit_label_and_direction_are_in_paired_csv_the_report_and_figures(
        tmp_path):
    world = creep_world(tmp_path)
    variants = tmp_path / "variants.yaml"
    variants.write_text(yaml.safe_dump({
        "worlds": ["creep.yaml"], "seeds": 2, "baseline": "slow",
        "metrics": ["leader_quiet_seconds", "mean_crept"],
        "variants": {"slow": {}, "fast": {"controller": {"speed": 1.5}}}}))
    assert world.exists()
    out = tmp_path / "out"
    done = run_cli("compare", variants, "--out", out, "--workers", "1", "--quiet")
    assert done.returncode == 0, done.stderr
    with open(out / "paired.csv", newline="") as fh:
        rows = {(r["world"], r["metric"]): r for r in csv.DictReader(fh)}
    quiet = rows[("creep", "leader_quiet_seconds")]
    assert (quiet["better"], quiet["unit"], quiet["label"]) == ("higher", "quiet s",
                                                                "leader quiet")
    crept = rows[("creep", "mean_crept")]         # a telemetry mean: no reporter declares it
    assert (crept["better"], crept["unit"], crept["label"]) == ("", "", "")
    report = (out / "report.md").read_text()
    assert "| `leader_quiet_seconds` (quiet s) |" in report
    assert ("- `leader_quiet_seconds`, leader quiet (quiet s, higher is better): the time the "
            "leader stood still") in report
    assert (out / "figures" / "leader_quiet_seconds.png").exists()


def test_a_shipped_metric_and_a_leaf_of_one_are_described_by_their_reporter():
    import herdphys.engine.metrics  # noqa: F401  (registers the shipped metrics)
    from herdphys.engine.reporter import describe

    said = describe("robot_cow_impulse_max")
    assert said is not None and (said.label, said.unit, said.better) == (
        "robot-cow impulse max", "N s", "lower")
    leaf = describe("danger.D1.closest_approach")
    assert leaf is not None and (leaf.unit, leaf.better) == ("m", "higher")
    assert describe("mean_gain") is None


def test_the_terminal_summary_shows_a_plugin_metric_and_telemetry_in_their_units(tmp_path):
    world = creep_world(tmp_path)
    done = run_cli(world, "--headless", "--out", tmp_path / "run")
    assert done.returncode == 0, done.stderr
    lines = {k.strip(): v.strip() for k, v in
             (line.split("  ", 1) for line in done.stdout.splitlines() if "  " in line)}
    assert lines["leader quiet"] == "20.000 quiet s"        # it stood from t = 20 to 40
    assert lines["mean crept"].endswith(" m")


@pytest.fixture
def forget_creep(monkeypatch):
    """The plugin registers in this process: forget it afterwards, so that no later run of
    the process reports its metric and no later sweep ships it to its workers."""
    monkeypatch.setattr("herdphys.io.plugins._loaded", {})
    yield
    from herdphys.controllers.base import CONTROLLERS
    from herdphys.engine.reporter import METRICS

    CONTROLLERS.remove("creep")
    METRICS.remove("leader_quiet_seconds")


def test_a_saved_run_keeps_a_plugin_controller_s_telemetry_units_for_the_plots(
        tmp_path, forget_creep):
    from herdphys.render.plots import timeseries_figure

    world = load_world(creep_world(tmp_path))
    run_world(world, out=tmp_path / "run")
    saved = load_trajectory(tmp_path / "run")
    (crept,) = telemetry_names(saved)
    assert (crept, crept.unit, crept.panel_label) == ("crept", "m", "crept so far")
    figure = timeseries_figure(world, saved)
    assert "crept $c$ (m)" in [ax.get_ylabel() for ax in figure.axes]
