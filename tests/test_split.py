"""Whether a herd held together: single linkage at the herd's radius, fences that part cows, and
the patience before a cow apart counts as left behind."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import parse_world
from herdphys.model.split import HerdSplit, largest_gap, link_distance, main_group, patience
from herdphys.model.spread import expected_herd_radius, herd_walking_speed
from tests.conftest import minimal_world
from tools.shared.split_reference import compiled_reference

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


# --- The grid against the pair loop it replaced -------------------------------------------


@pytest.fixture(scope="module")
def reference():
    """The pair loop, compiled: herds of thousands are compared."""
    return compiled_reference()


def same_groups(reference, cows, link, segments=None) -> None:
    cows = np.ascontiguousarray(cows, dtype=np.float64).reshape(-1, 2)
    segments = np.ascontiguousarray(
        np.zeros((0, 4)) if segments is None else segments, dtype=np.float64).reshape(-1, 4)
    old = np.ones(len(cows), dtype=bool)
    new = np.ones(len(cows), dtype=bool)
    expected = reference(cows, link, segments, old)
    assert main_group(cows, link, segments, new) == expected
    assert np.array_equal(new, old)


def random_fences(rng, count: int, low: float, high: float) -> np.ndarray:
    """Loose segments, or one polyline (its segments share ends), across the herd's box."""
    if rng.random() < 0.5:
        return rng.uniform(low, high, (count, 4))
    points = rng.uniform(low, high, (count + 1, 2))
    return np.c_[points[:-1], points[1:]]


def test_the_grid_finds_the_pair_loops_groups_on_random_herds_with_and_without_fences(reference):
    rng = np.random.default_rng(20260101)
    for trial in range(1000):
        m = int(rng.integers(0, 300)) if trial % 100 else int(rng.integers(1000, 3000))
        link = float(rng.uniform(0.5, 40.0))
        spread = float(rng.choice([0.05, 0.5, 2.0, 6.0])) * link      # one cell to many
        centre = rng.uniform(-1e3, 1e3)
        cows = rng.normal(centre, spread, (m, 2))
        if trial % 5 == 0:                   # clumps, gaps near the link distance
            cows += np.round(rng.uniform(0, 3, (m, 2))) * link * rng.uniform(0.9, 1.1)
        fences = None
        if trial % 2:
            fences = random_fences(rng, int(rng.integers(1, 8)), centre - 3 * spread,
                                   centre + 3 * spread + 3 * link)
        same_groups(reference, cows, link, fences)


def test_the_edge_cases_the_grid_must_not_miss(reference):
    link = 10.0
    fence = np.array([[5.0, -100.0, 5.0, 100.0]])
    same_groups(reference, np.zeros((0, 2)), link)                     # no cows
    same_groups(reference, [[3.0, 4.0]], link, fence)                  # one
    same_groups(reference, [[1.0, 1.0]] * 7, link)                     # all on one spot
    rng = np.random.default_rng(7)
    cell = rng.uniform(0.0, 6.0, (200, 2))                             # all in one cell
    same_groups(reference, cell, link)
    same_groups(reference, cell, link, np.array([[3.0, -1.0, 3.0, 7.0]]))      # cut in two
    same_groups(reference, cell, link, np.array([[3.0, -1.0, 3.0, 3.0]]))      # a fence's end
    # Exactly the link distance apart: not linked; a hair nearer: linked.
    for spacing in (link, np.nextafter(link, 0.0), link / np.sqrt(2.0), 0.1 * link):
        lattice = np.array([[i * spacing, j * spacing] for i in range(12) for j in range(12)])
        same_groups(reference, lattice, link)
        same_groups(reference, lattice + 1e6, link)
        same_groups(reference, lattice, link, np.array([[0.0, 2.5 * spacing,
                                                          20 * spacing, 2.5 * spacing]]))
    # Cows on a fence's line (its side left to rounding), on its extension, at its ends.
    t = rng.uniform(-1.0, 2.0, 300)
    a, b = np.array([0.3, 0.7]), np.array([17.1, 9.3])
    on_line = a + t[:, None] * (b - a) + rng.normal(0.0, 1e-9, (300, 1)) * [1.0, -1.0]
    same_groups(reference, on_line, link, np.array([[*a, *b]]))
    same_groups(reference, np.vstack([on_line, cell]), link, np.array([[*a, *b], [*b, 30, 0]]))
    grid_on_fence = np.array([[i * 2.5, y] for y in (50.0, 47.5) for i in range(40)])
    same_groups(reference, grid_on_fence, link, np.array([[10.0, 50.0, 60.0, 50.0]]))
    # More fence segments in one cell than a group's code holds: a zigzag of 80.
    zig = np.array([[i * 0.07, (i % 2) * 0.5, (i + 1) * 0.07, ((i + 1) % 2) * 0.5]
                    for i in range(80)]) + np.array([1.0, 3.0, 1.0, 3.0])
    same_groups(reference, cell, link, zig)
    same_groups(reference, cell, link, np.array([[2.0, 2.0, 2.0, 2.0]]))   # a fence of length 0
    # A spot of cows and a ring of them at the link distance (every pair decided by
    # rounding), two clumps a hair farther apart than it, and a herd parted by a fence that
    # ends beside it.
    angle = rng.uniform(0.0, 2.0 * np.pi, 300)
    ring = np.c_[np.cos(angle), np.sin(angle)] * link * rng.choice([1.0 - 1e-15, 1.0, 1.0 + 1e-15],
                                                                  (300, 1))
    same_groups(reference, np.r_[np.zeros((100, 2)), ring], link)
    disc = rng.uniform(-1.0, 1.0, (400, 2)) * 0.2 * link
    gap = (0.4 * link + link * 1.0001) / np.sqrt(2.0)
    same_groups(reference, np.r_[disc, disc + gap], link)
    strips = np.c_[np.r_[-rng.uniform(0.1, 0.3, 200), rng.uniform(0.1, 0.3, 200)],
                   rng.uniform(0.0, 4.0, 400)]
    for top in (4.5, 2.0):                       # past the strips' end, or within them
        same_groups(reference, strips, link, np.array([[0.0, -100.0, 0.0, top]]))
    # A cell crossed by three fences each way: sixteen groups in it.
    lattice_fences = np.array([[x, -1.0, x, 7.0] for x in (1.5, 3.0, 4.5)]
                              + [[-1.0, y, 7.0, y] for y in (1.5, 3.0, 4.5)])
    same_groups(reference, cell, link, lattice_fences)
    same_groups(reference, cell, link, lattice_fences[:4])
    # Cows stacked on spots either side of a fence that ends a hair past them: parts that
    # cannot be halved.
    end = np.array([[3.0, -50.0, 3.0, 1.002]])
    spots = np.repeat([[2.0, 1.0], [4.0, 1.0]], 20, axis=0)
    same_groups(reference, spots, link, end)
    hair = np.nextafter(2.0, 3.0)
    same_groups(reference, np.repeat([[2.0, 1.0], [hair, 1.0], [4.0, 1.0], [4.0, 1.0]], 10,
                                     axis=0), link, end)
    # Link distances the pair loop takes as they come: none, negative, endless.
    for odd in (0.0, -link, np.inf, 1e200):
        same_groups(reference, cell * 10.0, odd)
        same_groups(reference, cell * 10.0, odd, fence)


def test_the_grid_finds_the_pair_loops_groups_on_the_shipped_worlds(reference):
    from herdphys.engine.sim import Simulation
    from herdphys.io.loading import load_world
    from herdphys.model.split import holding_fences
    from tests.conftest import WORLDS

    rng = np.random.default_rng(3)
    for path in sorted(WORLDS.glob("*.yaml")):
        for contact in ("false", "true"):
            w = load_world(path, [f"physics.collisions={contact}"])
            link, fences = link_distance(w), holding_fences(w)
            herds = [Simulation(w).state.cows]
            corners = [p for fence in w.fences for p in fence.points] or [w.herd.start.center]
            for x, y in corners:         # herds about each fence's ends and bends
                for spread in (0.2, 1.0):
                    herds.append(rng.normal((x, y), spread * link, (300, 2)))
            for cows in herds:
                same_groups(reference, cows, link, fences)


def test_a_herd_with_a_position_that_is_not_a_number_is_refused():
    cows = np.array([[0.0, 0.0], [np.nan, 1.0]])
    with pytest.raises(ValueError, match="finite"):
        main_group(cows, 10.0, np.zeros((0, 4)), np.ones(2, dtype=bool))


def test_a_herd_too_wide_for_the_grid_is_swept_with_the_pair_loops_groups(reference):
    rng = np.random.default_rng(7)
    cows = rng.uniform(0.0, 1e7, (300, 2))
    cows[1] = cows[0] + (1e-10, 0.0)                # one pair within a link of 1e-9 m
    cows[3] = cows[2] + (0.0, 2e-9)                 # one pair just beyond it
    same_groups(reference, cows, 1e-9)
    fence = np.array([[cows[0, 0] + 5e-11, cows[0, 1] - 1.0, cows[0, 0] + 5e-11,
                       cows[0, 1] + 1.0]])
    same_groups(reference, cows, 1e-9, fence)      # the fence parts the close pair
