"""``herdphys plot``: every figure, as PNG and SVG, for a run or a world file."""

from __future__ import annotations

import pytest
from PIL import Image

from tests.conftest import WORLDS, minimal_world, run_cli

FIGURES = ("trajectory", "timeseries", "pair_force", "field")


@pytest.fixture(scope="module")
def field_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("plots") / "run"
    done = run_cli(WORLDS / "paper-potential-field.yaml", "--headless", "--quiet", "--out", out,
                   "--set", "time.duration=300")
    assert done.returncode == 0, done.stderr
    return out


def test_plot_writes_every_figure_as_png_and_svg(field_run):
    done = run_cli("plot", field_run)
    assert done.returncode == 0, done.stderr
    for name in FIGURES:
        png, svg = field_run / "plots" / f"{name}.png", field_run / "plots" / f"{name}.svg"
        with Image.open(png) as im:
            assert im.format == "PNG" and min(im.size) > 300, name
        assert svg.read_text().lstrip().startswith("<?xml") and "</svg>" in svg.read_text()
        assert name in done.stdout
    assert not list((field_run / "plots").glob(".*")), "no temporary file is left behind"


def test_a_world_without_a_goal_skips_the_field_with_a_note(tmp_path, write_world):
    world = write_world(minimal_world())
    run = tmp_path / "run"
    assert run_cli(world, "--headless", "--quiet", "--out", run).returncode == 0
    done = run_cli("plot", run, "--format", "png", "--out", tmp_path / "figs")
    assert done.returncode == 0, done.stderr
    assert "field" in done.stdout and "skipped" in done.stdout and "no goal" in done.stdout
    written = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert written == ["pair_force.png", "timeseries.png", "trajectory.png"]


def test_a_world_file_gets_the_figures_that_need_no_run(tmp_path):
    done = run_cli("plot", WORLDS / "paper-potential-field.yaml", "--out", tmp_path,
                   "--format", "png")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "field.png", "pair_force.png", "trajectory.png"]
    assert "timeseries" in done.stdout and "skipped" in done.stdout


def test_plot_of_something_that_is_not_a_run_is_one_line(tmp_path):
    done = run_cli("plot", tmp_path)
    assert done.returncode == 2 and "not a run folder" in done.stderr
    assert "Traceback" not in done.stderr


def test_several_runs_get_a_stacked_comparison_and_an_overlay_on_their_shared_map(tmp_path):
    runs = []
    for k_L in (3, 8):
        run = tmp_path / f"k{k_L}"
        done = run_cli(WORLDS / "paper-fixed-gain.yaml", "--headless", "--quiet", "--out", run,
                       "--set", "time.duration=200", "--set", f"controller.k_L={k_L}")
        assert done.returncode == 0, done.stderr
        runs.append(run)
    done = run_cli("plot", *runs, "--out", tmp_path / "figs", "--format", "png")
    assert done.returncode == 0, done.stderr
    figs = tmp_path / "figs"
    assert (figs / "comparison.png").is_file() and (figs / "overlay.png").is_file()
    for run in runs:  # each run's own figures, apart
        assert (figs / run.name / "trajectory.png").is_file()
    with Image.open(figs / "comparison.png") as two, Image.open(figs / "overlay.png") as one:
        assert two.size[1] > 1.6 * one.size[1]  # one map per run, stacked
