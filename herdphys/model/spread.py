"""How far a herd spreads: the expected distance of its farthest cow from the herd centre.

The planner keeps a path this far, plus the bound, from every danger region, so that a herd
whose centre stays within the bound keeps all its cows out. Three things set the spread:

* **Noise against cohesion.** A cow's velocity is an Ornstein-Uhlenbeck process
  (``v' = a v + F + w``, ``w ~ N(0, sigma^2)`` per axis), so on long times it diffuses with
  ``D = sigma^2 / (2 (1 - a)^2)`` per axis, while the herd's attraction, at most ``theta1`` per
  step, pulls it back at ``theta1 / (1 - a)``. Drift against diffusion gives a density that
  falls off as ``exp(-r / lam)`` with ``lam = D (1 - a) / theta1 = sigma^2 / (2 (1 - a)
  theta1)``, 3.84 m with the paper's values, whatever the herd's size: the attraction and the
  repulsion are both averaged over the herd (the ``1/m``), so more cows do not hold tighter.
  The farthest of ``m`` draws from such a tail lies near ``lam ln m``; a cow inside the herd
  feels less than the full pull (the herd's directions partly cancel), so the spread is wider
  than that by a factor :data:`NOISE_FACTOR`, fitted to simulation
  (``tools/studies/herd_radius.py``, table in docs/planning.md).
* **The model's own spacing.** Without noise the herd settles where attraction and repulsion
  balance, about ``theta2 / theta1`` (3.25 m) from the centre at any size (measured 2.7 m at 10
  cows, 3.6 m at 300).
* **Bodies** (contact mode only). Rigid cows cannot pack closer than their size:
  ``m`` discs of radius ``r`` fill a disc of radius ``r sqrt(m / PACKING)``, and a cow's
  body reaches ``r`` beyond its centre.

The estimate is the largest of the three (plus the body radius in contact mode). A herd
without attraction (``theta1 = 0``) does not hold together; its start disc is then the best
guess there is.
"""

from __future__ import annotations

import math

from herdphys.schema.world import World

NOISE_FACTOR = 2.25
"""Measured farthest-cow distance over ``lam ln m``: 2.3 to 2.4 for a walking herd of 10 to 30
cows, 1.9 at 300 (a larger herd is estimated on the safe side)."""

STRAY_FACTOR = 1.5
"""The herd's clearance over its expected radius (see :func:`herd_clearance`)."""

PACKING = 0.75
"""Area fraction of a noiseless herd of rigid cows packed about its centre (measured: 30 cows
reach 4.3 m, 100 reach 8.3 m, 300 reach 14.9 m with 0.75 m cows)."""


def noise_length(world: World) -> float:
    """``lam = sigma^2 / (2 (1 - a) theta1)``: the length over which a cow's density falls by e."""
    model = world.herd.model
    pull = 2.0 * (1.0 - model.damping) * model.theta1
    if pull == 0.0:
        return math.inf          # nothing pulls a cow back, or nothing slows it down
    return model.noise_var / pull


def expected_herd_radius(world: World) -> float:
    """The expected distance (m) of the farthest cow from the herd centre, as the docstring says."""
    herd = world.herd
    model = herd.model
    m = herd.size
    contact = world.has_contacts
    body = herd.radius if contact else 0.0
    lam = noise_length(world)
    if not math.isfinite(lam):
        return _start_spread(world) + body
    spacing = model.theta2 / model.theta1
    noise = NOISE_FACTOR * lam * math.log(m) if m > 1 else 0.0
    packed = herd.radius * math.sqrt(m / PACKING) if contact else 0.0
    return max(spacing, noise, packed) + body


def herd_clearance(world: World) -> float:
    """How far (m) from the herd centre a cow may stray over a run: :data:`STRAY_FACTOR` times
    the expected radius R, the room a herd needs from danger beyond where its centre goes.

    R is the farthest cow of a moment, on average; a run lasts thousands of seconds beside the
    regions, and the farthest cow of a whole passage lies well beyond R: the noise throws
    single cows out 50 to 80 m (30 cows, R = 29.4 m) before the herd's pull brings them back.
    On generated maps no planned path or field with R alone kept every cow out of danger;
    with 1.5 R, 44 m for 30 cows, the centre's margin covers all but the rarest strays
    (docs/maps.md: tools/studies/bench_maps.py, and the seeds it was chosen on)."""
    return STRAY_FACTOR * expected_herd_radius(world)


def _start_spread(world: World) -> float:
    herd = world.herd
    if herd.start is not None:
        return float(herd.start.radius)
    points = herd.positions or []
    cx = sum(p[0] for p in points) / len(points)
    cy = sum(p[1] for p in points) / len(points)
    return max(math.hypot(p[0] - cx, p[1] - cy) for p in points)


def herd_walking_speed(world: World) -> float:
    """How fast (m/s) a herd walks after leaders it has not reached: ``n theta1 / (m (1 - a))``.

    Each of the ``n`` robots pulls every cow with at most ``theta1`` per step, averaged over the
    ``m`` herd members (the model's ``1/m``), and damping ``a`` turns a steady push into the
    speed ``push / (1 - a)``: 0.053 m/s for 5 robots and 30 cows (the calibration measures
    0.0100 n, a few per cent less, the repulsive term's share). It is the speed Method 1's and
    Method 3's leaders settle at, so ``k_L`` over it is their regulated distance from the herd.
    Zero without robots or attraction; infinite without damping.
    """
    model = world.herd.model
    n, m = world.robots.size, world.herd.size
    if n == 0 or model.theta1 == 0.0:
        return 0.0
    if model.damping == 1.0:
        return math.inf
    return n * model.theta1 / (m * (1.0 - model.damping))
