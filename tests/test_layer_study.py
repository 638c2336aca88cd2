"""The collision-aware layer study's plumbing: its grid, its pairing by seed and its report (the
numbers over 20 seeds are ``herdphys layer-study``'s, in docs/collision-aware.md)."""

from __future__ import annotations

import pytest

from herdphys.experiments.executors import SerialExecutor
from herdphys.experiments.layer_study import (
    METRICS,
    StudySettings,
    analyse,
    controller_value,
    plan_layer_study,
    render,
    run_layer_study,
)
from tests.conftest import WORLDS, run_cli


@pytest.fixture(scope="module")
def short_study():
    settings = StudySettings(seeds=2, methods=("Method 1",), layer_sets=("none", "gentle"),
                             duration=300.0)
    plans = plan_layer_study(WORLDS, settings, names=("crossing.yaml",))
    results = run_layer_study(plans, executor=SerialExecutor())
    return settings, plans, results


def test_every_combination_runs_in_contact_mode_on_the_same_seeds(short_study):
    _, plans, results = short_study
    plan = plans["crossing"]
    assert plan.size == 2 * 2
    assert all(c.world.physics.collisions for c in plan.combos)
    assert plan.combos[0].world.controller.collision_aware == []
    assert [layer.name for layer in plan.combos[1].world.controller.collision_aware] == \
        ["gentle"]
    rows = results["crossing"].rows
    assert all(r["status"] == "ok" for r in rows)
    seeds = [sorted(r["seed"] for r in rows if r["combo"] == c.index) for c in plan.combos]
    assert seeds[0] == seeds[1]                  # paired: the bare method and the layer alike


def test_a_layers_difference_is_paired_seed_by_seed_and_the_bare_method_has_none(short_study):
    settings, _, results = short_study
    report = analyse(results, settings)
    entries = report["worlds"]["crossing"]["methods"]["Method 1"]
    assert entries["none"]["metrics"]["robot_cow_strikes"]["paired_difference"] is None
    rows = results["crossing"].rows
    bare = {r["seed"]: r for r in rows if r["combo"] == 0}
    gentle = {r["seed"]: r for r in rows if r["combo"] == 1}
    expected = sum(gentle[s]["robot_cow_contacts"] - bare[s]["robot_cow_contacts"]
                   for s in bare) / len(bare)
    difference = entries["gentle"]["metrics"]["robot_cow_contacts"]["paired_difference"]
    assert difference["n"] == 2
    assert difference["mean"] == pytest.approx(expected)
    assert set(entries["gentle"]["metrics"]) == {key for key, _, _ in METRICS}


def test_the_report_has_a_table_per_world_and_method_with_every_metric(short_study):
    settings, _, results = short_study
    text = render(analyse(results, settings), "python -m herdphys layer-study --out x")
    assert "## crossing" in text and "### Method 1" in text
    assert "python -m herdphys layer-study --out x" in text
    header = next(line for line in text.splitlines() if line.startswith("| layers"))
    assert all(label in header for _, label, _ in METRICS)
    assert any(line.startswith("| gentle |") and "<br>" in line for line in text.splitlines())


def test_a_combination_is_the_whole_controller_section_with_its_layers_in_order():
    assert controller_value("Method 2", ("unblock", "slide", "gentle")) == \
        "{method: adaptive_gain, alpha: 10.0, collision_aware: [unblock, slide, gentle]}"


def test_a_study_of_no_seeds_is_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "study"
    done = run_cli("layer-study", "--out", out, "--seeds", "0", "--quiet")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ["error: --seeds 0: must be >= 1"]
    assert not out.exists()
