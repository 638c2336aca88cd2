"""How finely the engine steps a world: pymunk steps per ``dt``.

Physics policy, so the engine's and not the world file's: ``time.substeps: auto`` is resolved
here from the validated world, with what the robots' dynamics and the herd model say about
how fast their bodies move. The broad phase (``physics.broadphase: hash``) is resolved where
the space is built, :func:`herdphys.engine.physics.spatial_hash` (also importable from here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from herdphys.engine.dynamics import dynamics_class
from herdphys.engine.physics import spatial_hash
from herdphys.model.herd_models import herd_model_class
from herdphys.model.herd_models.schwager import FASTEST_COW_SIGMAS
from herdphys.schema.world import MAX_COUNT, World

__all__ = ["FASTEST_COW_SIGMAS", "MIN_CONTACT_SUBSTEPS", "SAFE_TRAVEL", "SubstepNeed",
           "safe_substeps", "spatial_hash", "substeps"]


def substeps(world: World) -> int:
    """pymunk steps per dt, with ``auto`` resolved: 1 in paper mode (exact), in contact mode
    :func:`safe_substeps` (at least ``MIN_CONTACT_SUBSTEPS``)."""
    if world.time.substeps == "auto":
        return safe_substeps(world).substeps if world.has_contacts else 1
    return int(world.time.substeps)


SAFE_TRAVEL = 0.5
"""The share of the thinnest obstacle a body may cross in one substep: pymunk (Chipmunk) has
no continuous collision detection, so a body that moves further than its own radius plus the
obstacle's half-width in one substep can pass through it (tunnelling)."""
MIN_CONTACT_SUBSTEPS = 8
"""Contact mode's least substeps: 30 packed cows overlapped by up to 1.07 m at one substep,
0.06 m at four and 0.01 m at ten (docs/DESIGN notes)."""


@dataclass(frozen=True)
class SubstepNeed:
    """Why contact mode needs the substeps it does: the body that needs most of them, and the
    obstacle it could pass through with fewer."""

    substeps: int
    body: str
    """``robots`` or ``cows``."""
    speed: float
    """Its plausible top speed (m/s)."""
    obstacle: float
    """The thinnest obstacle it can meet: its radius plus the thinnest half-width (m)."""
    against: str = ""
    """That obstacle, for people: ``fences[2]``, ``a cow``, ``another robot``."""
    thickness: float = 0.0
    """Its thickness (a fence's) or width (a cow's or robot's) (m)."""

    @property
    def safe_travel(self) -> float:
        """How far the body may move in a substep and still meet the obstacle (m)."""
        return SAFE_TRAVEL * self.obstacle


def _thinnest(world: World, cow_r: float, robot_r: float, robots: int
              ) -> tuple[tuple[str, float], tuple[str, float]]:
    """The thinnest obstacle a cow and a robot can meet: (what, its full thickness) each."""
    fences = [(f"fences[{i}]", float(f.thickness)) for i, f in enumerate(world.fences)]
    fences += [("the map's edge fence", float(f.thickness))
               for f in world.all_fences[len(world.fences):]]
    for_cows = [*fences, ("another cow", 2 * cow_r)]
    for_robots = [*fences, ("a cow", 2 * cow_r)]
    if robots:
        for_cows.append(("a robot", 2 * robot_r))
    if robots > 1:
        for_robots.append(("another robot", 2 * robot_r))
    return (min(for_cows, key=lambda o: o[1]), min(for_robots, key=lambda o: o[1]))


def safe_substeps(world: World) -> SubstepNeed:
    """The fewest substeps (at least ``MIN_CONTACT_SUBSTEPS``) at which no body travels more
    than ``SAFE_TRAVEL`` of the thinnest obstacle it can meet in one substep.

    Robots move at most their dynamics' top speed (``robots.drive.max_speed``, a unicycle's
    ``max_speed``) and are as thin as half their narrowest side. A cow moves as fast as its
    herd model says it plausibly does on its own (Schwager's: ``FASTEST_COW_SIGMAS`` times the
    herd's speed spread), and as fast as a robot when one pushes it. The thinnest obstacle is
    the body's half-width plus the thinnest of half a fence, another cow or a robot.
    """
    dynamics = dynamics_class(world.robots.dynamics)
    cow_r, robot_r = world.herd.radius, dynamics.half_width(world.robots)
    robots = world.robots.size
    model = world.herd.model
    robot_speed = dynamics.top_speed(world.robots) if robots else 0.0
    cow_speed = max(herd_model_class(model).lone_cow_speed(world), robot_speed)
    cow_meets, robot_meets = _thinnest(world, cow_r, robot_r, robots)
    needs = [("cows", cow_speed, cow_r + cow_meets[1] / 2.0, cow_meets)]
    if robots:
        needs.append(("robots", robot_speed, robot_r + robot_meets[1] / 2.0, robot_meets))
    best = SubstepNeed(MIN_CONTACT_SUBSTEPS, "cows", cow_speed, needs[0][2], *cow_meets)
    for body, speed, obstacle, (against, thickness) in needs:
        travel = SAFE_TRAVEL * obstacle
        ratio = speed * world.time.dt / travel if travel > 0.0 else math.inf
        # Beyond a count no world may give (extreme numbers), the need is that count.
        k = math.ceil(ratio - 1e-9) if ratio < MAX_COUNT else MAX_COUNT
        if k > best.substeps:
            best = SubstepNeed(k, body, speed, obstacle, against, thickness)
    return best
