"""The Schwager herd model as array code (section II.A of the paper). No pymunk here.

Each cow i feels every other cow and every robot j with the pair force

    f_ij = (theta1 - theta2 / |p_j - p_i|) * (p_j - p_i) / |p_j - p_i|

attractive beyond ``theta2 / theta1`` (3.25 m with the paper's values) and repulsive inside it.
The sum is divided by m, the number of cows, and Gaussian noise with variance ``noise_var`` per
axis is added: ``F_i = (1/m) sum_j f_ij + w_i``. ``F_i`` is the velocity change of one step
(``v' = a v + F``), which :mod:`herdphys.engine.physics` turns into a pymunk force.

The pair force is written once, in :func:`pair_force` (its magnitude in
:func:`pair_magnitude`); every kernel that needs it calls it: the all-pairs kernel here, the
far field's near pairs (:mod:`herdphys.model.farfield`) and the paper's follower robots
(:mod:`herdphys.model.robots`). It is the paper's formula, term by term, so that an
independent transcription of the formula gives the same bits (the exactness test relies on
it). The all-pairs kernel uses Newton's third law to visit each cow pair once; cow k still
receives its terms in the order j = 0, 1, ..., so the sums are the same as the plain double
loop.

The Schwager model that applies these kernels in a run is
:class:`herdphys.model.herd_models.schwager.Schwager`.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit


@njit(cache=True)
def pair_magnitude(distance: float, theta1: float, theta2: float) -> float:
    """The signed magnitude ``theta1 - theta2 / r`` of the pair force (positive attracts)."""
    return theta1 - theta2 / distance


@njit(cache=True)
def pair_force(dx: float, dy: float, d2: float, theta1: float, theta2: float
               ) -> tuple[float, float]:
    """f_ij, the force agent j exerts on agent i, for ``(dx, dy) = p_j - p_i`` and
    ``d2 = dx * dx + dy * dy > 0`` (the callers skip coincident agents, whose direction is
    undefined)."""
    dist = math.sqrt(d2)
    mag = pair_magnitude(dist, theta1, theta2)
    return mag * (dx / dist), mag * (dy / dist)


@njit(cache=True)
def add_robots_pull(x: float, y: float, robots: np.ndarray, theta1: float, theta2: float,
                    fx: float, fy: float) -> tuple[float, float]:
    """``(fx, fy)`` plus the pair force of every robot on a cow at ``(x, y)``: robots are herd
    members to the cows. (Not yet divided by m.)"""
    for j in range(robots.shape[0]):
        dx = robots[j, 0] - x
        dy = robots[j, 1] - y
        d2 = dx * dx + dy * dy
        if d2 == 0.0:
            continue
        px, py = pair_force(dx, dy, d2, theta1, theta2)
        fx += px
        fy += py
    return fx, fy


@njit(cache=True)
def herd_forces(cows: np.ndarray, robots: np.ndarray, theta1: float, theta2: float,
                noise: np.ndarray, sigma: float, scale: float, out: np.ndarray) -> float:
    """Write every cow's ``F_i * scale`` into ``out`` (m, 2), with the herd force

        F_i = (1/m) sum_j f_ij + sigma * noise_i

    over the other cows and the robots; ``noise`` holds standard normals (m, 2) and ``scale``
    turns F (a velocity change per step) into the pymunk force to apply (``mass / dt`` and the
    substep correction). With ``sigma = 0`` and ``scale = 1``, ``out`` is the bare interaction.

    Returns the smallest distance between two cows (``inf`` for a single cow), which the metrics
    need and which costs nothing extra here. Coincident agents exert no force on each other
    (their direction is undefined).
    """
    m = cows.shape[0]
    for i in range(m):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
    best = np.inf
    for i in range(m):
        xi = cows[i, 0]
        yi = cows[i, 1]
        for j in range(i + 1, m):
            dx = cows[j, 0] - xi
            dy = cows[j, 1] - yi
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
            if d2 == 0.0:
                continue
            fx, fy = pair_force(dx, dy, d2, theta1, theta2)
            out[i, 0] += fx
            out[i, 1] += fy
            out[j, 0] -= fx
            out[j, 1] -= fy
    for i in range(m):
        xi = cows[i, 0]
        yi = cows[i, 1]
        ax, ay = add_robots_pull(xi, yi, robots, theta1, theta2, out[i, 0], out[i, 1])
        out[i, 0] = (ax / m + sigma * noise[i, 0]) * scale
        out[i, 1] = (ay / m + sigma * noise[i, 1]) * scale
    return math.sqrt(best)


def pair_force_magnitude(distance: np.ndarray, theta1: float, theta2: float) -> np.ndarray:
    """Signed magnitude ``theta1 - theta2 / r`` (positive attracts) at each distance: the
    paper's Fig. 1."""
    r = np.asarray(distance, dtype=float)
    return np.fromiter((pair_magnitude(float(x), theta1, theta2) for x in r.flat), float,
                       r.size).reshape(r.shape)


def equilibrium_distance(theta1: float, theta2: float) -> float:
    """The distance at which two agents neither attract nor repel: theta2 / theta1."""
    return theta2 / theta1


def stationary_speed_spread(damping: float, noise_var: float) -> float:
    """Per-axis standard deviation of an isolated cow's velocity: sqrt(var / (1 - a^2))."""
    return math.sqrt(noise_var / (1.0 - damping * damping))


class NoiseSource:
    """The herd's Gaussian noise, drawn from the run's one generator in blocks of steps.

    Drawing ``block`` steps at once gives the same numbers, in the same order, as drawing
    ``(m, 2)`` standard normals every step, but costs a fraction per step. A large herd draws
    fewer steps at once, so that the block stays within ``max_bytes`` (4 KB a cow at 256 steps
    would be 400 MB at 100 000 cows); the numbers are the same.
    """

    BLOCK_BYTES = 4 << 20

    def __init__(self, rng: np.random.Generator, cows: int, noise_var: float,
                 block: int = 256, max_bytes: int = BLOCK_BYTES) -> None:
        self._rng = rng
        self._sigma = math.sqrt(noise_var)
        block = min(block, max_bytes // (16 * max(1, cows)))
        self._shape = (max(1, block), cows, 2)
        self._block = np.empty(self._shape)
        self._next = self._shape[0]

    def draw(self) -> np.ndarray:
        """Standard normals for one step, (m, 2); scale by :attr:`sigma`."""
        if self._next == self._shape[0]:
            self._rng.standard_normal(out=self._block)
            self._next = 0
        row = self._block[self._next]
        self._next += 1
        return row

    @property
    def sigma(self) -> float:
        return self._sigma
