"""Sweeps: the grid, the seeds, resuming, failed runs, and the same bits on every executor."""

from __future__ import annotations

import json
import shlex
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from herdphys.cli import main as cli_main
from herdphys.experiments.batch.columns import TIMING
from herdphys.experiments.batch.executors import make_executor
from herdphys.experiments.batch.plan import parse_grid_option, plan_sweep
from herdphys.experiments.batch.stats import summarize, summarize_proportion, t_quantile_975
from herdphys.experiments.batch.sweep import (
    SweepInterrupted,
    comparable,
    load_results,
    run_one,
    run_sweep,
)
from herdphys.schema.errors import UsageError
from tests.conftest import PAPER_WORLD, run_cli

SHORT = ["time.duration=200"]
GRID = {"controller.k_L": [1, 5], "physics.collisions": [False, True]}


def stripped(path: Path) -> list[str]:
    """A results.csv's lines without the two timing columns (always the last two)."""
    lines = path.read_text().splitlines()
    assert lines[0].split(",")[-2:] == list(TIMING)
    return [line.rsplit(",", 2)[0] for line in lines]


class Counting:
    """A run function that records which runs it was given."""

    def __init__(self) -> None:
        self.keys: list[tuple[tuple[str, ...], int]] = []

    def __call__(self, run):
        self.keys.append(run.key)
        return run_one(run)


class InterruptAfter(Counting):
    """Ctrl-C after ``n`` runs."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n

    def __call__(self, run):
        if len(self.keys) == self.n:
            raise KeyboardInterrupt
        return super().__call__(run)


def explode_on_second_seed(run):
    if run.seed_index == 1:
        raise RuntimeError("controller lost its path")
    return run_one(run)


# The grid and the seeds

def test_the_grid_expands_to_every_combination_times_every_seed(monkeypatch):
    # A sweep ships the plugins its process loaded; other tests' plugins are no part of it.
    monkeypatch.setattr("herdphys.io.plugins._loaded", {})
    plan = plan_sweep(PAPER_WORLD, {"controller.k_L": [1, 2, 3], "physics.collisions": [False,
                                                                                       True]},
                      seeds=4, overrides=SHORT)
    runs = plan.runs()
    assert [(r.values, r.seed_index) for r in runs] == [
        ((k, c), s) for k in ("1", "2", "3") for c in ("false", "true") for s in range(4)]
    for run in runs:
        assert run.world.controller.k_L == float(run.values[0])
        assert run.world.physics.collisions is (run.values[1] == "true")
        assert run.world.time.duration == 200
        assert run.world.seed == run.seed
    assert plan.command(runs[5]) == (
        f"python -m herdphys {PAPER_WORLD} --set time.duration=200 --set controller.k_L=1 "
        f"--set physics.collisions=true --seed {runs[5].seed} --headless")


def test_every_combination_runs_on_the_same_seeds_derived_from_the_base_seed():
    plan = plan_sweep(PAPER_WORLD, {"controller.k_L": [1, 2]}, seeds=3, overrides=SHORT,
                      base_seed=7)
    children = np.random.SeedSequence(7).spawn(3)
    expected = [int(c.generate_state(1, dtype=np.uint64)[0]) >> 1 for c in children]
    by_combo = [[r.seed for r in plan.runs() if r.combo == c] for c in (0, 1)]
    assert by_combo == [expected, expected]
    assert len(set(expected)) == 3
    assert plan_sweep(PAPER_WORLD, seeds=1, overrides=SHORT).base_seed == 0   # the world's
    more = plan_sweep(PAPER_WORLD, {"controller.k_L": [1, 2]}, seeds=5, overrides=SHORT,
                      base_seed=7)
    assert more.seeds[:3] == tuple(expected)


def test_grid_values_are_yaml_split_at_commas_outside_brackets():
    assert parse_grid_option("controller.k_L=1, 2,3").values == ("1", "2", "3")
    assert parse_grid_option("herd.start.center=[50, 50],[60,60]").values == (
        "[50, 50]", "[60,60]")


@pytest.mark.parametrize(("grid", "message"), [
    ("controller.kL=1,2", "--grid: controller.kL: unknown key 'kL' (did you mean 'k_L'?)"),
    ("controller.k_L=1,-2", "--grid: controller.k_L: must be > 0 (value -2)"),
    ("physics.collisions=false,maybe", "--grid: physics.collisions: must be true or false"),
    ("controller.k_L", "--grid controller.k_L: expected KEY=VALUE1,VALUE2"),
    ("controller.k_L=1,,2", "--grid controller.k_L: empty value"),
    ("controller.k_L=1,1", "--grid controller.k_L: value 1 is given twice"),
    ("seed=1,2", "--grid seed: seeds come from --seeds"),
    ("herd.start.radius=25,2", "herd.start.radius: cannot place 30 cows"),
    ("controller.k_L=1 --executor dask:/host", "--executor dask:/host: expected processes"),
], ids=["unknown key", "bad value", "bad bool", "no values", "empty value", "twice", "seed",
        "crowded start", "bad executor"])
def test_bad_input_stops_the_sweep_before_any_run(tmp_path, capsys, grid, message):
    out = tmp_path / "sweep"
    code = cli_main(["sweep", str(PAPER_WORLD), "--grid", *grid.split(" "), "--seeds", "2",
                     "--set", "time.duration=200", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


# Results, failures, summary

def test_each_row_is_a_run_that_can_be_repeated_alone(tmp_path):
    result = run_sweep(PAPER_WORLD, {"controller.k_L": [1, 5]}, seeds=2, overrides=SHORT,
                       out=tmp_path / "sweep", executor="serial")
    row = result.text_rows[3]
    assert (row["controller.k_L"], row["seed_index"], row["status"]) == ("5", "1", "ok")
    run = result.plan.runs()[3]
    command = [*shlex.split(result.plan.command(run))[3:], "--quiet", "--out", tmp_path / "one"]
    assert run_cli(*command).returncode == 0
    alone = json.loads((tmp_path / "one" / "metrics.json").read_text())
    assert alone["seed"] == int(row["seed"])
    assert repr(alone["mean_lead_distance"]) == row["mean_lead_distance"]
    assert repr(alone["danger"]["D2"]["closest_approach"]) == row["danger.D2.closest_approach"]
    assert str(alone["steps"]) == row["steps"]


def test_a_run_that_faults_is_a_failed_row_and_the_sweep_goes_on(tmp_path):
    result = run_sweep(PAPER_WORLD, {"herd.model.theta2": ["0.0732", "1.0e+308"]}, seeds=2,
                       overrides=SHORT, out=tmp_path, executor="serial")
    rows = load_results(tmp_path)
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "failed"]
    for row in rows[2:]:
        assert row["error"].startswith("simulation fault at step ")
        assert "cow " in row["error"] and "faster than any body can" in row["error"]
        assert row["max_path_deviation"] == row["steps"] == ""
    assert rows[0]["error"] == ""
    assert result.failed == 2
    summary = {s["combo"]: s for s in result.summary}
    assert (summary[0]["runs_ok"], summary[0]["runs_failed"]) == (2, 0)
    assert (summary[1]["runs_ok"], summary[1]["runs_failed"]) == (0, 2)
    assert summary[1]["max_path_deviation.n"] == 0
    assert summary[1]["max_path_deviation.mean"] is None


def test_failed_runs_count_as_done_unless_retried(tmp_path):
    args = {"grid": {"herd.model.theta2": ["0.0732", "1.0e+308"]}, "seeds": 2,
            "overrides": SHORT, "out": tmp_path, "executor": "serial"}
    run_sweep(PAPER_WORLD, **args)
    before = stripped(tmp_path / "results.csv")
    assert run_sweep(PAPER_WORLD, **args).ran == 0
    again = Counting()
    retried = run_sweep(PAPER_WORLD, retry_failed=True, run=again, **args)
    assert again.keys == [(("1.0e+308",), 0), (("1.0e+308",), 1)]
    assert retried.failed == 2
    assert stripped(tmp_path / "results.csv") == before


def test_any_exception_in_a_run_is_a_failed_row(tmp_path):
    result = run_sweep(PAPER_WORLD, seeds=3, overrides=SHORT, out=tmp_path, executor="serial",
                       run=explode_on_second_seed)
    assert [r["status"] for r in result.rows] == ["ok", "failed", "ok"]
    assert result.rows[1]["error"] == "RuntimeError: controller lost its path"


def test_the_summary_holds_mean_std_and_interval_per_combination(tmp_path):
    result = run_sweep(PAPER_WORLD, {"controller.k_L": [1, 5]}, seeds=4, overrides=SHORT,
                       out=tmp_path, executor="serial")
    lead = [r["mean_lead_distance"] for r in result.rows if r["combo"] == 1]
    summary = result.summary[1]
    assert summary["controller.k_L"] == 5
    assert (summary["runs_ok"], summary["runs_failed"]) == (4, 0)
    mean, std = float(np.mean(lead)), float(np.std(lead, ddof=1))
    assert summary["mean_lead_distance.n"] == 4
    assert summary["mean_lead_distance.mean"] == pytest.approx(mean, rel=1e-12)
    assert summary["mean_lead_distance.std"] == pytest.approx(std, rel=1e-12)
    half = 3.182446305284263 * std / 2   # t(0.975, 3) s / sqrt(4)
    assert summary["mean_lead_distance.ci95_low"] == pytest.approx(mean - half, rel=1e-9)
    assert summary["mean_lead_distance.ci95_high"] == pytest.approx(mean + half, rel=1e-9)
    assert summary["reached_goal.mean"] == 0.0          # 200 s is too short to arrive
    assert summary["time_to_goal.n"] == 0
    assert "world.mean" not in summary


# Resume and the sweep folder

def test_an_interrupted_sweep_resumes_with_the_missing_runs_only(tmp_path):
    args = {"grid": GRID, "seeds": 3, "overrides": SHORT, "executor": "serial"}
    run_sweep(PAPER_WORLD, out=tmp_path / "whole", **args)
    cut = tmp_path / "cut"
    with pytest.raises(SweepInterrupted):
        run_sweep(PAPER_WORLD, out=cut, run=InterruptAfter(5), **args)
    assert len(load_results(cut)) == 5
    assert not (cut / "summary.csv").exists()

    again = Counting()
    resumed = run_sweep(PAPER_WORLD, out=cut, run=again, **args)
    all_keys = [r.key for r in resumed.plan.runs()]
    assert again.keys == all_keys[5:]
    assert resumed.ran == 7
    assert stripped(cut / "results.csv") == stripped(tmp_path / "whole" / "results.csv")
    assert (cut / "summary.csv").read_bytes() == (tmp_path / "whole" / "summary.csv").read_bytes()


def test_a_line_cut_short_by_a_crash_is_run_again(tmp_path):
    args = {"grid": GRID, "seeds": 2, "overrides": SHORT, "executor": "serial"}
    whole = tmp_path / "whole"
    run_sweep(PAPER_WORLD, out=whole, **args)
    crashed = tmp_path / "crashed"
    crashed.mkdir()
    shutil.copy(whole / "sweep.json", crashed)
    lines = (whole / "results.csv").read_text().splitlines(keepends=True)
    (crashed / "results.csv").write_text("".join(lines[:4]) + lines[4][:40])
    warnings: list[str] = []
    resumed = run_sweep(PAPER_WORLD, out=crashed, log=warnings.append, **args)
    assert resumed.ran == 5
    assert any("cut short" in w for w in warnings)
    assert stripped(crashed / "results.csv") == stripped(whole / "results.csv")


def test_a_sweep_folder_takes_more_seeds_but_refuses_other_arguments(tmp_path):
    world = tmp_path / "world.yaml"
    shutil.copy(PAPER_WORLD, world)
    out = tmp_path / "sweep"
    run_sweep(world, {"controller.k_L": [1, 2]}, seeds=2, overrides=SHORT, out=out,
              executor="serial")
    with pytest.raises(UsageError, match=r"other arguments \(--grid was"):
        run_sweep(world, {"controller.k_L": [1, 3]}, seeds=2, overrides=SHORT, out=out)
    with pytest.raises(UsageError, match="would drop runs"):
        run_sweep(world, {"controller.k_L": [1, 2]}, seeds=1, overrides=SHORT, out=out)
    more = run_sweep(world, {"controller.k_L": [1, 2]}, seeds=3, overrides=SHORT, out=out,
                     executor="serial")
    assert more.ran == 2 and len(more.rows) == 6
    world.write_text(world.read_text().replace("k_L: 3.0", "k_L: 4.0"))
    with pytest.raises(UsageError, match="the world file has changed"):
        run_sweep(world, {"controller.k_L": [1, 2]}, seeds=3, overrides=SHORT, out=out)
    fresh = run_sweep(world, {"controller.k_L": [1, 3]}, seeds=2, overrides=SHORT, out=out,
                      executor="serial", force=True)
    assert fresh.ran == 4 and len(load_results(out)) == 4


def test_a_folder_that_is_not_a_sweep_is_left_alone(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(UsageError, match=r"holds no sweep\.json"):
        run_sweep(PAPER_WORLD, seeds=1, overrides=SHORT, out=tmp_path)


def test_keep_runs_writes_one_run_folder_per_run(tmp_path):
    result = run_sweep(PAPER_WORLD, {"controller.k_L": [1, 2]}, seeds=2, overrides=SHORT,
                       out=tmp_path, executor="serial", keep_runs=True)
    runs = tmp_path / "runs"
    assert sorted(p.name for p in runs.iterdir()) == [
        "c000-seed0", "c000-seed1", "c001-seed0", "c001-seed1"]
    metrics = json.loads((runs / "c001-seed1" / "metrics.json").read_text())
    assert repr(metrics["mean_lead_distance"]) == result.text_rows[3]["mean_lead_distance"]
    assert (runs / "c001-seed1" / "trajectory.npz").is_file()


def test_without_keep_runs_there_are_no_run_folders(tmp_path):
    run_sweep(PAPER_WORLD, seeds=2, overrides=SHORT, out=tmp_path, executor="serial")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "results.csv", "summary.csv", "sweep.json"]


# Executors

def test_serial_process_pool_and_dask_sweeps_give_identical_results(tmp_path):
    args = {"grid": GRID, "seeds": 3, "overrides": SHORT}
    run_sweep(PAPER_WORLD, out=tmp_path / "serial", executor="serial", **args)
    pool = run_sweep(PAPER_WORLD, out=tmp_path / "pool", executor="processes", workers=2,
                     **args)
    dask = run_sweep(PAPER_WORLD, out=tmp_path / "dask", executor="dask-local", workers=2,
                     **args)
    assert pool.executor == "2 processes"
    assert dask.executor == "Dask LocalCluster (2 worker processes)"
    serial_rows = stripped(tmp_path / "serial" / "results.csv")
    assert len(serial_rows) == 13
    for name in ("pool", "dask"):
        assert stripped(tmp_path / name / "results.csv") == serial_rows, name
        assert ((tmp_path / name / "summary.csv").read_bytes()
                == (tmp_path / "serial" / "summary.csv").read_bytes()), name
    assert comparable(pool.text_rows) == comparable(dask.text_rows)


def test_a_sweep_sent_to_a_running_scheduler_matches_the_serial_one_and_leaves_it_up(tmp_path):
    """The multi-machine path: a scheduler and workers the sweep did not start, reached by its
    address from the command line, as on a cluster."""
    import logging

    from distributed import Client, LocalCluster

    args = ["--grid", "controller.k_L=1,5", "--seeds", "2", "--set", SHORT[0]]
    assert run_cli("sweep", PAPER_WORLD, *args, "--workers", "1",
                   "--out", tmp_path / "serial").returncode == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                      silence_logs=logging.CRITICAL) as cluster:
        address = cluster.scheduler_address.removeprefix("tcp://")
        proc = run_cli("sweep", PAPER_WORLD, *args, "--executor", f"dask://{address}",
                       "--out", tmp_path / "cluster")
        assert proc.returncode == 0, proc.stderr
        assert "ran 4 runs in" in proc.stdout
        assert f"on Dask scheduler tcp://{address}" in proc.stdout
        with Client(cluster) as client:
            assert len(client.nthreads()) == 2     # the sweep closed its client, not the cluster
    assert stripped(tmp_path / "cluster" / "results.csv") == stripped(
        tmp_path / "serial" / "results.csv")


def test_a_scheduler_out_of_reach_is_a_one_line_error_before_the_folder_is_made(tmp_path):
    proc = run_cli("sweep", PAPER_WORLD, "--seeds", "1", "--executor", "dask://127.0.0.1:9",
                   "--out", tmp_path / "sweep")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert "cannot reach the Dask scheduler" in proc.stderr
    assert not (tmp_path / "sweep").exists()


def test_without_dask_installed_a_dask_executor_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)   # import distributed fails
    with pytest.raises(UsageError, match=r"needs Dask: pip install 'herdphys\[cluster\]'"):
        make_executor("dask-local")


def test_a_sweep_needs_no_dask_unless_asked(tmp_path):
    code = (
        "import sys; sys.modules['dask'] = sys.modules['distributed'] = None\n"
        "from herdphys.cli import main\n"
        f"raise SystemExit(main(['sweep', {str(PAPER_WORLD)!r}, '--seeds', '2', '--set',"
        f" 'time.duration=200', '--workers', '2', '--quiet', '--out', {str(tmp_path)!r}]))\n")
    import subprocess

    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert len(load_results(tmp_path)) == 2


def test_the_command_reports_runs_per_second(tmp_path):
    proc = run_cli("sweep", PAPER_WORLD, "--grid", "controller.k_L=1,2", "--seeds", "2",
                   "--set", "time.duration=200", "--workers", "1", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "sweep: 2 combinations x 2 seeds = 4 runs" in proc.stdout
    assert " runs/s" in proc.stdout
    assert proc.stderr == ""          # no progress bar when stdout is not a terminal
    quiet = run_cli("sweep", PAPER_WORLD, "--grid", "controller.k_L=1,2", "--seeds", "2",
                    "--set", "time.duration=200", "--out", tmp_path, "--quiet")
    assert (quiet.returncode, quiet.stdout) == (0, "")


# Statistics

def test_t_quantiles_match_the_tables():
    table = {1: 12.7062, 2: 4.3027, 4: 2.7764, 9: 2.2622, 29: 2.0452, 49: 2.0096, 1000: 1.9623}
    for df, value in table.items():
        assert t_quantile_975(df) == pytest.approx(value, abs=1e-4), df


def test_a_small_sample_gets_the_t_interval():
    est = summarize([1.0, 2.0, 3.0, 4.0])
    assert (est.n, est.mean) == (4, 2.5)
    assert est.std == pytest.approx(1.2909944487358056)
    assert est.low == pytest.approx(2.5 - 3.182446305284263 * est.std / 2)
    assert summarize([3.0]).std is None
    assert summarize([]).mean is None


def test_a_proportion_gets_the_wilson_interval():
    every = summarize_proportion([True] * 50)
    assert every.mean == 1.0
    assert every.low == pytest.approx(0.92865, abs=1e-5) and every.high == 1.0
    half = summarize_proportion([True] * 5 + [False] * 5)
    assert (half.low, half.high) == (pytest.approx(0.23659, abs=1e-5),
                                     pytest.approx(0.76341, abs=1e-5))


def test_run_sweep_finds_a_shipped_world_from_any_folder_as_load_world_does(tmp_path,
                                                                           monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run_sweep("worlds/paper-fixed-gain.yaml", {"controller.k_L": [1]}, seeds=1,
                       overrides=["time.duration=20"], executor="serial")
    assert [row["status"] for row in result.rows] == ["ok"]


UNGUARDED = """
from herdphys.experiments.batch.sweep import run_sweep
from herdphys.schema.errors import HerdphysError
try:
    run_sweep("worlds/paper-fixed-gain.yaml", {"controller.k_L": [1, 2]}, seeds=1,
              overrides=["time.duration=20"], workers=2)
except HerdphysError as exc:
    print(type(exc).__name__, exc)
"""


def test_a_script_that_starts_a_sweep_unguarded_is_told_to_guard_it(tmp_path):
    """Each spawned worker imports the script and dies starting workers of its own: running
    the script again would fail the same way, so the advice is the guard."""
    import subprocess

    (tmp_path / "unguarded.py").write_text(UNGUARDED)
    done = subprocess.run([sys.executable, "unguarded.py"], cwd=tmp_path, capture_output=True,
                          text=True)
    lines = [line for line in done.stdout.splitlines() if line.startswith("WorkersLost")]
    assert len(lines) == 1, done.stdout + done.stderr
    assert 'a script must start runs under `if __name__ == "__main__":`' in lines[0]
    assert "run the same command again" not in lines[0]


def test_a_sweep_given_more_grid_values_runs_only_theirs_and_ends_as_one_run_whole(tmp_path):
    grown, whole = tmp_path / "grown", tmp_path / "whole"
    kwargs = {"seeds": 2, "overrides": ["time.duration=20"], "executor": "serial"}
    assert run_sweep(PAPER_WORLD, {"controller.k_L": [1, 5]}, out=grown, **kwargs).ran == 4
    assert run_sweep(PAPER_WORLD, {"controller.k_L": [1, 3, 5]}, out=grown, **kwargs).ran == 2
    run_sweep(PAPER_WORLD, {"controller.k_L": [1, 3, 5]}, out=whole, **kwargs)
    assert stripped(grown / "results.csv") == stripped(whole / "results.csv")
    with pytest.raises(UsageError, match="holds a sweep with other arguments"):
        run_sweep(PAPER_WORLD, {"controller.k_L": [1, 3]}, out=grown, **kwargs)
