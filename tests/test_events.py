"""The event table: every robot-cow contact begun, as it happened, in the run folder."""

from __future__ import annotations

import json

import yaml

from herdphys.io.record import load_events, load_trajectory
from tests.conftest import run_cli
from tests.test_determinism import CROWD as DETERMINISM_CROWD

# One robot leading a half-follower Strömbom herd through itself (the determinism test's crowd,
# without layers): contacts and strikes, in a run short enough for a test; recorded every 10
# steps, so strikes fall between rows.
CROWD = {**DETERMINISM_CROWD, "name": "view-crowd", "controller": {"method": "lead_herd"},
         "output": {"record_every": 10}}


def test_every_strike_is_in_the_event_table_even_between_recorded_rows(tmp_path):
    world = tmp_path / "crowd.yaml"
    world.write_text(yaml.safe_dump(CROWD))
    crowd_run = tmp_path / "run"
    done = run_cli(world, "--headless", "--quiet", "--out", crowd_run)
    assert done.returncode == 0, done.stderr
    events = load_events(crowd_run)
    metrics = json.loads((crowd_run / "metrics.json").read_text())
    trajectory = load_trajectory(crowd_run)
    assert metrics["robot_cow_strikes"] > 5
    assert int(events["strike"].sum()) == metrics["robot_cow_strikes"]
    assert len(events["t"]) == metrics["robot_cow_contacts"]
    t, so_far = trajectory["t"], trajectory["robot_cow_strikes"]
    for i in range(1, len(t)):            # the rows' increments, strike by strike
        between = (events["t"] > t[i - 1]) & (events["t"] <= t[i]) & events["strike"]
        assert between.sum() == so_far[i] - so_far[i - 1]
