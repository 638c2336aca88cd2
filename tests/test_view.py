"""``herdphys view``: a saved run in the Rerun viewer, and the event table it reads.

The recording is saved (``--save``) and read back with Rerun's own reader: what a researcher
scrubs through is what the run folder holds.
"""

from __future__ import annotations

import json
from collections import defaultdict

import numpy as np
import pytest

from herdphys.io.record import load_events, load_trajectory
from tests.conftest import run_cli
from tests.test_events import CROWD

rerun = pytest.importorskip("rerun", reason="the viewer extra (rerun-sdk) is not installed")
from rerun.chunk import RrdReader  # noqa: E402


def _entities(path) -> dict[str, list]:
    chunks: dict[str, list] = defaultdict(list)
    for chunk in RrdReader(path).stream():
        chunks[chunk.entity_path].append(chunk)
    return chunks


def _times(chunks) -> np.ndarray:
    """The sim_time values (s) of an entity's chunks."""
    out = []
    for chunk in chunks:
        batch = chunk.to_record_batch()
        if "sim_time" in batch.schema.names:
            out.append(batch.column("sim_time").cast("int64").to_numpy() / 1e9)
    return np.concatenate(out) if out else np.zeros(0)


@pytest.fixture(scope="module")
def crowd_run(tmp_path_factory):
    import yaml

    folder = tmp_path_factory.mktemp("view")
    world = folder / "crowd.yaml"
    world.write_text(yaml.safe_dump(CROWD))
    done = run_cli(world, "--headless", "--quiet", "--out", folder / "run")
    assert done.returncode == 0, done.stderr
    return folder / "run"


def test_a_saved_recording_holds_the_map_the_bodies_the_events_and_the_numbers(
        crowd_run, tmp_path):
    rrd = tmp_path / "crowd.rrd"
    done = run_cli("view", crowd_run, "--save", rrd)
    assert done.returncode == 0, done.stderr
    assert "saved to" in done.stdout
    chunks = _entities(rrd)
    for entity in ("/map/border", "/map/goal", "/map/cows", "/map/robots/leader",
                   "/map/herd_center", "/map/strikes", "/events/log",
                   "/series/herd/robot_cow_strikes", "/series/robots/0/commanded_speed",
                   "/series/robots/0/achieved_speed", "/series/events/impulse"):
        assert entity in chunks, entity
    trajectory = load_trajectory(crowd_run)
    cows = _times(chunks["/map/cows"])
    assert cows.min() == trajectory["t"][0] and cows.max() == trajectory["t"][-1]
    metrics = json.loads((crowd_run / "metrics.json").read_text())
    logged = sum(c.num_rows for c in chunks["/events/log"])
    assert logged == metrics["robot_cow_strikes"]
    strikes = np.sort(_times(chunks["/map/strikes"]))
    events = load_events(crowd_run)
    assert np.allclose(strikes, np.sort(events["t"][events["strike"]]))


def test_every_n_thins_the_rows_but_never_the_events(crowd_run, tmp_path):
    rrd = tmp_path / "thin.rrd"
    assert run_cli("view", crowd_run, "--save", rrd, "--every", "5").returncode == 0
    chunks = _entities(rrd)
    rows = len(load_trajectory(crowd_run)["t"])
    assert sum(c.num_rows for c in chunks["/map/cows"] if not c.is_static) == \
        len(range(0, rows, 5)) + (0 if (rows - 1) % 5 == 0 else 1)
    metrics = json.loads((crowd_run / "metrics.json").read_text())
    assert sum(c.num_rows for c in chunks["/events/log"]) == metrics["robot_cow_strikes"]


def test_a_folder_without_events_and_a_paper_mode_run_still_open(crowd_run, tmp_path, write_world):
    import shutil

    old = tmp_path / "old"
    shutil.copytree(crowd_run, old)
    (old / "events.npz").unlink()                 # written before the events were
    assert run_cli("view", old, "--save", tmp_path / "old.rrd").returncode == 0
    paper = write_world({**CROWD, "physics": {"collisions": False}, "name": "view-paper",
                         "output": {"record_every": 10, "record_cows": {"every": 3}}})
    assert run_cli(paper, "--headless", "--quiet", "--out", tmp_path / "paper").returncode == 0
    assert not (tmp_path / "paper" / "events.npz").exists()
    done = run_cli("view", tmp_path / "paper", "--save", tmp_path / "paper.rrd")
    assert done.returncode == 0, done.stderr
    chunks = _entities(tmp_path / "paper.rrd")
    assert "/map/strikes" not in chunks and "/map/cows" in chunks


def test_without_a_display_or_save_it_says_how_to_save(crowd_run):
    done = run_cli("view", crowd_run, display=False)
    assert done.returncode == 2
    assert "--save" in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_bad_input_is_one_line(crowd_run, tmp_path):
    for args, words in ((("view", tmp_path / "nowhere", "--save", tmp_path / "x.rrd"),
                         "no such run folder"),
                        (("view", crowd_run, "--save", tmp_path / "x.mp4"), ".rrd"),
                        (("view", crowd_run, "--save", tmp_path / "x.rrd", "--every", "0"),
                         "--every")):
        done = run_cli(*args)
        assert done.returncode == 2, args
        assert words in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_without_the_extra_view_names_it(monkeypatch, capsys, crowd_run):
    import importlib.util

    from herdphys.cli import main

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "rerun" else real(name, *a))
    assert main(["view", str(crowd_run), "--save", "x.rrd"]) == 2
    assert "pip install 'herdphys[viewer]'" in capsys.readouterr().err


def test_a_zoom_box_is_given_north_up_and_lands_in_the_mirrored_view():
    """The map view draws the root's space, where the map's mirror has put y = height - north:
    a box in world metres becomes that box turned over, so what is north shows at the top."""
    from herdphys.render.rerun_log import MapBox

    box = MapBox(x=(50.0, 100.0), y=(10.0, 40.0), map_height=160.0)
    assert box.bounds().range.as_arrow_array().to_pylist() == [
        {"x_range": [50.0, 100.0], "y_range": [120.0, 150.0]}]
