"""Whether a herd held together: single linkage at the herd's radius, fences that part cows, and
the patience before a cow apart counts as left behind."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import parse_world
from herdphys.model.split import HerdSplit, largest_gap, link_distance, main_group, patience
from herdphys.model.spread import expected_herd_radius, herd_walking_speed
from tests.conftest import minimal_world

FENCE = {"polyline": [[100.0, 0.0], [100.0, 200.0]], "thickness": 0.5}


def world(contact: bool, fences: list | None = None):
    raw = minimal_world(physics={"collisions": contact}, fences=fences or [],
                        robots={"count": 5, "start": {"center": [150, 100], "radius": 3}})
    return parse_world(raw, "w")


def line_of_cows(xs) -> np.ndarray:
    return np.array([[x, 100.0] for x in xs], dtype=float)


def apart(split: HerdSplit, cows: np.ndarray) -> int:
    member = np.ones(len(cows), dtype=bool)
    return main_group(cows, split.link, split.segments, member)


def test_the_link_distance_is_the_herds_radius_and_the_patience_the_time_to_walk_it():
    w = world(False)
    assert link_distance(w) == expected_herd_radius(w)
    assert patience(w) == pytest.approx(expected_herd_radius(w) / herd_walking_speed(w))


def test_a_cow_with_no_herd_mate_within_the_link_distance_is_apart_and_the_chain_holds_the_rest():
    split = HerdSplit.from_world(world(False))
    step = 0.9 * split.link
    chain = line_of_cows([10.0 + step * k for k in range(5)])
    assert apart(split, chain) == 0
    assert largest_gap(chain, split.segments) == pytest.approx(step)
    straggler = np.vstack([chain, [[chain[-1, 0] + 1.1 * split.link, 100.0]]])
    assert apart(split, straggler) == 1


def test_a_fence_parts_the_herd_in_contact_mode_and_not_in_paper_mode():
    cows = line_of_cows([90.0, 95.0, 98.0, 102.0, 105.0])     # three west, two east of x = 100
    contact = HerdSplit.from_world(world(True, [FENCE]))
    paper = HerdSplit.from_world(world(False, [FENCE]))
    assert apart(contact, cows) == 2
    assert apart(paper, cows) == 0
    assert largest_gap(cows, contact.segments) == np.inf


def test_a_cow_apart_for_less_than_the_patience_is_not_left_behind_and_one_apart_longer_is():
    split = HerdSplit(cows=4, link=10.0, patience=100.0)
    together = line_of_cows([0.0, 5.0, 10.0, 15.0])
    strayed = line_of_cows([0.0, 5.0, 10.0, 40.0])
    for _ in range(9):
        split.observe(strayed, 10.0)                 # 90 s apart, then back
    split.observe(together, 10.0)
    assert split.summary() == {"cows_left_behind": 0, "longest_apart": 90.0,
                               "cows_apart_at_end": 0}
    for _ in range(11):
        split.observe(strayed, 10.0)                 # 110 s apart
    assert split.summary() == {"cows_left_behind": 1, "longest_apart": 110.0,
                               "cows_apart_at_end": 1}
