"""``output.record_cows``: a run that records only some of its cows.

The simulation, its metrics and the herd centre are the whole herd's; only the per-cow columns
of the recording are thinned, and ``trajectory.npz`` says which cows they hold (``cow_ids``),
so the renderer and the plots draw those.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from herdphys.cli import main as cli_main
from herdphys.experiments.paper.trajectory_metrics import trajectory_metrics
from herdphys.io.loading import load_world, parse_world
from herdphys.io.record import load_trajectory
from herdphys.run import run_world
from herdphys.schema import limits
from herdphys.schema.errors import WorldError
from herdphys.schema.rows import COW_IDS_KEY, cow_ids, rows_of
from tests.conftest import PAPER_WORLD, minimal_world

PER_COW = ("cows", "cow_velocities", "last_strike")


def paper_run(tmp_path, name, *overrides):
    world = load_world(PAPER_WORLD, ["time.duration=60", *overrides])
    out = tmp_path / name
    result = run_world(world, str(PAPER_WORLD), out=out)
    assert result.recorder is not None
    return world, out


def metrics_of(folder):
    metrics = json.loads((folder / "metrics.json").read_text())
    for timing in ("wall_time_s", "steps_per_second"):
        metrics.pop(timing)
    return metrics


def test_every_kth_cow_is_recorded_with_its_ids_and_the_run_is_the_same(tmp_path):
    _, full = paper_run(tmp_path, "full")
    _, some = paper_run(tmp_path, "some", "output.record_cows.every=7")
    a, b = load_trajectory(full), load_trajectory(some)
    assert b[COW_IDS_KEY].tolist() == [0, 7, 14, 21, 28]
    assert b[COW_IDS_KEY].dtype == np.int64
    assert b["cows"].shape == (len(a["t"]), 5, 2)
    assert b["last_strike"].shape == (len(a["t"]), 5)
    for name in PER_COW:   # the same cows, to the bit
        np.testing.assert_array_equal(b[name], a[name][:, b[COW_IDS_KEY]])
    # The herd centre and everything else is the whole herd's, as without a subset.
    for name in set(a) - set(PER_COW):
        np.testing.assert_array_equal(b[name], a[name], err_msg=name)
    np.testing.assert_allclose(b["herd_center"], a["cows"].mean(axis=1), atol=1e-9)
    assert metrics_of(some) == metrics_of(full)


def test_the_first_n_cows_are_recorded_in_contact_mode_with_their_strikes(tmp_path):
    overrides = ("physics.collisions=true", "time.duration=20", "output.record_every=5")
    _, full = paper_run(tmp_path, "full", *overrides)
    _, some = paper_run(tmp_path, "some", *overrides, "output.record_cows.first=4")
    a, b = load_trajectory(full), load_trajectory(some)
    assert b[COW_IDS_KEY].tolist() == [0, 1, 2, 3]
    assert b["cows"].shape == (len(a["t"]), 4, 2)
    for name in PER_COW:
        np.testing.assert_array_equal(b[name], a[name][:, :4])
    np.testing.assert_array_equal(b["herd_center"], a["herd_center"])


def test_recording_every_cow_is_the_default_and_writes_what_it_always_did(tmp_path):
    world, out = paper_run(tmp_path, "full")
    assert world.output.record_cows == "all"
    traj = load_trajectory(out)
    assert COW_IDS_KEY not in traj
    assert cow_ids(traj).tolist() == list(range(30))   # a trajectory without ids: every cow
    assert "record_cows" not in yaml.safe_load((out / "world.yaml").read_text())["output"]


def test_the_resolved_world_names_the_subset_and_runs_the_same_again(tmp_path):
    _, out = paper_run(tmp_path, "some", "output.record_cows.first=3")
    resolved = yaml.safe_load((out / "world.yaml").read_text())
    assert resolved["output"]["record_cows"] == {"first": 3}
    again = load_world(out / "world.yaml")
    assert again.output.recorded_cows(again.herd.size) == range(3)


@pytest.mark.parametrize(("value", "message"), [
    ("output.record_cows.every=0", "--set: output.record_cows.every: must be >= 1"),
    ("output.record_cows.first=-2", "--set: output.record_cows.first: must be >= 1"),
    ("output.record_cows.first=31",
     "--set: output.record_cows.first: 31 is more than the herd's 30 cows"),
    ("output.record_cows={}",
     "--set: output.record_cows: must be 'all' or {every: k} or {first: N}, got {}"),
    ("output.record_cows={every: 2, first: 3}",
     "--set: output.record_cows: must be 'all' or {every: k} or {first: N}, "
     "got {every: 2, first: 3}"),
    ("output.record_cows=some",
     "--set: output.record_cows: must be 'all' or {every: k} or {first: N}, got 'some'"),
    ("output.record_cows.evry=2",
     "--set: output.record_cows.evry: unknown key 'evry' (did you mean 'every'?)"),
])
def test_a_bad_subset_is_one_line_naming_the_key_and_exits_2(capsys, value, message):
    code = cli_main(["check", str(PAPER_WORLD), "--set", value])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [f"error: {message}"]


def test_a_bad_subset_in_a_world_file_names_the_file(write_world):
    path = write_world(minimal_world(output={"record_cows": {"every": 1.5}}), "w.yaml")
    with pytest.raises(WorldError) as caught:
        load_world(path)
    assert str(caught.value) == f"{path}: output.record_cows.every: must be a whole number, got 1.5"


def test_the_recorders_memory_counts_only_the_recorded_cows():
    world = load_world(PAPER_WORLD, ["herd.count=20000", "herd.start.radius=500"])
    some = load_world(PAPER_WORLD, ["herd.count=20000", "herd.start.radius=500",
                                    "output.record_cows.every=10"])
    first = load_world(PAPER_WORLD, ["herd.count=20000", "herd.start.radius=500",
                                     "output.record_cows.first=100"])
    assert limits.recorded_agents(world) == 20000 + 5
    assert limits.recorded_agents(some) == 2000 + 5
    assert limits.recorded_agents(first) == 100 + 5
    rows = limits.recorded_rows(world)
    assert limits.recorder_bytes(some) == 2 * rows * 32 * 2005
    assert limits.recorder_bytes(some) < limits.recorder_bytes(world) / 9


def test_a_recording_beyond_the_memory_suggests_a_subset_that_fits(monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 2_000_000_000)
    big = ["herd.count=20000", "herd.start.radius=500", "output.record_every=1"]
    with pytest.raises(WorldError) as caught:
        load_world(PAPER_WORLD, big)
    error = caught.value
    assert error.key == "output.record_every"
    assert "record some of the cows (output.record_cows: {every: " in error.message
    k = int(error.message.split("{every: ")[1].split("}")[0])
    ok = load_world(PAPER_WORLD, [*big, f"output.record_cows.every={k}"])
    assert ok.output.record_every == 1
    # A subset that is still too large is counted as the subset, and said so.
    with pytest.raises(WorldError) as caught:
        load_world(PAPER_WORLD, [*big, "output.record_cows.every=2"])
    assert "rows of 320 KB (10000 of 20000 cows) needs about 25.6 GB" in caught.value.message


def test_a_subset_run_renders_the_recorded_cows_and_no_others(tmp_path):
    from herdphys.render import style, use_dummy_drivers

    use_dummy_drivers()
    from herdphys.render.movie import render_run
    from herdphys.render.options import RenderOptions
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row

    raw = minimal_world(herd={"positions": [[50, 50], [150, 150], [50, 150]], "radius": 3.0},
                        output={"record_every": 1, "record_cows": {"first": 1}},
                        time={"dt": 1.0, "duration": 3})
    raw["herd"]["model"] = {"noise_var": 0.0, "theta1": 0.0, "theta2": 0.0}
    world = parse_world(raw, "test")
    out = tmp_path / "run"
    run_world(world, "test", out=out)
    traj = load_trajectory(out)
    assert traj["cows"].shape == (4, 1, 2)
    scene = Scene(world, (480, 480))
    surface = scene.draw(frame_from_row(next(rows_of(traj)), History()))

    def color(x, y):
        return tuple(surface.get_at(tuple(round(v) for v in scene.view.point(x, y)))[:3])

    assert color(50, 50) == style.COW
    assert color(150, 150) != style.COW and color(50, 150) != style.COW
    movie = render_run(out, None, tmp_path / "frames", RenderOptions(size=(320, None)))
    assert movie.frames >= 1 and len(list((tmp_path / "frames").glob("*.png"))) == movie.frames


def test_a_subset_run_plots(tmp_path):
    from herdphys.render.plots import plot_all

    world, out = paper_run(tmp_path, "some", "output.record_cows.every=3")
    written = plot_all(world, load_trajectory(out), tmp_path / "plots", formats=("png",))
    made = {w.name for w in written if w.paths}
    assert {"trajectory", "timeseries"} <= made


def test_distances_between_some_of_the_cows_are_not_reported_as_the_herds(tmp_path):
    world, out = paper_run(tmp_path, "some", "output.record_cows.every=3")
    numbers = trajectory_metrics(world, load_trajectory(out), {})
    assert numbers["herd_radius"] is None and numbers["nearest_neighbour"] is None
    assert numbers["mean_separation"] is not None   # the herd centre is the whole herd's
