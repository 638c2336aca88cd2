"""The shipped studies are variants files, and a variants file's contrasts pair two variants
with each other as every variant is paired with the baseline. ``layer-study`` and
``robot-study`` are aliases of ``compare layers`` and ``compare robots`` (the numbers over 20
seeds are in docs/collision-aware.md and docs/robots.md)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from herdphys.experiments.compare.paired import CONTRAST_COLUMNS
from herdphys.experiments.compare.plan import plan_compare
from herdphys.experiments.compare.run import read_paired, run_compare
from herdphys.experiments.compare.variants import find_variants, load_variants
from herdphys.schema.errors import WorldError
from tests.conftest import ROOT, minimal_world, run_cli
from tests.test_compare import cli, write


@pytest.fixture
def contrasted(tmp_path):
    """Three gains on a small paper-mode world, runs of 60 s, and one contrast between two
    variants neither of which is the baseline."""
    world = minimal_world(robots={"count": 2, "start": {"center": [80, 100], "radius": 3}},
                          controller={"method": "fixed_gain", "k_L": 3.0},
                          path={"waypoints": [[100, 100], [180, 100]], "bound": 20},
                          goal={"center": [180, 100], "radius": 10})
    write(tmp_path / "field.yaml", world)
    return write(tmp_path / "gains.yaml", {
        "worlds": ["field.yaml", {"file": "field.yaml", "name": "wide",
                                  "set": {"path": {"bound": 30}}}],
        "seeds": 3, "set": {"time": {"duration": 60}}, "baseline": "k3",
        "metrics": ["max_path_deviation", "mean_lead_distance"],
        "variants": {"k3": {}, "k5": {"controller": {"k_L": 5.0}},
                     "k8": {"controller": {"k_L": 8.0}}},
        "contrasts": [{"variant": "k8", "against": "k5"}],
    })


def test_a_contrast_is_the_per_seed_difference_of_its_two_variants(contrasted, tmp_path):
    plan = plan_compare(load_variants(contrasted))
    assert plan.contrasts == (("k8", "k5"),)
    out = tmp_path / "out"
    result = run_compare(plan, out, executor="serial")
    rows = result.results["field"].rows
    by = {(r["variant"], r["seed_index"]): r for r in rows}
    diffs = [by[("k8", k)]["max_path_deviation"] - by[("k5", k)]["max_path_deviation"]
             for k in range(3)]
    (cell,) = [p for p in result.contrasts
               if (p.world, p.metric) == ("field", "max_path_deviation")]
    assert (cell.variant, cell.against, cell.n) == ("k8", "k5", 3)
    assert cell.diff_mean == pytest.approx(math.fsum(diffs) / 3)
    assert cell.baseline_mean == pytest.approx(
        math.fsum(by[("k5", k)]["max_path_deviation"] for k in range(3)) / 3)
    pooled = [p for p in result.contrasts if p.world == "all"]
    assert {p.n for p in pooled} == {6}                       # both worlds' seeds

    written = read_paired(out / "contrasts.csv")
    assert list(written[0]) == list(CONTRAST_COLUMNS)
    assert {(r["world"], r["variant"], r["against"]) for r in written} == \
        {(w, "k8", "k5") for w in ("field", "wide", "all")}
    assert {r["variant"] for r in read_paired(out / "paired.csv")} == {"k5", "k8"}
    report = (out / "report.md").read_text()
    assert "## Contrasts" in report and "**k8** against **k5**" in report
    assert "| k8 - k5 |" in report and "`contrasts.csv`" in report


def test_a_comparison_without_contrasts_writes_no_contrasts_file(contrasted, tmp_path):
    spec = dataclasses.replace(load_variants(contrasted), contrasts=())
    out = tmp_path / "out"
    result = run_compare(plan_compare(spec, seeds=1), out, executor="serial")
    assert result.contrasts == []
    assert not (out / "contrasts.csv").exists()
    assert "## Contrasts" not in (out / "report.md").read_text()


@pytest.mark.parametrize("contrasts, line", [
    ("[{variant: k88, against: k5}]",
     "gains.yaml: contrasts[0].variant: 'k88' is not a variant (did you mean 'k8'?)"),
    ("[{variant: k8, aginst: k5}]",
     "gains.yaml: contrasts[0].aginst: unknown key 'aginst' (did you mean 'against'?)"),
    ("[{variant: k8, against: k8}]",
     "gains.yaml: contrasts[0]: 'k8' against itself: name two variants"),
    ("[{variant: k8, against: k5}, {variant: k8, against: k5}]",
     "gains.yaml: contrasts[1]: 'k8' against 'k5' is given twice"),
])
def test_a_bad_contrast_is_one_line_naming_the_file_and_the_key(contrasted, contrasts, line):
    text = contrasted.read_text()
    head = text[:text.index("contrasts:")]
    contrasted.write_text(f"{head}contrasts: {contrasts}\n")
    with pytest.raises(WorldError) as caught:
        load_variants(contrasted)
    assert str(caught.value).replace(str(contrasted.parent) + "/", "") == line


def test_the_robot_study_contrasts_the_unicycle_with_the_holonomic_robot_on_each_ground():
    spec = load_variants(find_variants("robots"))
    assert spec.baseline == "holonomic, open"
    assert spec.contrasts == (("unicycle, open", "holonomic, open"),
                              ("unicycle, mud", "holonomic, mud"))
    plan = plan_compare(spec, quick=True)
    assert [w.name for w in plan.worlds] == [f"method{m}-{mode}" for m in (1, 2, 3)
                                             for mode in ("paper", "contact")]
    unicycle_mud = plan.worlds[1].plan.combos[3]
    assert unicycle_mud.values == ("unicycle, mud",)
    assert unicycle_mud.world.robots.unicycle.shape == "box"
    assert unicycle_mud.world.physics.collisions


def test_quick_layers_are_method_1_on_three_worlds_cut_at_1500_s():
    plan = plan_compare(load_variants(find_variants("layers")), quick=True)
    assert [w.name for w in plan.worlds] == ["crossing-m1", "gate-m1", "paper-fenced-lane-m1"]
    assert plan.seeds == 3 and all(w.duration == 1500 for w in plan.worlds)
    assert all(c.world.physics.collisions for w in plan.worlds for c in w.plan.combos)
    assert ("every run cut at 1500 s (the worlds ask for up to 40000 s), so a run that needs "
            "longer ends before its goal") in plan.quick.describe()


def test_the_yards_run_bare_in_the_layer_study_whatever_layers_their_files_carry():
    """yard-pen ships Method 3 with the three layers: its study entries take them off, so the
    study's ``none`` is the bare method there as on every other world."""
    spec = load_variants(find_variants("layers"))
    spec = dataclasses.replace(
        spec, worlds=tuple(w for w in spec.worlds if w.path.stem in ("yard-pen", "yard-race")),
        variants=tuple(v for v in spec.variants if v.name in ("none", "gentle")))
    names = {w.name: w for w in plan_compare(spec, seeds=1).worlds}
    assert set(names) == {"yard-pen-m1", "yard-pen-m2", "yard-pen-m3",
                          "yard-race-collect-drive"}
    for world in names.values():
        bare, gentle = world.plan.combos
        assert bare.world.controller.collision_aware == []
        assert [layer.name for layer in gentle.world.controller.collision_aware] == ["gentle"]
        assert bare.world.goal is not None and bare.world.goal.until_cows == 0.9
    assert names["yard-pen-m3"].plan.combos[0].world.controller.method == "potential_field"


@pytest.mark.parametrize("old, study", [("layer-study", "layers"), ("robot-study", "robots")])
def test_a_study_command_says_where_it_went_and_runs_the_comparison(old, study, tmp_path):
    out = tmp_path / "x"
    code, stdout, stderr = cli(old, "--quick", "--seed", "7", "--out", out, "--dry-run")
    assert code == 0, stderr
    assert stderr.splitlines() == [
        f"{old} is now compare {study} (the same runs and numbers; its report is "
        f"{out / 'report.md'}): running python -m herdphys compare {study} --out {out} "
        "--seed 7 --quick --dry-run"]
    _, same, _ = cli("compare", study, "--quick", "--seed", "7", "--out", out, "--dry-run")
    assert stdout == same
    assert not out.exists()


@pytest.mark.parametrize("args, start", [
    (["layer-study", "--worlds", "w"], "error: layer-study --worlds: layer-study is now "
                                       "compare layers, which takes no --worlds; copy "),
    (["layer-study", "--plugin", ROOT / "examples" / "plugins" / "my_layer.py"],
     "error: layer-study --plugin: layer-study is now compare layers, which takes no "
     "--plugin; copy "),
    (["robot-study", "--methods", "1"], "error: robot-study --methods: robot-study is now "
                                        "compare robots, which takes no --methods; copy "),
    (["layer-study", "--seeds", "0"], "error: --seeds 0: "),
])
def test_what_a_study_command_took_and_compare_does_not_is_one_line_and_exit_2(
        args, start, tmp_path):
    done = run_cli(*args, "--out", tmp_path / "x", "--dry-run")
    assert done.returncode == 2, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and errors[0].startswith(start), done.stderr
    assert not (tmp_path / "x").exists()
