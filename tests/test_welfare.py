"""How cows perceive robots (``herd.robots_as``) and the welfare metrics of every run."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from tests.conftest import minimal_world, run_cli


def schwager_world(robots_as: object = None, steps: int = 150, **metrics: object) -> dict:
    """Twenty Schwager cows with two robots standing still beside them."""
    herd: dict = {"count": 20, "start": {"center": [100, 100], "radius": 8}}
    if robots_as is not None:
        herd["robots_as"] = robots_as
    return minimal_world(herd=herd, robots={"positions": [[104, 100], [96, 103]]},
                         time={"dt": 1.0, "duration": steps},
                         **({"metrics": metrics} if metrics else {}))


def metrics_of(raw: dict) -> dict:
    return run_world(parse_world(raw, "welfare")).metrics


def test_a_schwager_herd_flees_robots_it_fears_and_reports_flight_seconds():
    feared = metrics_of(schwager_world("threat"))
    members = metrics_of(schwager_world())
    assert feared["cow_flight_seconds"] > 0
    assert feared["herd_pressure_mean"] > 0
    assert members["cow_flight_seconds"] == 0
    assert members["herd_pressure_mean"] == 0


def test_cows_that_fear_still_robots_end_outside_their_flight_zone():
    sim = Simulation(parse_world(schwager_world("threat", steps=400), "flee"), jit=False)
    start = np.hypot(*(sim.state.cows - sim.state.robots[0]).T).min()
    for _ in range(400):
        sim.step()
    robots = sim.state.robots
    nearest = np.min([np.hypot(*(sim.state.cows - r).T) for r in robots], axis=0)
    assert start < 8.0 < np.median(nearest)


def test_member_robots_are_the_papers_path_bit_for_bit():
    given = run_world(parse_world(schwager_world("member"), "a"), record=True)
    default = run_world(parse_world(schwager_world(), "b"), record=True)
    assert np.array_equal(given.recorder.arrays()["cows"], default.recorder.arrays()["cows"])


def test_a_mixed_herd_of_only_followers_moves_as_a_herd_of_members():
    mixed = run_world(parse_world(schwager_world({"mixed": {"followers": 1.0}}), "m"),
                      record=True).recorder.arrays()["cows"]
    members = run_world(parse_world(schwager_world(), "b"), record=True).recorder.arrays()["cows"]
    np.testing.assert_allclose(mixed, members, rtol=0, atol=1e-9)


def test_mixed_roles_are_drawn_in_proportion_and_switch_at_the_given_rate():
    raw = schwager_world({"mixed": {"followers": 0.3, "switch_probability": 0.1}}, steps=200)
    raw["herd"] = {"count": 400, "start": {"center": [100, 100], "radius": 60}}
    raw["map"] = {"width": 300, "height": 300}
    raw["herd"]["robots_as"] = {"mixed": {"followers": 0.3, "switch_probability": 0.1}}
    sim = Simulation(parse_world(raw, "mixed"), jit=False)
    roles = sim.perception.evader
    assert (~roles).mean() == pytest.approx(0.3, abs=0.06)
    before = roles.copy()
    flips = 0
    for _ in range(20):
        sim.step()
        flips += int((roles != before).sum())
        before = roles.copy()
    assert flips / (20 * 400) == pytest.approx(0.1, abs=0.02)


def test_cows_faster_than_the_running_speed_count_as_running():
    slow = metrics_of(schwager_world("threat", running_speed=0.05))
    default = metrics_of(schwager_world("threat"))
    assert slow["cow_running_seconds"] > default["cow_running_seconds"]
    assert slow["max_cow_speed"] == default["max_cow_speed"] > 0.05


def test_every_run_reports_the_welfare_metrics():
    for name in ("cow_flight_seconds", "cow_running_seconds", "max_cow_speed",
                 "herd_pressure_mean"):
        assert name in metrics_of(minimal_world(time={"dt": 1.0, "duration": 5}))


@pytest.mark.parametrize(("robots_as", "message"), [
    ("thret", "herd.robots_as: must be 'member' or 'threat' or {threat: {radius, strength, "
              "radius_sd, edge_push, balance, blind_spot}} or {mixed: {followers, "
              "switch_probability} and the threat's keys}, got 'thret'"),
    ({"threat": {"radius": -1.0}}, "herd.robots_as.threat.radius: must be > 0"),
    ({"mixd": {"followers": 0.5}}, "herd.robots_as.mixd: unknown key 'mixd' (did you mean "
                                   "'mixed'?)"),
    ({"mixed": {"followers": 1.5}}, "herd.robots_as.mixed.followers: must be in [0, 1]"),
    ({"mixed": {}}, "herd.robots_as.mixed.followers: required key is missing"),
    ({"threat": {}, "mixed": {"followers": 0.5}},
     "herd.robots_as: give one of threat or mixed, not both"),
    ({}, "herd.robots_as: give one of threat ({threat: {radius: .., strength: ..}}) or mixed"),
])
def test_bad_perceptions_are_one_line_errors_at_their_key(robots_as, message):
    with pytest.raises(WorldError) as err:
        parse_world(schwager_world(robots_as), "bad.yaml")
    assert message in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


def test_a_threat_and_a_mixed_herd_at_once_is_refused_in_one_line_with_exit_2(write_world):
    path = write_world(schwager_world({"threat": {"radius": 5.0}, "mixed": {"followers": 0.5}}))
    done = run_cli("check", path)
    assert done.returncode == 2
    assert done.stderr == f"error: {path}: herd.robots_as: give one of threat or mixed, not both\n"


def test_bad_strombom_parameters_are_errors_with_did_you_mean():
    raw = minimal_world(herd={"count": 5, "start": {"center": [100, 100], "radius": 5},
                              "model": {"kind": "strombom", "r_sheep": 2.0}})
    with pytest.raises(WorldError, match=r"herd\.model: unknown key 'r_sheep' "
                                         r"\(did you mean 'r_s'\?\)"):
        parse_world(raw, "bad.yaml")
    raw["herd"]["model"] = {"kind": "strombom", "graze_probability": 2.0}
    with pytest.raises(WorldError, match=r"graze_probability: must be in \[0, 1\]"):
        parse_world(raw, "bad.yaml")
