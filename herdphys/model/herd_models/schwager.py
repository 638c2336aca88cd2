"""The paper's herd model (section II.A), ``herd.model.kind: schwager``, the default.

Each cow feels every other cow and every robot with the pair force
``f_ij = (theta1 - theta2 / r) n_ij`` (:func:`herdphys.model.herd.pair_force`), averaged over
the m cows, plus Gaussian noise of variance ``noise_var`` per axis:
``F_i = (1/m) sum_j f_ij + w_i``, the velocity change of one step (``v' = a v + F``). As a
force that is ``F_i * mass / dt``. The sum runs over every pair (``herd.interaction: exact``,
:func:`herdphys.model.herd.herd_forces`) or groups far cows
(``approximate``, :class:`herdphys.model.farfield.FarFieldForces`); both kernels measure the
closest pair of cows on the way.

Robots the cows take as herd members (``herd.robots_as: member``, the default) are in the sum,
as the paper has them; that path is the paper's, bit for bit. Otherwise the sum runs over the
cows only, and then a follower (a cow to whom the robots are members) gets the robots' pair
forces, ``(1/m) sum_robots f_ij``, and an evader the flight zone's push, ``strength`` (m/s^2)
times its weighted push away from the feared robots (:mod:`herdphys.model.perception`).
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.farfield import HerdKernel, herd_kernel
from herdphys.model.herd import NoiseSource, add_robots_pull, stationary_speed_spread
from herdphys.model.herd_models import HerdContext, HerdModel
from herdphys.model.kernels import njit
from herdphys.model.state import SimState
from herdphys.schema.world import HerdModelSpec, World

FASTEST_COW_SIGMAS = 4.0
"""A cow's plausible top speed on its own: this many times the herd noise's speed spread."""


NO_ROBOTS = np.zeros((0, 2))


@njit(cache=True)
def add_robot_terms(cows: np.ndarray, robots: np.ndarray, evader: np.ndarray, push: np.ndarray,
                    theta1: float, theta2: float, per_dv: float, threat: float,
                    out: np.ndarray) -> None:
    """Add the robots' share to the cows' forces ``out`` (already scaled): the pair forces
    over the m cows for a follower (``per_dv`` turns a velocity change per step into the
    force), ``threat`` times its flight-zone push for an evader."""
    m = cows.shape[0]
    for i in range(m):
        if evader[i]:
            out[i, 0] += threat * push[i, 0]
            out[i, 1] += threat * push[i, 1]
        else:
            ax, ay = add_robots_pull(cows[i, 0], cows[i, 1], robots, theta1, theta2, 0.0, 0.0)
            out[i, 0] += ax / m * per_dv
            out[i, 1] += ay / m * per_dv


class Schwager(HerdModel):
    """The Schwager model with the world's kernel and the run's noise (see the module)."""

    def __init__(self, spec: HerdModelSpec, context: HerdContext) -> None:
        super().__init__(spec, context)
        self.theta1 = spec.theta1
        self.theta2 = spec.theta2
        self.noise = NoiseSource(context.rng, context.cows, spec.noise_var)
        self.kernel: HerdKernel = herd_kernel(context.world.herd)
        self.newtons_per_dv = context.mass / context.dt
        """Turns ``F_i`` (a velocity change per step) into a force."""
        self.applied_per_dv = context.mass * context.substep_scale / context.dt
        """The same, times the engine's substep factor: what pymunk gets."""
        self.perception = context.roles
        self.members = self.perception.members
        """Every cow takes the robots as members: the paper's one kernel call."""
        self.threat_force = self.perception.strength * context.mass
        """A flight zone's push (m/s^2 at full depth) as a force."""

    def forces(self, state: SimState, out: np.ndarray) -> float:
        return self._forces(state, out, self.newtons_per_dv, 1.0)

    def applied_forces(self, state: SimState, out: np.ndarray) -> float:
        """One kernel call: the noise drawn, the force scaled to pymunk's in the same
        multiplication, the closest pair measured (and, unless the robots are members to
        every cow, the robots' share added)."""
        return self._forces(state, out, self.applied_per_dv, self.context.substep_scale)

    def _forces(self, state: SimState, out: np.ndarray, per_dv: float, scale: float) -> float:
        noise = self.noise
        if self.members:
            return self.kernel(state.cows, state.robots, self.theta1, self.theta2,
                               noise.draw(), noise.sigma, per_dv, out)
        closest = self.kernel(state.cows, NO_ROBOTS, self.theta1, self.theta2, noise.draw(),
                              noise.sigma, per_dv, out)
        perception = self.perception
        perception.measure(state.cows, state.robots, state.cow_velocities)
        add_robot_terms(state.cows, state.robots, perception.evader, perception.push,
                        self.theta1, self.theta2, per_dv, self.threat_force * scale, out)
        return closest

    @classmethod
    def walking_speed(cls, world: World) -> float:
        """A lone cow's RMS speed under the model's noise (both axes): 0.42 m/s for the
        paper's parameters."""
        spec = world.herd.model
        return stationary_speed_spread(spec.damping, spec.noise_var) * math.sqrt(2.0)

    @classmethod
    def lone_cow_speed(cls, world: World) -> float:
        """``FASTEST_COW_SIGMAS`` times a lone cow's speed spread (both axes)."""
        spec = world.herd.model
        return (FASTEST_COW_SIGMAS * stationary_speed_spread(spec.damping, spec.noise_var)
                * math.sqrt(2.0))
