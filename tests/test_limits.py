"""Worlds that cannot start are refused at validation, in one line, before anything is built."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.cli import main as cli_main
from herdphys.io.loading import load_world, parse_world
from herdphys.model.placement import scatter_in_disc
from herdphys.schema import limits
from herdphys.schema.errors import WorldError
from tests.conftest import PAPER_WORLD, minimal_world


def refusal(*overrides: str) -> WorldError:
    with pytest.raises(WorldError) as caught:
        load_world(PAPER_WORLD, overrides)
    return caught.value


def test_a_billion_cows_in_the_paper_disc_are_refused_naming_the_count_and_what_fits():
    error = refusal("herd.count=1000000000")
    assert error.source == "--set" and error.key == "herd.count"
    assert "cannot place 1000000000 cows at least 1.5 m apart" in error.message
    assert "at most 555 fit" in error.message
    assert "\n" not in str(error)


def test_a_disc_made_too_small_is_refused_naming_the_radius_and_the_radius_that_fits():
    error = refusal("herd.start.radius=3")
    assert error.key == "herd.start.radius"
    assert "cannot place 30 cows at least 1.5 m apart in a disc of radius 3 m" in error.message
    assert "at most 8 fit" in error.message
    assert "enlarge herd.start.radius to 5.9 m" in error.message


def test_the_count_that_fits_is_placed_and_one_more_is_refused():
    radius, spacing = 10.0, 1.5
    fits = limits.placeable_count(radius, spacing)
    assert fits == 88
    base = minimal_world(herd={"count": fits, "start": {"center": [100, 100], "radius": radius}})
    world = parse_world(base, "w.yaml")
    for seed in range(5):
        points = scatter_in_disc(np.random.default_rng(seed), fits, (100.0, 100.0), radius,
                                 spacing)
        assert len(points) == fits
    base["herd"]["count"] = fits + 1
    with pytest.raises(WorldError, match=r"herd.start.radius: cannot place 89 cows"):
        parse_world(base, "w.yaml")
    assert world.herd.count == fits


def test_the_suggested_radius_holds_the_herd():
    for count in (2, 30, 1000, 123_456):
        radius = limits.radius_for(count, 1.5)
        assert limits.placeable_count(radius * 1.0001, 1.5) >= count


def test_one_cow_always_fits_and_no_spacing_means_no_room_limit():
    assert limits.placeable_count(0.0, 1.5) == 1
    assert limits.placeable_count(1.0, 0.0) is None


def test_more_cows_than_the_memory_holds_are_refused_with_the_memory_they_need():
    error = refusal("herd.count=1000000000", "herd.spacing=0")   # no spacing: room for any
    assert error.key == "herd.count"
    assert "1000000000 cows need about 4.1 TB of memory to simulate" in error.message
    assert "available" in error.message


def test_a_hundred_million_robots_are_refused_too():
    # Their circle (1.6e7 m) needs the widest map a world may have to stay near it.
    error = refusal("robots.count=100000000", "robots.start.radius=2e7", "map.width=1e7")
    assert error.key == "robots.count"
    assert "100000000 robots need about 409.7 GB of memory" in error.message


def test_a_billion_robots_in_the_default_disc_are_refused_for_room_first():
    error = refusal("robots.count=1000000000")
    assert error.key == "robots.start.radius"
    assert "closer than their size" in error.message


def test_a_recording_beyond_the_memory_is_refused_naming_record_every(monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 2_000_000_000)
    error = refusal("herd.count=20000", "herd.start.radius=500", "output.record_every=1")
    assert error.key == "output.record_every"
    assert "recording 40002 rows of 640 KB needs about 51.2 GB" in error.message
    every = int(error.message.split("record every ")[1].split()[0])
    ok = load_world(PAPER_WORLD, ["herd.count=20000", "herd.start.radius=500",
                                  f"output.record_every={every}"])
    assert ok.output.record_every == every


def test_check_answers_a_huge_herd_at_once_with_one_line(capsys):
    code = cli_main(["check", str(PAPER_WORLD), "--set", "herd.count=1000000000"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [err[0]] and "herd.count: cannot place 1000000000 cows" in err[0]


def test_the_room_and_memory_arithmetic_takes_any_number_without_overflowing():
    assert limits.placeable_count(1e300, 1.5) is None          # any herd fits
    assert limits.placeable_count(25.0, 1e-300) is None
    assert limits.placeable_count(25.0, 5e-324) is None        # half of it is no spacing
    assert limits.radius_for(10**400, 1.5) == float("inf")
    assert limits.size_text(10**400) == "1.8e+293 PB"          # the largest double's worth
    assert limits.size_text(4.1e12) == "4.1 TB"


@pytest.mark.parametrize(("override", "key", "says"), [
    ("herd.start.radius=1e300", "herd.start.radius", "places cows more than 10 map sizes"),
    ("herd.spacing=1e-300", None, None),                                   # valid: no room limit
    (f"herd.count={10**400}", "herd.count", "must be at most 9223372036854775807 (2^63 - 1"),
    (f"robots.count={2**63}", "robots.count", "must be at most 9223372036854775807 (2^63 - 1"),
    ("herd.start.radius=1e11", "herd.start.radius", "(6000 m) outside the 600 x 400 map"),
    ("robots.start.radius=1e11", "robots.start.radius", "places robots more than 10 map"),
], ids=["huge disc", "tiny spacing", "huge herd", "robots past 64 bits", "herd 1e11 m out",
        "robots 1e11 m out"])
def test_check_answers_extreme_numbers_in_one_line_naming_the_key(capsys, override, key, says):
    code = cli_main(["check", str(PAPER_WORLD), "--set", override])
    out, err = capsys.readouterr()
    if key is None:
        assert code == 0 and out.startswith("ok: ")
        return
    assert code == 2, err
    (line,) = err.strip().splitlines()
    assert line.startswith(f"error: --set: {key}: ") and says in line


def test_check_builds_no_simulation(monkeypatch, capsys):
    from herdphys.engine import sim

    def refuse(*args, **kwargs):
        raise AssertionError("check built a simulation")

    monkeypatch.setattr(sim.Simulation, "__init__", refuse)
    assert cli_main(["check", str(PAPER_WORLD), "--set", "physics.collisions=true"]) == 0
    assert capsys.readouterr().out.startswith("ok: ")


def test_a_disc_as_wide_as_ten_map_sizes_starts_and_a_wider_one_is_refused():
    edge = {"count": 3, "start": {"center": [0, 0], "radius": 2000.0}, "spacing": 0.0}
    world = parse_world(minimal_world(herd=edge), "w.yaml")    # 10 x 200 m: the limit
    from herdphys.engine.sim import Simulation

    Simulation(world, "w.yaml", jit=False)                     # no fault at step 0
    edge["start"]["radius"] = 2000.5
    with pytest.raises(WorldError, match=r"herd.start.radius: 2000.5 m places cows more "
                                         r"than 10 map sizes \(2000 m\)"):
        parse_world(minimal_world(herd=edge), "w.yaml")
