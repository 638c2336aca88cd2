"""What is sound in a world but likely not what its author meant: warnings, one line each.

``check``, ``run``, ``sweep``, ``calibrate`` and ``compare`` print them after loading; none
stops a run. Each names the source (the world file) and the key, like an error.
"""

from __future__ import annotations

from collections.abc import Iterator

from herdphys.schema.world import World


def world_warnings(world: World, source: str) -> Iterator[str]:
    """The warnings of a loaded world, each ``SOURCE: what and why``."""
    if world.all_fences and not world.enforces_fences:
        which = "fences" if world.fences else "the map's edge fence (map.edge: fence)"
        yield (f"{source}: {which} {'are' if world.fences else 'is'} not enforced in paper "
               "mode (physics.collisions: false); cows and robots pass through "
               f"{'them' if world.fences else 'it'}")
    planned = world.path.planned if world.path is not None else None
    if planned is not None and planned.tightest_turn is not None and \
            planned.plan.turn_radius is not None and \
            not _turns_as_asked(planned.tightest_turn, planned.plan.turn_radius):
        turn = ("a sharp corner" if planned.tightest_turn == 0.0
                else f"a turn of radius {planned.tightest_turn:g} m")
        yield (f"{source}: the planned path has {turn}, tighter than path.plan.turn_radius "
               f"{planned.plan.turn_radius:g} m, where a rounder turn would cut the clearance; "
               "a herd may stray there (see herdphys plan)")
    if world.has_contacts and world.time.substeps != "auto":
        from herdphys.engine.substeps import safe_substeps, substeps

        need = safe_substeps(world)
        if substeps(world) < need.substeps:
            travel = need.speed * world.time.dt / substeps(world)
            what = "thick" if need.against.startswith("fences") else "across"
            yield (f"{source}: time.substeps: {substeps(world)} lets {need.body} at "
                   f"{need.speed:g} m/s travel {travel:.2g} m in a substep, so they can pass "
                   f"through {need.against} ({need.thickness:g} m {what}), which holds them "
                   f"only below {need.safe_travel:.2g} m a substep; use {need.substeps} "
                   "substeps or more (or auto)")
    for text in world.controller.world_warnings(world):
        yield f"{source}: {text}"
    from herdphys.controllers.base import layer_order_warning

    order = layer_order_warning([layer.name for layer in world.controller.collision_aware])
    if order is not None:
        yield f"{source}: {order}"
    m = world.herd.size
    if world.herd.interaction == "exact" and m >= EXACT_WARNING_COWS:
        yield (f"{source}: herd.interaction: exact takes at least "
               f"{EXACT_SECONDS_PER_COW_SQUARED * m * m:.2g} s a step at {m} cows (every pair); "
               "herd.interaction: approximate keeps the herd force within about 0.1 % and is "
               "far faster (docs/scale.md)")
    if world.physics.broadphase == "hash" and not world.has_contacts:
        yield (f"{source}: physics.broadphase: hash has no effect in paper mode "
               "(nothing collides)")


EXACT_WARNING_COWS = 5000
EXACT_SECONDS_PER_COW_SQUARED = 3.5e-9
"""The exact kernel's cost per step over m^2 on a quiet 2-core machine
(tools/benchmarks/bench_scale.py)."""


def _turns_as_asked(tightest: float, turn_radius: float) -> bool:
    from herdphys.planning.smoothing import turns_as_asked  # shapely, only for planned paths

    return turns_as_asked(tightest, turn_radius)
