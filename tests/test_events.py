"""The event table: every robot-cow contact begun, as it happened, in the run folder."""

from __future__ import annotations

import json

import yaml

from herdphys.io.record import load_events, load_trajectory
from tests.conftest import run_cli

# One robot leading a half-follower Strömbom herd through itself: contacts and strikes, in a
# run short enough for a test; recorded every 10 steps, so strikes fall between rows.
CROWD = {
    "name": "view-crowd", "seed": 1,
    "map": {"width": 320, "height": 160},
    "time": {"dt": 1.0, "duration": 300},
    "physics": {"collisions": True},
    "herd": {"count": 30, "start": {"center": [80, 80], "radius": 12},
             "model": {"kind": "strombom"}, "robots_as": {"mixed": {"followers": 0.5}}},
    "robots": {"count": 1, "start": {"center": [60, 80], "radius": 0}},
    "goal": {"center": [280, 80], "radius": 15},
    "controller": {"method": "lead_herd"},
    "output": {"record_every": 10},
}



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
