"""The collision-aware layer study's plumbing: the shipped variants file it is, its pairing by
seed and its report (the numbers over 20 seeds are ``herdphys layer-study``'s, in
docs/collision-aware.md)."""

from __future__ import annotations

import pytest

from herdphys.experiments.compare import run_compare
from herdphys.experiments.layer_study import (
    METRICS,
    StudySettings,
    analyse,
    plan_layer_study,
    render,
)
from tests.conftest import ROOT, run_cli


@pytest.fixture(scope="module")
def short_study():
    settings = StudySettings(seeds=2, methods=("Method 1",), layer_sets=("gentle",),
                             worlds=("crossing",), duration=300.0)
    plan = plan_layer_study(settings)
    result = run_compare(plan, None, executor="serial")
    rows = {name: r.text_rows for name, r in result.results.items()}
    return plan, result, rows


def test_every_combination_runs_in_contact_mode_on_the_same_seeds(short_study):
    plan, result, _ = short_study
    (world,) = plan.worlds
    assert world.name == "crossing-m1" and world.plan.size == 2 * 2
    assert all(c.world.physics.collisions for c in world.plan.combos)
    assert [c.values[0] for c in world.plan.combos] == ["none", "gentle"]
    assert world.plan.combos[0].world.controller.collision_aware == []
    assert [layer.name for layer in world.plan.combos[1].world.controller.collision_aware] == \
        ["gentle"]
    rows = result.results["crossing-m1"].rows
    assert all(r["status"] == "ok" for r in rows)
    seeds = [sorted(r["seed"] for r in rows if r["combo"] == c.index)
             for c in world.plan.combos]
    assert seeds[0] == seeds[1]                  # paired: the bare method and the layer alike


def test_a_layers_difference_is_paired_seed_by_seed_and_the_bare_method_has_none(short_study):
    plan, result, rows = short_study
    report = analyse(plan, rows)
    entries = report["worlds"]["crossing"]["methods"]["Method 1"]
    assert entries["none"]["metrics"]["robot_cow_strikes"]["paired_difference"] is None
    runs = result.results["crossing-m1"].rows
    bare = {r["seed"]: r for r in runs if r["combo"] == 0}
    gentle = {r["seed"]: r for r in runs if r["combo"] == 1}
    expected = sum(gentle[s]["robot_cow_contacts"] - bare[s]["robot_cow_contacts"]
                   for s in bare) / len(bare)
    difference = entries["gentle"]["metrics"]["robot_cow_contacts"]["paired_difference"]
    assert difference["n"] == 2
    assert difference["mean"] == pytest.approx(expected)
    assert set(entries["gentle"]["metrics"]) == {key for key, _, _ in METRICS}


def test_the_report_has_a_table_per_world_and_method_with_every_metric(short_study):
    plan, _, rows = short_study
    text = render(analyse(plan, rows), "python -m herdphys layer-study --out x")
    assert "## crossing" in text and "### Method 1" in text
    assert "python -m herdphys layer-study --out x" in text
    header = next(line for line in text.splitlines() if line.startswith("| layers"))
    assert all(label in header for _, label, _ in METRICS)
    assert any(line.startswith("| gentle |") and "<br>" in line for line in text.splitlines())


def test_quick_says_in_the_report_that_its_runs_were_cut():
    plan = plan_layer_study(StudySettings(quick=True))
    assert [w.name for w in plan.worlds] == ["crossing-m1", "gate-m1", "paper-fenced-lane-m1"]
    assert plan.seeds == 3 and all(w.duration == 1500 for w in plan.worlds)
    report = {"seeds": 3, "worlds": {}, "quick": plan.quick.describe()}
    assert ("every run cut at 1500 s (the worlds ask for up to 40000 s), so a run that needs "
            "longer ends before its goal") in render(report, "x")


def test_the_plugin_s_layers_join_the_study(tmp_path):
    done = run_cli("layer-study", "--plugin", ROOT / "examples" / "plugins" / "my_layer.py",
                   "--quick", "--out", tmp_path / "study", "--dry-run")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "  variant ease: controller.collision_aware=[ease]" in lines
    assert "  variant all three: controller.collision_aware=[unblock, slide, gentle]" in lines
    assert not (tmp_path / "study").exists()


def test_a_study_of_no_seeds_is_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "study"
    done = run_cli("layer-study", "--out", out, "--seeds", "0", "--quiet")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ["error: --seeds 0: must be >= 1"]
    assert not out.exists()


def test_the_yards_run_bare_in_the_study_whatever_layers_their_files_carry():
    """yard-pen ships Method 3 with the three layers: its study entries take them off, so the
    study's ``none`` is the bare method there as on every other world."""
    plan = plan_layer_study(StudySettings(seeds=1, worlds=("yard-pen", "yard-race"),
                                          layer_sets=("gentle",)))
    names = {w.name: w for w in plan.worlds}
    assert set(names) == {"yard-pen-m1", "yard-pen-m2", "yard-pen-m3",
                          "yard-race-collect-drive"}
    for world in names.values():
        bare, gentle = world.plan.combos
        assert bare.world.controller.collision_aware == []
        assert [layer.name for layer in gentle.world.controller.collision_aware] == ["gentle"]
        assert bare.world.goal is not None and bare.world.goal.until_cows == 0.9
    assert names["yard-pen-m3"].plan.combos[0].world.controller.method == "potential_field"
