"""The realistic-robot study's plumbing: the shipped variants file it is, its pairing by seed
and its report (the numbers over 20 seeds are ``herdphys robot-study``'s, in docs/robots.md)."""

from __future__ import annotations

import pytest

from herdphys.experiments.compare import run_compare
from herdphys.experiments.robot_study import (
    StudySettings,
    analyse,
    headline,
    plan_robot_study,
    render,
)
from tests.conftest import run_cli


@pytest.fixture(scope="module")
def short_study():
    settings = StudySettings(seeds=2, methods=("Method 1",), duration=300.0)
    plan = plan_robot_study(settings)
    result = run_compare(plan, None, executor="serial")
    rows = {name: r.text_rows for name, r in result.results.items()}
    return plan, result, rows


def test_the_study_runs_every_dynamics_ground_and_mode_on_the_same_seeds(short_study):
    plan, result, _ = short_study
    assert [w.name for w in plan.worlds] == ["method1-paper", "method1-contact"]
    assert plan.size == 2 * 2 * 2 * 2
    for world in plan.worlds:
        rows = result.results[world.name].rows
        assert all(r["status"] == "ok" for r in rows)
        seeds = {c.values: sorted(r["seed"] for r in rows if r["combo"] == c.index)
                 for c in world.plan.combos}
        assert len(set(map(tuple, seeds.values()))) == 1      # paired: the same seeds each
    unicycle_mud = plan.worlds[0].plan.combos[3]
    assert unicycle_mud.values == ("unicycle, mud",)
    assert unicycle_mud.world.robots.unicycle.shape == "box"
    assert unicycle_mud.world.terrain[0].name == "mud"


def test_each_combination_is_compared_with_holonomic_robots_on_open_ground(short_study):
    plan, _, rows = short_study
    report = analyse(plan, rows)
    paper = report["methods"]["Method 1"]["modes"]["paper"]
    assert set(paper) == {"holonomic, open", "holonomic, mud", "unicycle, open",
                          "unicycle, mud"}
    baseline = paper["holonomic, open"]["metrics"]["tracking_error_mean"]
    assert baseline["paired_difference"] is None
    assert baseline["mean"]["mean"] == 0.0                     # ideal robots track exactly
    turned = paper["unicycle, open"]["metrics"]["leader_turn_limited_seconds"]
    assert turned["paired_difference"]["n"] == 2
    assert turned["paired_difference"]["mean"] == turned["mean"]["mean"]  # baseline: 0 s
    cost = report["methods"]["Method 1"]["unicycle_cost"]["contact, open"]
    assert cost["time_to_goal"]["n"] == 0                      # 300 s: nobody reaches B
    assert cost["tracking_error_mean"]["n"] == 2


def test_the_report_names_its_command_and_has_a_table_per_method_and_mode(short_study):
    plan, _, rows = short_study
    report = analyse(plan, rows)
    text = render(report, "python -m herdphys robot-study --out X")
    assert "    python -m herdphys robot-study --out X" in text
    assert text.count("### paper mode") == 1 and text.count("### contact mode") == 1
    assert "| unicycle, mud | " in text
    assert len(headline(report)) == 2 * 3


def test_an_unknown_method_is_a_one_line_usage_error(tmp_path):
    got = run_cli("robot-study", "--out", tmp_path / "x", "--methods", "4")
    assert got.returncode == 2
    assert got.stderr.strip() == "error: --methods '4': expected one of 1, 2, 3"
