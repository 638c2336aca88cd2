"""physics.broadphase: pymunk's tree (the default) or a spatial hash sized from the bodies."""

from __future__ import annotations

import numpy as np

from herdphys.engine.substeps import spatial_hash
from herdphys.io.loading import parse_world
from herdphys.io.world_warnings import world_warnings
from herdphys.model.herd import NoiseSource
from herdphys.run import run_world
from tests.conftest import minimal_world


def crowded_contact_world(broadphase: str) -> dict:
    return minimal_world(
        physics={"collisions": True, "broadphase": broadphase},
        time={"dt": 1.0, "duration": 40},
        herd={"count": 60, "start": {"center": [100, 100], "radius": 9}},
        robots={"count": 2, "start": {"center": [100, 100], "radius": 2}},
    )


def test_the_hash_is_off_by_default_and_sized_from_the_largest_body():
    assert spatial_hash(parse_world(minimal_world(), "w")) is None
    world = parse_world(crowded_contact_world("hash"), "w")
    assert spatial_hash(world) == (3.0 * 0.75, 10 * 62)
    sized = crowded_contact_world("hash")
    sized["physics"]["hash_cell"] = 4.0
    assert spatial_hash(parse_world(sized, "w")) == (4.0, 620)


def test_bodies_collide_just_as_well_with_the_hash():
    closest = {}
    for broadphase in ("tree", "hash"):
        result = run_world(parse_world(crowded_contact_world(broadphase), "w"), record=True)
        closest[broadphase] = result.metrics["min_cow_distance"]
        assert result.recorder.arrays()["contacts"].max() > 0
    # Cows of radius 0.75 m keep about 1.5 m apart with either broad phase.
    assert closest["tree"] > 1.4 and closest["hash"] > 1.4


def test_a_hash_in_paper_mode_and_an_exact_kernel_for_a_huge_herd_are_warned_about():
    world = parse_world(minimal_world(
        physics={"collisions": False, "broadphase": "hash"},
        herd={"count": 8000, "start": {"center": [100, 100], "radius": 120}}), "w.yaml")
    warnings = list(world_warnings(world, "w.yaml"))
    assert any("physics.broadphase: hash has no effect in paper mode" in w for w in warnings)
    assert any("herd.interaction: exact takes at least" in w for w in warnings)


def test_a_large_herd_draws_its_noise_in_smaller_blocks_of_the_same_numbers():
    big = NoiseSource(np.random.default_rng(5), 300, 0.0122)
    small = NoiseSource(np.random.default_rng(5), 300, 0.0122, max_bytes=16 * 300 * 3)
    for _ in range(10):
        assert np.array_equal(big.draw(), small.draw())
