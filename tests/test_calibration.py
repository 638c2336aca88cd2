"""The herd-prediction calibration (section V.A): approach speed against number of leaders."""

from __future__ import annotations

import json

import numpy as np
import pytest

from herdphys.cli import main as cli
from herdphys.experiments.paper.calibration import calibrate, fit_line, fit_speed
from herdphys.io.loading import load_world
from herdphys.model.prediction import PAPER_SLOPE
from tests.conftest import WORLDS

CALIBRATION = WORLDS / "calibration.yaml"


def worlds(leaders, mode="paper"):
    collisions = "true" if mode == "contact" else "false"
    return {n: load_world(CALIBRATION, [f"robots.count={n}", f"physics.collisions={collisions}"])
            for n in leaders}


def test_in_paper_mode_the_fit_lands_within_ten_percent_of_the_papers_slope():
    """The command's own protocol (n = 1..8, 5 seeds each): cheap enough to run in full."""
    result = calibrate(worlds(range(1, 9)), runs=5, workers=2)
    slope, intercept, r2 = result.fit()
    assert slope == pytest.approx(PAPER_SLOPE, rel=0.10)
    assert r2 > 0.98
    assert abs(intercept) < 0.005
    assert all(c.reached_stop for c in result.curves)


def test_the_results_do_not_depend_on_the_number_of_workers():
    one = calibrate(worlds([4, 8]), runs=2, workers=1)
    two = calibrate(worlds([4, 8]), runs=2, workers=2)
    assert [(c.n, c.seed) for c in one.curves] == [(c.n, c.seed) for c in two.curves]
    for a, b in zip(one.curves, two.curves, strict=True):
        np.testing.assert_array_equal(a.separation, b.separation)
    assert one.to_json()["per_n"] == two.to_json()["per_n"]


def test_every_number_of_leaders_gets_the_same_seeds():
    result = calibrate(worlds([6, 8]), runs=2, workers=1)
    rows = result.per_n()
    assert rows[0]["seeds"] == rows[1]["seeds"] == list(result.seeds)
    assert len(set(result.seeds)) == 2


def test_a_contact_mode_calibration_runs_the_colliding_herd():
    result = calibrate(worlds([6, 8], mode="contact"), runs=1, workers=1)
    assert result.mode == "contact"
    assert all(0.03 < c.speed < 0.12 for c in result.curves)


def test_line_fit_and_speed_fit_by_hand():
    assert fit_line([1, 2, 3], [3, 5, 7]) == pytest.approx((2.0, 1.0, 1.0))
    slope, intercept, r2 = fit_line([0, 1, 2, 3], [0, 1, 1, 2])
    assert (slope, intercept) == pytest.approx((0.6, 0.1))
    assert r2 == pytest.approx(0.9)
    t = np.arange(0.0, 500.0, 10.0)
    separation = np.where(t < 70, 100.0, 100.0 - 0.05 * (t - 70))   # at rest, then walking
    speed, points = fit_speed(t, separation, warmup=70.0)
    assert speed == pytest.approx(0.05)
    assert points == np.count_nonzero(t >= 70)


def calibrate_cli(capsys, *args):
    """Run ``herdphys calibrate ARGS`` in this process: (exit code, stdout, stderr)."""
    code = cli(["calibrate", "--workers", "1", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_command_writes_the_fit_the_curves_and_the_figures(tmp_path, capsys):
    out = tmp_path / "cal"
    code, stdout, stderr = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "2",
                                         "--out", out)
    assert code == 0, stderr
    assert "fit:   v_n =" in stdout
    data = json.loads((out / "calibration.json").read_text())
    assert {"slope", "intercept", "r2", "per_n", "seeds", "mode"} <= set(data)
    assert [row["n"] for row in data["per_n"]] == [6, 8]
    assert all(len(row["speeds"]) == 2 and row["speed_std"] >= 0 for row in data["per_n"])
    assert data["mode"] == "paper"
    csv = (out / "separation.csv").read_text().splitlines()
    assert csv[0] == "n,seed_index,seed,t,separation"
    assert {line.split(",")[0] for line in csv[1:]} == {"6", "8"}
    for name in ("fig5_separation.png", "fig6_mean_separation.png",
                 "fig7_speed_vs_leaders.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"

    # Method 2 takes its v_n from the file.
    world = load_world(WORLDS / "paper-adaptive-gain.yaml",
                       [f"controller.prediction={out / 'calibration.json'}"])
    assert world.controller.prediction.slope == pytest.approx(data["slope"])
    assert world.controller.prediction.calibration == str(out / "calibration.json")


@pytest.mark.parametrize("args", [
    ["--leaders", "4"], ["--runs", "0"], ["--leaders", "0", "3"], ["--mode", "solid"],
    ["--world", "no-such.yaml"], ["--set", "herd.start.center=[195, 200]"],
], ids=["one n", "no runs", "zero leaders", "bad mode", "no world", "herd at the leaders"])
def test_the_command_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys, args):
    out = tmp_path / "cal"
    code, _, stderr = calibrate_cli(capsys, *args, "--out", out)
    assert code == 2
    assert stderr.startswith("error: ") and len(stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_calibration_json_is_the_same_bytes_whatever_the_executor(tmp_path, capsys):
    for executor, workers in (("serial", "1"), ("processes", "2")):
        code, _, stderr = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "2",
                                        "--executor", executor, "--workers", workers,
                                        "--quiet", "--out", tmp_path / executor)
        assert code == 0, stderr
    for name in ("calibration.json", "separation.csv"):
        assert (tmp_path / "serial" / name).read_bytes() == \
            (tmp_path / "processes" / name).read_bytes()


def test_an_interrupted_calibration_goes_on_to_the_same_file(tmp_path, capsys, monkeypatch):
    from herdphys.commands.calibrate import UNFINISHED
    from herdphys.experiments.paper import calibration

    args = ("--leaders", "6", "8", "--runs", "2", "--executor", "serial", "--quiet")
    code, _, _ = calibrate_cli(capsys, *args, "--out", tmp_path / "whole")
    assert code == 0
    assert not (tmp_path / "whole" / UNFINISHED).exists()

    real, ran = calibration.separation_curve, []

    def stopped_at_the_third(task):
        if len(ran) == 2:
            raise KeyboardInterrupt
        ran.append(task)
        return real(task)

    monkeypatch.setattr(calibration, "separation_curve", stopped_at_the_third)
    code, _, stderr = calibrate_cli(capsys, *args, "--out", tmp_path / "stopped")
    assert code == 130 and "2 of 4 runs are kept" in stderr
    assert not (tmp_path / "stopped" / "calibration.json").exists()

    monkeypatch.setattr(calibration, "separation_curve", lambda task: ran.append(task)
                        or real(task))
    code, _, stderr = calibrate_cli(capsys, *args, "--out", tmp_path / "stopped")
    assert code == 0, stderr
    assert len(ran) == 4                       # two before the stop, the other two after
    for name in ("calibration.json", "separation.csv"):
        assert (tmp_path / "whole" / name).read_bytes() == \
            (tmp_path / "stopped" / name).read_bytes()
    assert not (tmp_path / "stopped" / UNFINISHED).exists()


def test_an_interrupted_calibration_refuses_other_arguments(tmp_path, capsys, monkeypatch):
    from herdphys.experiments.paper import calibration

    def stopped(task):
        raise KeyboardInterrupt

    real = calibration.separation_curve
    calls = []
    monkeypatch.setattr(calibration, "separation_curve",
                        lambda task: stopped(task) if calls else calls.append(task) or real(task))
    out = tmp_path / "cal"
    code, _, _ = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "1", "--out", out)
    assert code == 130
    code, _, stderr = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "2", "--out", out)
    assert code == 2 and "holds a calibration with other arguments" in stderr
    assert len(stderr.strip().splitlines()) == 1


def test_the_command_refuses_a_folder_that_holds_something_else(tmp_path, capsys):
    (tmp_path / "old.txt").write_text("x")
    code, _, stderr = calibrate_cli(capsys, "--out", tmp_path)
    assert code == 2 and "not empty" in stderr


def test_the_slopes_interval_comes_from_the_runs_scatter_and_needs_three_runs():
    result = calibrate(worlds([6, 8]), runs=1, workers=1)
    assert result.slope_interval() is None          # two points: a line, and no scatter
    result = calibrate(worlds([4, 6, 8]), runs=2, workers=1)
    lo, hi = result.slope_interval()
    slope, _, _ = result.fit()
    assert lo < slope < hi
    n = np.array([c.n for c in result.curves], dtype=float)
    v = np.array([c.speed for c in result.curves])
    fitted = np.polyfit(n, v, 1, cov=True)[1]       # numpy's own standard error, t with 4 df
    assert (hi - lo) / 2 == pytest.approx(2.7764451 * np.sqrt(fitted[0, 0]), rel=1e-6)


def test_the_command_says_when_its_runs_are_too_few_to_compare_with_the_paper(tmp_path,
                                                                              capsys):
    code, stdout, _ = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "1",
                                    "--out", tmp_path / "one")
    assert code == 0
    assert "2 runs are too few to compare with the paper" in stdout
    code, stdout, _ = calibrate_cli(capsys, "--leaders", "6", "8", "--runs", "2",
                                    "--out", tmp_path / "two")
    assert code == 0
    line = next(text for text in stdout.splitlines() if "slope 95% interval" in text)
    assert "from 4 runs" in line and "this fit has n = 6, 8 only" in line
    data = json.loads((tmp_path / "two" / "calibration.json").read_text())
    assert len(data["slope_interval"]) == 2
