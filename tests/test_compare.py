"""``herdphys compare``: every variant against the baseline, paired by seed, world by world.

The runs here are short (tens to hundreds of simulated seconds, a few seeds): what is checked is
the pairing, the files and the errors. The numbers over many seeds are in docs/compare.md."""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import io
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from herdphys.cli import main as cli_main
from herdphys.experiments.batch.columns import TIMING
from herdphys.experiments.batch.results import TEXT_COLUMNS
from herdphys.experiments.compare.paired import Pair, Paired, paired
from herdphys.experiments.compare.plan import plan_compare
from herdphys.experiments.compare.report import difference, everywhere
from herdphys.experiments.compare.run import read_paired, run_compare
from herdphys.experiments.compare.variants import find_variants, load_variants
from tests.conftest import ROOT, WORLDS, minimal_world, run_cli

EXAMPLE_LAYER = ROOT / "examples" / "plugins" / "my_layer.py"


def cli(*args: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli_main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def write(path: Path, data: dict | str) -> Path:
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def rows_of(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    """A variants file on a small paper-mode world (a herd and two robots), runs of 60 s."""
    world = minimal_world(robots={"count": 2, "start": {"center": [80, 100], "radius": 3}},
                          controller={"method": "fixed_gain", "k_L": 3.0},
                          path={"waypoints": [[100, 100], [180, 100]], "bound": 20},
                          goal={"center": [180, 100], "radius": 10})
    write(tmp_path / "field.yaml", world)
    return write(tmp_path / "variants.yaml", {
        "worlds": ["field.yaml"], "seeds": 3, "set": {"time": {"duration": 60}},
        "baseline": "bare", "metrics": ["time_to_goal", "max_path_deviation", "mean_gain"],
        "variants": {"bare": {}, "same": {}, "faster": {"controller": {"k_L": 8.0}}}})


# Pairing


def test_a_variant_equal_to_the_baseline_differs_by_exactly_zero_on_every_simulated_metric(
        tiny):
    plan = plan_compare(load_variants(tiny))
    simulated = [c for c in plan.worlds[0].plan.metric_columns
                 if c not in TEXT_COLUMNS and c not in TIMING and c != "seed"]
    plan = dataclasses.replace(plan, metrics=tuple(simulated))
    result = run_compare(plan, None, executor="serial")
    same = [p for p in result.paired if p.variant == "same"]
    assert {p.metric for p in same} == set(simulated)
    with_values = [p for p in same if p.n]
    assert len(with_values) > 20 and all(p.n == 3 for p in with_values)
    for p in with_values:
        assert (p.diff_mean, p.ci_low, p.ci_high, p.sign_p) == (0.0, 0.0, 0.0, 1.0), p.metric
    faster = {p.metric: p for p in result.paired if p.variant == "faster" and p.world != "all"}
    assert faster["mean_gain"].diff_mean == pytest.approx(5.0)   # the variant is applied


def test_every_variant_runs_on_the_baseline_s_seeds_and_the_files_say_so(tiny, tmp_path):
    out = tmp_path / "out"
    code, stdout, stderr = cli("compare", tiny, "--out", out, "--workers", "1")
    assert code == 0, stderr
    runs = rows_of(out / "runs.csv")
    assert list(runs[0])[:5] == ["world", "variant", "seed_index", "seed", "status"]
    assert "mean_gain" in runs[0] and "timing.wall_time_s" in runs[0]
    seeds = {v: [r["seed"] for r in runs if r["variant"] == v] for v in ("bare", "same", "faster")}
    assert seeds["bare"] == seeds["same"] == seeds["faster"] and len(set(seeds["bare"])) == 3
    paired = rows_of(out / "paired.csv")
    assert list(paired[0]) == ["world", "variant", "metric", "n", "baseline_mean",
                               "variant_mean", "diff_mean", "ci_low", "ci_high", "sign_p",
                               "worst_seed", "worst_world", "worst_diff", "better", "unit",
                               "label"]
    assert {r["world"] for r in paired} == {"field", "all"}   # each world, then pooled
    report = (out / "report.md").read_text()
    assert report.index("## What holds everywhere") < report.index("## field")
    assert "**same** against **bare**: Identical to the baseline on every seed" in report
    assert ("- **bare** (baseline): the world as it is\n- **same**: the world as it is\n"
            "- **faster**: `controller.k_L=8.0`") in report
    assert "Every world first gets `time.duration=60`." in report
    assert sorted(p.name for p in (out / "figures").iterdir()) == sorted(
        f"{m}.png" for m in {r["metric"] for r in paired})
    # Started again: nothing to run, the same files.
    before = (out / "paired.csv").read_bytes()
    code, stdout, _ = cli("compare", tiny, "--out", out, "--workers", "1")
    assert code == 0 and "nothing to run: all 9 runs" in stdout
    assert (out / "paired.csv").read_bytes() == before


def test_gentle_strikes_less_than_the_bare_method_on_crossing_with_an_interval_below_zero(
        tmp_path):
    """Method 3 passes the herd at speed: 4 seeds of its first 600 s are enough to be sure.
    (Method 1, crossing's own, strikes fewer cows to begin with: 4 seeds leave its interval
    across 0, -19.5 [-42.5, +3.5]; 6 seeds exclude it, docs/compare.md.)"""
    variants = write(tmp_path / "gentle.yaml", {
        "worlds": [str(WORLDS / "crossing.yaml")], "seeds": 4,
        "set": {"time": {"duration": 600}, "controller": {"method": "potential_field"}},
        "baseline": "bare", "metrics": ["robot_cow_strikes", "time_to_goal"],
        "variants": {"bare": {}, "gentle": {"controller": {"collision_aware": ["gentle"]}}}})
    out = tmp_path / "out"
    code, _, stderr = cli("compare", variants, "--out", out, "--workers", "1", "--quiet")
    assert code == 0, stderr
    (strikes,) = [r for r in read_paired(out / "paired.csv")
                  if r["metric"] == "robot_cow_strikes" and r["world"] == "crossing"]
    assert strikes["n"] == 4
    assert strikes["variant_mean"] < strikes["baseline_mean"]
    assert strikes["ci_high"] < 0
    assert strikes["better"] == "lower"
    report = (out / "report.md").read_text()
    assert "`robot_cow_strikes` lower (better)" in report


# Plugins and generated maps


def test_a_plugin_layer_named_in_a_variant_is_applied_and_its_telemetry_is_in_runs_csv(
        tmp_path):
    (tmp_path / "layers").mkdir()
    (tmp_path / "layers" / "my_layer.py").write_text(EXAMPLE_LAYER.read_text())
    variants = write(tmp_path / "ease.yaml", {
        "worlds": [str(WORLDS / "crossing.yaml")], "seeds": 2,
        "set": {"time": {"duration": 150}}, "baseline": "bare",
        "metrics": ["robot_cow_strikes", "mean_ease_capped"],
        "variants": {"bare": {}, "ease": {"plugins": ["layers/my_layer.py"],
                                          "controller": {"collision_aware": ["ease"]}}}})
    out = tmp_path / "out"
    done = run_cli("compare", variants, "--out", out, "--workers", "1", "--quiet")
    assert done.returncode == 0, done.stderr
    assert "plugin: importing" in done.stderr and "variants.ease: plugins[0]" in done.stderr
    runs = rows_of(out / "runs.csv")
    capped = [float(r["mean_ease_capped"]) for r in runs if r["variant"] == "ease"]
    assert len(capped) == 2 and all(c > 0 for c in capped)
    assert all(r["mean_ease_capped"] == "" for r in runs if r["variant"] == "bare")


def test_generated_maps_are_what_map_random_writes_for_their_seeds(tmp_path):
    variants = write(tmp_path / "maps.yaml", {
        "worlds": [{"random": {"count": 2, "seed": 100}}], "seeds": 1,
        "set": {"time": {"duration": 10}}, "baseline": "bare", "variants": {"bare": {}}})
    out = tmp_path / "out"
    code, stdout, stderr = cli("compare", variants, "--out", out, "--dry-run")
    assert code == 0, stderr
    assert not out.exists()                                   # a dry run writes nothing
    first = stdout.splitlines()[-1].removeprefix("first run alone: ")
    assert first.startswith("python -m herdphys map random --seed 100 --regions 4 ")
    made = first.split(" && ")[0].split()[3:]
    code, _, stderr = cli(*made[:-2], "--out", tmp_path / "map.yaml")
    assert code == 0, stderr
    code, _, stderr = cli("compare", variants, "--out", out, "--workers", "1", "--quiet")
    assert code == 0, stderr
    assert (out / "maps" / "random-100.yaml").read_bytes() == (tmp_path / "map.yaml").read_bytes()
    assert {r["world"] for r in rows_of(out / "runs.csv")} == {"random-100", "random-101"}


# The walkthrough of docs/compare.md


def test_the_walkthrough_checks_the_example_layer_and_its_first_run_works_as_printed(
        tmp_path):
    done = run_cli("check-controller", "ease", "--plugin", "examples/plugins/my_layer.py",
                   "--steps", "20")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("conforms")
    done = run_cli("compare", "examples/compare-ease.yaml", "--out", tmp_path / "ease",
                   "--quick", "--dry-run")
    assert done.returncode == 0, done.stderr
    assert "--quick: 3 seeds instead of 10; every run cut at 1500 s" in done.stdout
    variants = [line for line in done.stdout.splitlines() if line.startswith("  variant ")]
    assert variants[-1].startswith("  variant ease: controller.collision_aware=[ease] plugins=")
    first = done.stdout.splitlines()[-1].removeprefix("first run alone: ")
    args = shlex.split(first)[3:]
    assert args[0] == str(WORLDS / "crossing.yaml") or args[0].endswith("crossing.yaml")
    run = subprocess.run([sys.executable, "-m", "herdphys", *args, "--quiet", "--out",
                          str(tmp_path / "run")], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "run" / "metrics.json").is_file()


def test_a_quick_report_says_what_it_cut(tiny, tmp_path):
    text = tiny.read_text() + "quick: {seeds: 2, duration: 30}\n"
    variants = write(tmp_path / "quick.yaml", text)
    out = tmp_path / "out"
    code, stdout, stderr = cli("compare", variants, "--out", out, "--quick", "--workers", "1")
    assert code == 0, stderr
    cut = ("--quick: 2 seeds instead of 3; every run cut at 30 s (the worlds ask for up to "
           "60 s), so a run that needs longer ends before its goal")
    assert cut in stdout and cut in (out / "report.md").read_text()
    assert len(rows_of(out / "runs.csv")) == 2 * 3


def test_a_shipped_study_is_found_by_its_bare_name():
    assert find_variants("layers").name == "layers.yaml" and find_variants("layers").is_file()
    assert find_variants("robots").is_file()
    assert find_variants("nosuch").name == "nosuch"
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert '"herdphys.experiments.compare.studies" = ["*.yaml"]' in pyproject


# Bad input: one line, exit 2, nothing written


@pytest.mark.parametrize(("text", "line"), [
    ("worlds: [field.yaml]\nbaseline: bare\nvariant: {bare: {}}\n",
     "variants.yaml: variant: unknown key 'variant' (did you mean 'variants'?)"),
    ("worlds: [field.yaml]\nbaseline: bar\nvariants: {bare: {}, gentle: {}}\n",
     "variants.yaml: baseline: 'bar' is not a variant (did you mean 'bare'?); the variants: "
     "bare, gentle"),
    ("worlds: [feild.yaml]\nbaseline: bare\nvariants: {bare: {}}\n",
     "variants.yaml: worlds[0]: no such world file 'feild.yaml' (did you mean 'field.yaml'?)"),
    ("worlds: [field.yaml]\nbaseline: bare\nvariants: {bare: {}, x: {controler: {k_L: 2}}}\n",
     "variants.yaml: variants.x: controler: unknown key 'controler' (did you mean "
     "'controller'?)"),
    ("worlds: [field.yaml]\nbaseline: bare\n"
     "variants: {bare: {}, x: {controller: {collision_aware: [gentel]}}}\n",
     "variants.yaml: variants.x: controller.collision_aware[0].name: unknown layer 'gentel' "
     "(did you mean 'gentle'?); known: gentle, slide, unblock"),
    ("worlds: [field.yaml]\nbaseline: bare\nvariants: {bare: {}}\nmetrics: [strikes]\n",
     "variants.yaml: metrics[0]: unknown metric 'strikes'"),
])
def test_a_bad_variants_file_is_one_line_naming_the_file_and_the_key(tiny, text, line):
    variants = tiny.parent / "variants.yaml"
    variants.write_text(text)
    out = tiny.parent / "out"
    code, _, stderr = cli("compare", variants, "--out", out)
    assert code == 2
    (got,) = stderr.strip().splitlines()
    assert got.startswith(f"error: {variants.parent / line}" if line.startswith("variants")
                          else f"error: {line}"), got
    assert not out.exists()


def test_an_unknown_baseline_on_the_command_line_is_one_line(tiny, tmp_path):
    code, _, stderr = cli("compare", "--world", tiny.parent / "field.yaml", "--variant",
                          "bare={}", "--variant", "fast={controller: {k_L: 8}}",
                          "--baseline", "base", "--out", tmp_path / "o")
    assert code == 2
    assert stderr.strip() == ("error: --baseline: 'base' is not a variant (did you mean "
                              "'bare'?); the variants: bare, fast")


def test_a_folder_holding_another_comparison_is_refused_without_force(tiny, tmp_path):
    out = tmp_path / "out"
    assert cli("compare", tiny, "--out", out, "--workers", "1", "--quiet")[0] == 0
    other = write(tmp_path / "other.yaml", tiny.read_text().replace("k_L: 8.0", "k_L: 9.0"))
    code, _, stderr = cli("compare", other, "--out", out, "--quiet")
    assert code == 2
    assert stderr.strip() == (f"error: --out {out} holds another comparison (variant faster "
                              "sets other keys); give the same file and options to resume it, "
                              "another --out, or --force to start over")
    assert (out / "report.md").is_file()                     # left as it was
    code, _, stderr = cli("compare", other, "--out", out, "--quiet", "--force", "--workers", "1")
    assert code == 0, stderr
    assert "9.0" in (out / "compare.json").read_text()


def test_a_finished_comparison_grows_by_a_variant_running_only_the_new_runs(tiny, tmp_path):
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    assert cli("compare", tiny, "--out", out, "--workers", "1", "--quiet")[0] == 0
    before = {(r["variant"], r["seed"]): r for r in rows_of(out / "runs.csv")}
    spec = yaml.safe_load(tiny.read_text())
    spec["variants"] = {"bare": {}, "slower": {"controller": {"k_L": 1.0}}, "same": {},
                        "faster": {"controller": {"k_L": 8.0}}}   # a new one in the middle
    grown = write(tmp_path / "grown.yaml", spec)
    code, stdout, stderr = cli("compare", grown, "--out", out, "--workers", "1")
    assert code == 0, stderr
    assert "ran 3 runs" in stdout
    after = rows_of(out / "runs.csv")
    assert all(before[r["variant"], r["seed"]] == r for r in after if r["variant"] != "slower")
    assert "**slower** against **bare**" in (out / "report.md").read_text()
    # The same as the comparison run whole, timing aside.
    assert cli("compare", grown, "--out", fresh, "--workers", "1", "--quiet")[0] == 0
    for name in ("runs.csv", "paired.csv"):
        assert ([{k: v for k, v in r.items() if k not in TIMING} for r in rows_of(out / name)]
                == [{k: v for k, v in r.items() if k not in TIMING}
                    for r in rows_of(fresh / name)]), name
    for name in ("results.csv", "summary.csv"):
        old, new = (rows_of(f / "sweeps" / "field" / name) for f in (out, fresh))
        strip = [c for c in old[0] if "timing." not in c and "wall_time" not in c
                 and "steps_per_second" not in c]
        assert [[r[c] for c in strip] for r in old] == [[r[c] for c in strip] for r in new]


def test_a_comparison_that_drops_a_variant_it_ran_is_refused(tiny, tmp_path):
    out = tmp_path / "out"
    assert cli("compare", tiny, "--out", out, "--workers", "1", "--quiet")[0] == 0
    spec = yaml.safe_load(tiny.read_text())
    del spec["variants"]["same"]
    code, _, stderr = cli("compare", write(tmp_path / "less.yaml", spec), "--out", out)
    assert code == 2 and "(variant same is gone)" in stderr


def test_the_inline_form_sets_keys_for_every_world_and_reports_a_plugin_s_telemetry(
        tiny, tmp_path):
    out = tmp_path / "out"
    code, _, stderr = cli(
        "compare", "--world", tiny.parent / "field.yaml", "--set", "time.duration=40",
        "--set", "controller.k_L=2", "--variant", "bare={}", "--variant",
        f"ease={{plugins: [{EXAMPLE_LAYER}], controller: {{collision_aware: [ease]}}}}",
        "--baseline", "bare", "--seeds", "2", "--out", out, "--workers", "1", "--quiet")
    assert code == 0, stderr
    meta = yaml.safe_load((out / "compare.json").read_text())
    assert meta["worlds"][0]["set"] == ["time.duration=40", "controller.k_L=2"]
    runs = rows_of(out / "runs.csv")
    assert {r["time_to_goal"] for r in runs} == {""} and {r["mean_gain"] for r in runs} == {"2.0"}
    metrics = {r["metric"] for r in rows_of(out / "paired.csv")}
    assert "mean_ease_capped" in metrics and "mean_gain" not in metrics
    code, _, stderr = cli("compare", "--world", tiny.parent / "field.yaml", "--set",
                          "tim.duration=40", "--variant", "bare={}", "--baseline", "bare",
                          "--out", tmp_path / "bad")
    assert code == 2 and len(stderr.strip().splitlines()) == 1
    assert "tim" in stderr and "did you mean 'time'" in stderr


def pair(variant: str, metric: str, diffs: list[float]) -> Paired:
    return paired("field", variant, metric,
                  [Pair("field", k, 1.0, 1.0 + d) for k, d in enumerate(diffs)])


def test_the_report_tells_a_metric_identical_to_the_baseline_from_one_too_close_to_call(tiny):
    plan = plan_compare(load_variants(tiny))
    table = [pair(v, m, d) for v, m, d in (
        ("same", "time_to_goal", [0.0, 0.0, 0.0]),
        ("same", "max_path_deviation", [0.0, 0.0, 0.0]),
        ("same", "mean_gain", [0.0, 0.0, 0.0]),
        ("faster", "time_to_goal", [0.0, 0.0, 0.0]),
        ("faster", "max_path_deviation", [0.5, -0.25, 0.1]),
        ("faster", "mean_gain", [5.0, 5.0, 5.0]))]
    table += [dataclasses.replace(p, world="all") for p in table]
    same, faster = everywhere(plan, table)
    assert same.startswith("**same** against **bare**: Identical to the baseline on every seed")
    assert "Identical to the baseline on every seed in `time_to_goal`." in faster
    assert "No difference the seeds can tell anywhere in `max_path_deviation`." in faster
    assert difference(table[0]) == "identical"


def test_a_clear_but_tiny_difference_prints_its_significant_figures():
    tiny_diff = pair("ease", "formation_error_mean", [9.0e-5, 9.4e-5, 9.8e-5, 9.4e-5])
    assert tiny_diff.significant
    assert difference(tiny_diff) == "**+0.000094 [+0.000089, +0.000099]** ✗"
    usual = pair("gentle", "robot_cow_strikes", [-12.0, -15.0, -13.0, -14.0])
    assert difference(usual) == "**-13.5 [-15.6, -11.4]** ✓"
    unclear = pair("gentle", "formation_error_mean", [1e-5, -2.0, 2.0, 0.5])
    assert difference(unclear) == "+0.13 [-2.50, +2.75]"      # too close to call: as before


def test_the_walkthrough_s_layer_is_the_example_plugin_as_shipped():
    text = (ROOT / "docs" / "compare.md").read_text()
    start = text.index("## 1. Write a layer")
    block = text[text.index("```python\n", start) + 10:text.index("```", text.index(
        "```python\n", start) + 10)]
    example = EXAMPLE_LAYER.read_text()
    for line in block.splitlines():
        code = line.split("  #")[0].rstrip()
        assert code in example, code


@pytest.mark.slow
def test_the_walkthrough_s_comparison_runs_on_quick(tmp_path):
    out = tmp_path / "ease"
    done = run_cli("compare", "examples/compare-ease.yaml", "--out", out, "--quick",
                   "--seeds", "2", "--workers", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    report = (out / "report.md").read_text()
    assert "--quick: 2 seeds instead of 10; every run cut at 1500 s" in report
    assert "## random-102" in report and "| ease |" in report
    runs = rows_of(out / "runs.csv")
    assert len(runs) == 5 * 3 * 2
    assert all(r["mean_ease_capped"] != "" for r in runs if r["variant"] == "ease")


OLD_LOWER = (  # the names compare marked lower-is-better before metrics declared it themselves
    "time_to_goal", "steps", "sim_time", "max_path_deviation", "fraction_outside_bounds",
    "danger_entries", "danger_cow_seconds", "robot_cow_contacts", "robot_cow_strikes",
    "robot_cow_strikes_commanded", "robot_cow_impulse_max", "robot_cow_impulse_total",
    "robot_fence_contacts", "cow_fence_seconds", "leader_blocked_seconds",
    "robot_blocked_seconds", "formation_error_mean", "tracking_error_mean",
    "tracking_error_max", "leader_speed_limited_seconds", "leader_turn_limited_seconds",
    "cows_left_behind", "longest_apart", "cows_apart_at_end", "timing.wall_time_s",
    "danger.D1.entries", "danger.D1.cow_seconds", "danger.D1.touches")


def test_every_metric_says_which_way_is_better_as_compare_marked_it_before():
    from herdphys.experiments.compare.paired import better

    assert all(better(name) == "lower" for name in OLD_LOWER)
    for name in ("reached_goal", "timing.steps_per_second", "danger.D3.closest_approach",
                 "cows_in_goal"):
        assert better(name) == "higher", name
    for name in ("mean_lead_distance", "min_cow_distance", "gain", "unknown_telemetry"):
        assert better(name) is None, name
    for name in ("cows_outside_map_seconds", "cow_flight_seconds", "cow_deep_flight_seconds"):
        assert better(name) == "lower", name      # newer metrics declare it themselves


def test_a_plugin_metric_declares_which_way_is_better_and_compare_reads_it():
    from herdphys import Reporter, register_metric
    from herdphys.experiments.compare.paired import better

    class Calmness(Reporter):
        name = "calmness_declared_higher"
        better = "higher"

        def result(self) -> float:
            return 1.0

    register_metric(Calmness)
    try:
        assert better("calmness_declared_higher") == "higher"
    finally:   # no later run of the process reports it
        from herdphys.engine.reporter import METRICS
        METRICS.remove("calmness_declared_higher")
