"""How finely the engine steps a world: pymunk steps per ``dt`` and the broad phase.

Physics policy, so the engine's and not the world file's: ``time.substeps: auto`` and
``physics.broadphase: hash`` are resolved here from the validated world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from herdphys.model.herd import stationary_speed_spread
from herdphys.schema.world import MAX_COUNT, World


def substeps(world: World) -> int:
    """pymunk steps per dt, with ``auto`` resolved: 1 in paper mode (exact), in contact mode
    :func:`safe_substeps` (at least ``MIN_CONTACT_SUBSTEPS``)."""
    if world.time.substeps == "auto":
        return safe_substeps(world).substeps if world.has_contacts else 1
    return int(world.time.substeps)


def spatial_hash(world: World) -> tuple[float, int] | None:
    """``(cell size, cells)`` for ``Space.use_spatial_hash``, or None for pymunk's tree.

    pymunk suggests cells the size of a body and about ten cells a body; 1.5 diameters
    measured as well as any (tools/bench_broadphase.py).
    """
    if world.physics.broadphase != "hash":
        return None
    cell = world.physics.hash_cell
    if cell is None:
        cell = 3.0 * max(world.herd.radius, world.robots.radius)
    return cell, 10 * (world.herd.size + world.robots.size)


SAFE_TRAVEL = 0.5
"""The share of the thinnest obstacle a body may cross in one substep: pymunk (Chipmunk) has
no continuous collision detection, so a body that moves further than its own radius plus the
obstacle's half-width in one substep can pass through it (tunnelling)."""
MIN_CONTACT_SUBSTEPS = 8
"""Contact mode's least substeps: 30 packed cows overlapped by up to 1.07 m at one substep,
0.06 m at four and 0.01 m at ten (docs/DESIGN notes)."""
FASTEST_COW_SIGMAS = 4.0
"""A cow's plausible top speed on its own: this many times the herd noise's speed spread."""


@dataclass(frozen=True)
class SubstepNeed:
    """Why contact mode needs the substeps it does: the body that needs most of them."""

    substeps: int
    body: str
    """``robots`` or ``cows``."""
    speed: float
    """Its plausible top speed (m/s)."""
    obstacle: float
    """The thinnest obstacle it can meet: its radius plus the thinnest half-width (m)."""


def safe_substeps(world: World) -> SubstepNeed:
    """The fewest substeps (at least ``MIN_CONTACT_SUBSTEPS``) at which no body travels more
    than ``SAFE_TRAVEL`` of the thinnest obstacle it can meet in one substep.

    Robots move at most their top speed (``robots.drive.max_speed``, a unicycle's
    ``max_speed``) and are as thin as half their narrowest side. A cow moves at
    ``FASTEST_COW_SIGMAS`` times the herd's speed spread on its own, and as fast as a robot when
    one pushes it. The thinnest obstacle is the body's half-width plus the thinnest of half a
    fence, another cow or a robot.
    """
    fence = min((f.thickness / 2.0 for f in world.fences), default=math.inf)
    cow_r, robot_r = world.herd.radius, world.robots.half_width
    robots = world.robots.size
    model = world.herd.model
    robot_speed = world.robots.top_speed if robots else 0.0
    cow_speed = max(FASTEST_COW_SIGMAS * stationary_speed_spread(model.damping, model.noise_var)
                    * math.sqrt(2.0), robot_speed)
    needs = [("cows", cow_speed, cow_r + min(fence, cow_r, robot_r if robots else math.inf))]
    if robots:
        needs.append(("robots", robot_speed,
                      robot_r + min(fence, cow_r, robot_r if robots > 1 else math.inf)))
    best = SubstepNeed(MIN_CONTACT_SUBSTEPS, "cows", cow_speed, needs[0][2])
    for body, speed, obstacle in needs:
        travel = SAFE_TRAVEL * obstacle
        ratio = speed * world.time.dt / travel if travel > 0.0 else math.inf
        # Beyond a count no world may give (extreme numbers), the need is that count.
        k = math.ceil(ratio - 1e-9) if ratio < MAX_COUNT else MAX_COUNT
        if k > best.substeps:
            best = SubstepNeed(k, body, speed, obstacle)
    return best
