"""The run folder: what it holds, when it is complete, and how a run ends."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from herdphys.io.loading import load_world, parse_world
from herdphys.run import run_world
from tests.conftest import (
    PAPER_WORLD,
    as_at_a_terminal,
    let_it_work,
    minimal_world,
    run_cli,
    wait_for,
)

METRICS = ("reached_goal", "time_to_goal", "steps", "sim_time", "max_path_deviation",
           "fraction_outside_bounds", "mean_lead_distance", "danger", "min_cow_distance",
           "wall_time_s", "steps_per_second", "complete")


def test_a_headless_run_writes_world_metrics_and_trajectory(tmp_path):
    out = tmp_path / "run"
    done = run_cli(PAPER_WORLD, "--headless", "--out", out, "--set", "time.duration=95",
                   "--set", "output.record_every=10")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "trajectory.npz",
                                                     "world.yaml"]
    metrics = json.loads((out / "metrics.json").read_text())
    for key in METRICS:
        assert key in metrics
    assert metrics["complete"] is True and metrics["steps"] == 95
    assert set(metrics["danger"]) == {"D1", "D2", "D3", "D4"}
    assert set(metrics["danger"]["D1"]) >= {"entries", "cow_seconds"}

    traj = np.load(out / "trajectory.npz")
    # Every 10 steps, the first and the last: 0, 10, ..., 90, 95.
    assert traj["t"].tolist() == [*range(0, 91, 10), 95]
    assert traj["cows"].shape == (11, 30, 2)
    assert traj["cow_velocities"].shape == (11, 30, 2)
    assert traj["robots"].shape == (11, 5, 2)
    assert traj["herd_center"].shape == (11, 2)
    np.testing.assert_allclose(traj["herd_center"], traj["cows"].mean(axis=1), atol=1e-9)

    resolved = yaml.safe_load((out / "world.yaml").read_text())
    assert resolved["time"]["duration"] == 95 and resolved["seed"] == 0
    assert resolved["herd"]["model"]["damping"] == 0.9294   # defaults written out
    # The summary table names the headline numbers.
    for label in ("reached goal", "max path deviation", "mean lead distance", "danger D1"):
        assert label in done.stdout


def test_a_non_empty_folder_is_refused_without_force(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    refused = run_cli(PAPER_WORLD, "--headless", "--out", out, "--set", "time.duration=5")
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1 and "--force" in refused.stderr
    forced = run_cli(PAPER_WORLD, "--headless", "--out", out, "--set", "time.duration=5",
                     "--force", "--quiet")
    assert forced.returncode == 0 and forced.stdout == ""
    assert (out / "notes.txt").exists() and (out / "metrics.json").exists()


def test_the_run_ends_when_the_herd_centre_reaches_the_goal():
    world = load_world(PAPER_WORLD, ["controller.k_L=2"])
    metrics = run_world(world, record=False).metrics
    assert metrics["reached_goal"] and metrics["end_reason"] == "goal"
    assert metrics["time_to_goal"] == metrics["sim_time"] < world.time.duration


def test_an_interrupted_run_keeps_what_it_recorded_and_says_incomplete(tmp_path):
    def ctrl_c_at_step_50(row, sim):
        if row["step"] >= 50:
            raise KeyboardInterrupt

    world = load_world(PAPER_WORLD, ["output.record_every=5"])
    result = run_world(world, out=tmp_path / "run", observers=[ctrl_c_at_step_50])
    assert result.interrupted and result.exit_code == 130
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["complete"] is False and metrics["end_reason"] == "interrupted"
    assert np.load(tmp_path / "run" / "trajectory.npz")["t"][-1] == 50


def overflowing_world() -> dict:
    """Two cows 0.5 m apart with a repulsion so large that their velocity overflows."""
    return minimal_world(herd={"positions": [[100, 100], [100.5, 100]],
                               "model": {"theta2": 1e308}})


def test_a_non_finite_state_is_a_simulation_fault_with_its_step(tmp_path, write_world):
    path = write_world(overflowing_world())
    done = run_cli(path, "--headless", "--out", tmp_path / "run")
    assert done.returncode == 1
    assert "simulation fault at step 1: cow 0 has a non-finite state" in done.stderr
    assert "Traceback" not in done.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["complete"] is False and metrics["end_reason"] == "fault"
    assert "step 1" in metrics["error"]


@pytest.mark.parametrize("record_every", [1, 7])
def test_metrics_do_not_depend_on_how_often_the_trajectory_is_recorded(record_every):
    raw = minimal_world(
        time={"dt": 1.0, "duration": 300},
        robots={"count": 2, "start": {"center": [130, 100], "radius": 1}},
        path={"waypoints": [[100, 100], [190, 100]], "bound": 5},
        danger=[{"name": "d", "circle": {"center": [100, 100], "radius": 4}}],
        controller={"method": "fixed_gain", "k_L": 1.0},
        output={"record_every": record_every},
    )
    base = {**raw, "output": {"record_every": 1}}
    a = run_world(parse_world(raw, "w"), record=True).metrics
    b = run_world(parse_world(base, "w"), record=True).metrics
    for key in ("max_path_deviation", "fraction_outside_bounds", "mean_lead_distance",
                "danger", "min_cow_distance", "mean_gain"):
        assert a[key] == b[key]


def test_ctrl_c_ends_a_cli_run_with_exit_130_and_an_incomplete_folder(tmp_path):
    """A real SIGINT, sent while the run is under way."""
    import os
    import signal
    import subprocess
    import sys
    out = tmp_path / "run"
    env = {**os.environ}
    env.pop("DISPLAY", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "herdphys", str(PAPER_WORLD), "--headless", "--out", str(out),
         "--set", "goal=null", "--set", "time.duration=20000000"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        preexec_fn=as_at_a_terminal)
    wait_for(lambda: (out / "world.yaml").exists(), proc)
    let_it_work(proc, 1.0)   # past the first steps, however busy the machine is
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate()
    assert proc.returncode == 130
    assert "Traceback" not in stderr and "interrupted" in stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["complete"] is False and metrics["end_reason"] == "interrupted"
    assert metrics["steps"] > 0
    assert len(np.load(out / "trajectory.npz")["t"]) > 1


def test_run_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    run_world(load_world(PAPER_WORLD, ["time.duration=3"]), out=tmp_path / "run")
    mask = os.umask(0)
    os.umask(mask)
    for name in ("world.yaml", "metrics.json", "trajectory.npz"):
        mode = stat.S_IMODE((tmp_path / "run" / name).stat().st_mode)
        assert mode == 0o666 & ~mask


def test_every_metric_of_metrics_json_is_on_the_terminal_under_a_label_that_names_it(tmp_path):
    """A layer's telemetry too; a metric without a line of its own says where it is shown."""
    from herdphys.commands.run import summary_table
    from herdphys.engine.metrics import SHIPPED
    from herdphys.engine.reporter import RESERVED
    from herdphys.engine.run_metrics import reporter_classes

    world = load_world(PAPER_WORLD, ["physics.collisions=true", "time.duration=30",
                                     "controller.collision_aware=[gentle]"])
    metrics = run_world(world, record=False).metrics
    metrics["cows_apart_at_end"] = 1      # as a run whose last state has a cow apart
    table = summary_table(metrics, tmp_path)
    lines = dict(line.split("  ", 1) for line in table.splitlines())
    labels = {label.strip(): text.strip() for label, text in lines.items()}
    assert labels["cows left behind"] == str(metrics["cows_left_behind"])
    assert labels["cows apart at end"] == "1"
    assert labels["mean gentle limited"] == f"{metrics['mean_gentle_limited']:.3f}"
    reporters = {r.name: r for r in reporter_classes()}
    for key in metrics:
        if key in RESERVED:
            continue
        reporter = reporters.get(key)
        if reporter is None:
            assert key.replace("_", " ") in labels, key
        elif reporter.terminal:
            assert any(label.startswith(reporter.label or key.replace("_", " "))
                       for label in labels), key
        else:
            assert reporter.elsewhere, key
    assert all(r.terminal or r.elsewhere for r in SHIPPED)
