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
    error = refusal("herd.count=1000000000", "herd.start.radius=100000", "herd.spacing=0")
    assert error.key == "herd.count"
    assert "1000000000 cows need about 4.1 TB of memory to simulate" in error.message
    assert "available" in error.message


def test_a_billion_robots_are_refused_too():
    error = refusal("robots.count=1000000000", "robots.start.radius=1e9")
    assert error.key == "robots.count"
    assert "1000000000 robots need about 4.1 TB of memory" in error.message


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
