"""``herdphys paper``: the paper's figures from simulation, with a report of claims and numbers.

One quick run (3 seeds, a reduced gain grid) is shared by the tests that read its output. It
takes a minute or more on two cores, and what it checks are findings over seeds, so those tests
are ``slow``: ``python -m pytest -m slow`` runs them (CI does, after the suite).
"""

from __future__ import annotations

import json
import re
import shlex
import shutil

import pytest
from PIL import Image

from herdphys.cli import main as cli
from herdphys.experiments.batch.plan import derive_seed
from tests.conftest import WORLDS, run_cli

FIGURES = (
    "fig1_pair_force", "fig4_method1_paper", "fig4_method1_contact", "fig5_separation",
    "fig6_mean_separation", "fig7_speed_vs_leaders", "fig10_method2_paper",
    "fig10_method2_contact", "fig12_field", "fig13_method3_paper", "fig13_method3_contact",
    "study_method1_gain", "study_method2_gain", "study_tradeoff",
)
SECTIONS = ("fig1", "fig4", "calibration", "fig10", "fig12", "fig13")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    done = run_cli("paper", "--quick", "--out", out, "--workers", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    return out, json.loads((out / "report.json").read_text())


@pytest.mark.slow
def test_quick_writes_every_figure_as_an_image(quick):
    out, _ = quick
    for name in FIGURES:
        with Image.open(out / "figures" / f"{name}.png") as im:
            assert im.format == "PNG" and min(im.size) > 300, name
    assert not list((out / "figures").glob(".*")), "no temporary file is left behind"


@pytest.mark.slow
def test_the_report_shows_each_figure_beside_the_claim_the_number_and_a_verdict(quick):
    out, report = quick
    text = (out / "report.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert {f"figures/{name}.png" for name in FIGURES} <= set(linked)
    assert all((out / path).is_file() for path in linked)
    for key in SECTIONS:
        item = report["findings"][key]
        assert item["verdict"] in ("agrees", "differs")
        assert item["claim"] in text and item["measured"] in text
    assert text.count("**The paper**") == text.count("**Verdict**") == len(SECTIONS)
    assert "by construction" in text     # Fig. 4's agreement is owed to the choice of d


@pytest.mark.slow
def test_the_calibration_refits_the_papers_prediction_model(quick):
    """The quick run's calibration is the calibrate command's own protocol (n = 1..8, 5 runs):
    its slope scatters by about 10% over base seeds, so 12% is the honest tolerance."""
    _, report = quick
    cal = report["findings"]["calibration"]
    assert cal["slope"] == pytest.approx(0.0102, rel=0.12)
    assert abs(cal["intercept"]) < 0.005 and cal["r2"] > 0.98
    assert cal["all_reached_stop"] and cal["runs_per_n"] == 5


@pytest.mark.slow
def test_the_pair_force_changes_sign_at_theta2_over_theta1(quick):
    _, report = quick
    assert report["findings"]["fig1"]["zero_m"] == pytest.approx(0.0732 / 0.0225, abs=1e-6)


@pytest.mark.slow
def test_method1_keeps_the_herd_in_at_a_low_gain_and_lets_it_out_at_a_high_one(quick):
    _, report = quick
    fig4 = report["findings"]["fig4"]
    for mode in ("paper", "contact"):
        per_gain = {g["gain"]: g for g in fig4["modes"][mode]["per_gain"]}
        assert per_gain[3]["runs_outside"] == 0
        assert per_gain[10]["runs_outside"] > 0
        limit = fig4["modes"][mode]["highest_within"]
        assert limit is not None and 3 <= limit < 10
    assert fig4["lead_high"]["mean"] > fig4["lead_low"]["mean"] + 40


@pytest.mark.slow
def test_method2_waits_at_the_turns_and_keeps_the_herd_in_better_than_method1(quick):
    _, report = quick
    fig10 = report["findings"]["fig10"]
    pair = fig10["method2_vs_method1"]["paper"]
    assert pair["method2"]["fraction_outside"]["mean"] < pair["method1"]["fraction_outside"]["mean"]
    assert pair["method2"]["lead_distance"]["mean"] < pair["method1"]["lead_distance"]["mean"]
    assert fig10["turn_speed_ratio_method2"] < 0.8 < 0.9 < fig10["turn_speed_ratio_method1"]


@pytest.mark.slow
def test_method3_reaches_b_from_both_starts_without_its_centre_entering_danger(quick):
    _, report = quick
    for start in report["findings"]["fig13"]["starts"].values():
        for mode in ("paper", "contact"):
            assert start[mode]["reached"] == start[mode]["runs"] == 3
            assert start[mode]["closest_approach_min"] > 0


@pytest.mark.slow
def test_the_study_has_every_method_in_both_modes_on_the_same_seeds(quick):
    out, report = quick
    table = report["study"]["table"]
    assert len(table) == 12 and {r["mode"] for r in table} == {"paper", "contact"}
    assert all(r["runs"] == 3 and r["failed"] == 0 for r in table)
    assert report["seed_list"] == [derive_seed(0, k) for k in range(3)]
    for name in report["study"]["sweeps"]:
        assert (out / "sweeps" / name / "summary.csv").is_file()


@pytest.mark.slow
def test_point_mass_cows_overlap_and_bodies_do_not(quick):
    _, report = quick
    for row in report["study"]["table"]:
        gap = row["metrics"]["min_cow_distance"]["mean"]
        overlap = row["metrics"]["overlap_share"]["mean"]
        if row["mode"] == "paper":
            assert gap < 0.5 and overlap > 0.1, row["label"]
        else:                          # cows of radius 0.75 m; contacts may sink a little
            assert gap > 1.2 and overlap == 0.0, row["label"]


@pytest.mark.slow
def test_the_fenced_lane_holds_the_herd_only_when_fences_are_bodies(quick):
    _, report = quick
    lane = {r["mode"]: r["metrics"] for r in report["study"]["table"]
            if "fenced" in r["label"]}
    assert lane["contact"]["max_path_deviation"]["mean"] < 25     # lane: 20 m either side
    assert lane["paper"]["max_path_deviation"]["mean"] > 30


@pytest.mark.slow
def test_the_report_names_the_command_that_made_it(quick):
    out, report = quick
    assert shlex.split(report["command"]) == ["python", "-m", "herdphys", "paper", "--out",
                                              str(out), "--quick"]
    assert report["command"] in (out / "report.md").read_text()


def test_a_folder_that_is_not_empty_is_refused_before_anything_runs(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    done = run_cli("paper", "--quick", "--out", tmp_path)
    assert done.returncode == 2
    assert "not empty" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


@pytest.mark.parametrize(("args", "message"), [
    (["--seeds", "1"], "--seeds 1"),
    (["--workers", "0"], "--workers 0"),
    (["--executor", "nowhere"], "nowhere"),
    (["--worlds", "no-such-folder"], "--worlds no-such-folder"),
], ids=["one seed", "no workers", "bad executor", "no worlds"])
def test_bad_options_are_one_line_errors(tmp_path, args, message):
    done = run_cli("paper", "--quick", "--out", tmp_path / "out", *args)
    assert done.returncode == 2 and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_broken_world_file_stops_it_before_the_folder_is_made(tmp_path):
    worlds = tmp_path / "worlds"
    shutil.copytree(WORLDS, worlds)
    text = (worlds / "paper-adaptive-gain.yaml").read_text()
    (worlds / "paper-adaptive-gain.yaml").write_text(text.replace("alpha: 10.0", "alpah: 10"))
    done = run_cli("paper", "--quick", "--out", tmp_path / "out", "--worlds", worlds)
    assert done.returncode == 2
    assert "paper-adaptive-gain.yaml" in done.stderr and "alpah" in done.stderr
    assert not (tmp_path / "out").exists()


def test_a_run_that_stops_halfway_leaves_no_report_even_over_a_finished_one(
        tmp_path, monkeypatch, capsys):
    from herdphys.experiments.paper import run as paper
    from herdphys.schema.errors import SimulationError

    out = tmp_path / "out"
    out.mkdir()
    for name in ("report.md", "report.json"):
        (out / name).write_text("from an earlier run")

    def fail(*args, **kwargs):
        assert not (out / "report.md").exists() and not (out / "report.json").exists()
        raise SimulationError(7, "a fault")

    monkeypatch.setattr(paper, "run_paper", fail)
    code = cli(["paper", "--quick", "--out", str(out), "--force", "--workers", "1"])
    assert code == 1
    assert "simulation fault" in capsys.readouterr().err
    assert not (out / "report.md").exists() and not (out / "report.json").exists()
