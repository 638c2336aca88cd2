"""What a controller sees each step: the bodies' state and what the physics sensed.

A :class:`SimState` is updated in place by the simulation after every step (its arrays are
views into the simulation's own tables: read them, copy what you keep, never write them). On
top of positions and velocities it carries what the last step sensed:

* ``commands``: each robot's commanded velocity of the last step (after every layer), and
  ``robot_velocities`` what it achieved; ``blocked`` says which robots got less than
  ``metrics.blocked_ratio`` of the velocity their drive would have given them without contacts,
  and ``blocked_seconds`` for how long in a row;
* ``robot_headings``: each robot's heading (rad, counter-clockwise from the x axis, not
  wrapped: it changes continuously); NaN for holonomic robots, which have none;
  ``speed_limited`` and ``turn_limited`` say which robots' drives were held at their top
  speed (or turn rate) in the last step (:mod:`herdphys.model.unicycle`);
* ``contacts``: every touching pair of bodies at the end of the last step (:class:`Contacts`),
  and ``cows_on_fences``, how many cows touch a fence then;
* ``robot_fence``: each robot's nearest fence surface
  (:class:`~herdphys.model.mapgeometry.FenceProximity`);
* ``geometry``: the map's built geometry (:class:`~herdphys.model.mapgeometry.MapGeometry`).

In paper mode nothing collides: ``contacts`` is empty, no robot is ever blocked, and the rest
works as in contact mode.
"""

from __future__ import annotations

import numpy as np

from herdphys.model.mapgeometry import FenceProximity, MapGeometry

COW = 1
ROBOT = 2
FENCE = 3
KIND_NAMES = {COW: "cow", ROBOT: "robot", FENCE: "fence"}
# Rows of SimState.robot_flags.
BLOCKED, SPEED_LIMITED, TURN_LIMITED = 0, 1, 2
FLAGS = 3


class Contacts:
    """Touching pairs of bodies at the end of the last step, as arrays of one row per pair.

    Each pair is ordered by kind, cow < robot < fence (and by index within a kind), so that
    robot-cow contacts are the rows with ``kind_a == COW`` and ``kind_b == ROBOT``; the rows
    are sorted by (``kind_a``, ``a``, ``kind_b``, ``b``), an order that does not depend on the
    process (sum over them in it and the sum is the same everywhere):

    * ``a``, ``b``: the bodies' indices within their kind (cow i, robot j, fence k of
      ``world.fences``);
    * ``kind_a``, ``kind_b``: ``COW``, ``ROBOT`` or ``FENCE``;
    * ``normal`` (k, 2): the unit contact normal, pointing from a to b;
    * ``impulse`` (k, 2): the impulse b received from a in the step's last substep (N s);
      a receives its negative;
    * ``new`` (k,): the pair was not touching at the end of the step before.

    The arrays are views valid until the next step.
    """

    def __init__(self, capacity: int = 64) -> None:
        self.count = 0
        self._allocate(capacity)

    def _allocate(self, capacity: int) -> None:
        self.capacity = capacity
        self._ints = np.zeros((capacity, 5), dtype=np.int64)
        self._floats = np.zeros((capacity, 4))

    def __len__(self) -> int:
        return self.count

    @property
    def a(self) -> np.ndarray:
        return self._ints[: self.count, 0]

    @property
    def b(self) -> np.ndarray:
        return self._ints[: self.count, 1]

    @property
    def kind_a(self) -> np.ndarray:
        return self._ints[: self.count, 2]

    @property
    def kind_b(self) -> np.ndarray:
        return self._ints[: self.count, 3]

    @property
    def new(self) -> np.ndarray:
        return self._ints[: self.count, 4].astype(bool)

    @property
    def normal(self) -> np.ndarray:
        return self._floats[: self.count, 0:2]

    @property
    def impulse(self) -> np.ndarray:
        return self._floats[: self.count, 2:4]

    def between(self, kind_a: int, kind_b: int) -> np.ndarray:
        """Which rows are contacts of ``kind_a`` with ``kind_b`` (in either order)."""
        lo, hi = min(kind_a, kind_b), max(kind_a, kind_b)
        return (self.kind_a == lo) & (self.kind_b == hi)


class SimState:
    """The state every step starts from (see the module's docs). Arrays are views: read them."""

    def __init__(self, cows: int, robots: int, geometry: MapGeometry) -> None:
        self.m = cows
        self.n = robots
        self.kinematics = np.zeros((2, cows + robots, 2))
        """Positions and velocities in one array (for kernels that take both)."""
        self.positions = self.kinematics[0]
        self.velocities = self.kinematics[1]
        self.cows = self.positions[:cows]
        self.cow_velocities = self.velocities[:cows]
        self.robots = self.positions[cows:]
        self.robot_velocities = self.velocities[cows:]
        self.herd_center = np.zeros(2)
        self.step = 0
        self.t = 0.0
        self.geometry = geometry
        self.commands = np.zeros((robots, 2))
        self.robot_flags = np.zeros((FLAGS, robots), dtype=bool)
        """``blocked``, ``speed_limited`` and ``turn_limited`` in one array (one argument
        for the compiled metrics)."""
        self.blocked = self.robot_flags[BLOCKED]
        self.speed_limited = self.robot_flags[SPEED_LIMITED]
        self.turn_limited = self.robot_flags[TURN_LIMITED]
        self.robot_headings = np.full(robots, np.nan)
        self.blocked_seconds = np.zeros(robots)
        self.contacts = Contacts()
        self.cows_on_fences = 0
        self.robot_fence = FenceProximity.empty(robots)
