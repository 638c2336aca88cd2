"""Contacts in bulk: every touching pair of bodies from one ``pymunk.batch`` call, no callbacks.

After ``Space.step`` the :class:`ContactSensor` reads every arbiter of the space in one call
(``pymunk.batch.get_space_arbiters``: the two bodies, the contact count, normal and impulse)
and one compiled call maps the bodies to (kind, index), orders each pair by kind (see
:class:`~herdphys.state.Contacts`) and counts the events below.

When contacts are read:

* at the end of every step: the pairs touching then are what a controller sees (``new``: not
  touching at the end of the step before), and what the cow-fence contact time is measured
  from;
* also after every substep of a step that starts with a robot within reach of a cow or a
  fence (see :func:`robots_in_reach`): so a robot contact that begins and ends within one step
  is still seen, its closing speed is measured just before it began, and its impulse is summed
  over every substep. A step that starts with no robot in reach cannot begin a robot contact,
  so one read at its end is then exact for robots too.

Events of a step (:mod:`herdphys.metrics` sums them over the run):

* a robot-cow contact *begins* when the pair touches at a read and did not at the read before;
  it is a *strike* when robot and cow were closing faster than ``strike_speed`` along the line
  of their centres at the read before (just before they touched);
* the robot-cow impulses (N s, magnitude) of every read are summed, and their largest kept;
* a robot-fence contact begins as a robot-cow one does;
* ``cows_on_fences``: how many cows touch a fence at the end of the step.

pymunk keeps arbiters that stopped touching for a few more steps (cached, without contact
points): only pairs with contact points count as touching.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as batch

from herdphys.kernels import njit
from herdphys.state import COW, FENCE, ROBOT, Contacts

_FIELDS = (batch.ArbiterFields.BODY_A_ID | batch.ArbiterFields.BODY_B_ID
           | batch.ArbiterFields.CONTACT_COUNT | batch.ArbiterFields.NORMAL
           | batch.ArbiterFields.TOTAL_IMPULSE)
_INDEX_BITS = 24   # a body's code is kind << 24 | index: up to 16.7 million of one kind
_CODE_BITS = 27    # a pair's key is code_a << 27 | code_b

# Slots of ContactSensor.events (ints) and .impulses (floats).
BEGUN_ROBOT_COW = 0
STRIKES = 1
BEGUN_ROBOT_FENCE = 2
COWS_ON_FENCES = 3
IMPULSE_SUM = 0
IMPULSE_MAX = 1


@njit(cache=True)
def _known(sorted_keys: np.ndarray, count: int, key: int) -> bool:
    if count == 0:
        return False
    i = np.searchsorted(sorted_keys[:count], key)
    return bool(i < count and sorted_keys[i] == key)


@njit(cache=True)
def read_pairs(raw_ints: np.ndarray, raw_floats: np.ndarray, cols: np.ndarray,
               ids: np.ndarray, codes: np.ndarray, end_of_step: bool,
               out_ints: np.ndarray, out_floats: np.ndarray, scratch: np.ndarray,
               end_keys: np.ndarray, end_count: int, robot_keys: np.ndarray, robot_count: int,
               positions: np.ndarray, velocities: np.ndarray, m: int, strike_speed: float,
               t: float, stamp: int, cow_stamp: np.ndarray, events: np.ndarray,
               impulses: np.ndarray, last_strike: np.ndarray, counts: np.ndarray) -> bool:
    """One read: see the module's docs. ``cols`` are the layout's columns (body A, body B,
    contact count, normal, impulse). ``end_keys[:end_count]`` and ``robot_keys[:robot_count]``
    (sorted) are the pairs of the last step's end and of the last read; both are replaced by
    this read's (``counts`` gets their new lengths). ``positions`` and ``velocities`` are the
    bodies (cows, then robots) at the read before. At the end of a step every pair goes to
    ``out_*``; at a substep only robot pairs are looked at.

    Returns False, doing nothing, when the buffers (all of one capacity) are too small;
    ``counts[0]`` then says how many pairs there are.
    """
    col_a, col_b, col_count, col_normal, col_impulse = cols[0], cols[1], cols[2], cols[3], \
        cols[4]
    capacity = out_ints.shape[0]
    n_ids = ids.shape[0]
    needed = 0
    for r in range(raw_ints.shape[0]):
        if raw_ints[r, col_count] > 0:
            needed += 1
    if needed > capacity:
        counts[0] = needed
        return False

    n_all = 0
    n_robot = 0
    mask = (1 << _INDEX_BITS) - 1
    for r in range(raw_ints.shape[0]):
        if raw_ints[r, col_count] <= 0:
            continue
        ia = np.searchsorted(ids, raw_ints[r, col_a])
        ib = np.searchsorted(ids, raw_ints[r, col_b])
        if ia >= n_ids or ids[ia] != raw_ints[r, col_a] or ib >= n_ids \
                or ids[ib] != raw_ints[r, col_b]:
            continue
        ca = codes[ia]
        cb = codes[ib]
        ka = ca >> _INDEX_BITS
        kb = cb >> _INDEX_BITS
        has_robot = ka == ROBOT or kb == ROBOT
        if not end_of_step and not has_robot:
            continue
        # pymunk: the normal points from body A to body B; TOTAL_IMPULSE is what A received.
        nx = raw_floats[r, col_normal]
        ny = raw_floats[r, col_normal + 1]
        jx = -raw_floats[r, col_impulse]
        jy = -raw_floats[r, col_impulse + 1]
        if cb < ca:
            ca, cb = cb, ca
            ka, kb = kb, ka
            nx, ny, jx, jy = -nx, -ny, -jx, -jy
        a = ca & mask
        b = cb & mask
        key = (ca << _CODE_BITS) | cb

        if has_robot:
            begun = not _known(robot_keys, robot_count, key)
            scratch[n_robot] = key
            n_robot += 1
            if ka == COW and kb == ROBOT:
                j = math.sqrt(jx * jx + jy * jy)
                impulses[0] += j
                if j > impulses[1]:
                    impulses[1] = j
                if begun:
                    events[0] += 1
                    robot = m + b
                    dx = positions[a, 0] - positions[robot, 0]
                    dy = positions[a, 1] - positions[robot, 1]
                    dist = math.sqrt(dx * dx + dy * dy)
                    if dist > 0.0:
                        closing = ((velocities[robot, 0] - velocities[a, 0]) * dx
                                   + (velocities[robot, 1] - velocities[a, 1]) * dy) / dist
                        if closing > strike_speed:
                            events[1] += 1
                            last_strike[a] = t
            elif ka == ROBOT and kb == FENCE and begun:
                events[2] += 1

        if end_of_step:
            out_ints[n_all, 0] = a
            out_ints[n_all, 1] = b
            out_ints[n_all, 2] = ka
            out_ints[n_all, 3] = kb
            out_ints[n_all, 4] = 0 if _known(end_keys, end_count, key) else 1
            out_floats[n_all, 0] = nx
            out_floats[n_all, 1] = ny
            out_floats[n_all, 2] = jx
            out_floats[n_all, 3] = jy
            if ka == COW and kb == FENCE and cow_stamp[a] != stamp:
                cow_stamp[a] = stamp
                events[3] += 1
            n_all += 1

    robot_keys[:n_robot] = np.sort(scratch[:n_robot])
    counts[1] = n_robot
    if end_of_step:
        for i in range(n_all):
            scratch[i] = (((out_ints[i, 2] << _INDEX_BITS) | out_ints[i, 0]) << _CODE_BITS) \
                | ((out_ints[i, 3] << _INDEX_BITS) | out_ints[i, 1])
        end_keys[:n_all] = np.sort(scratch[:n_all])
        counts[0] = n_all
    return True


class ContactSensor:
    """Reads a space's contacts in bulk and tallies each step's events (module docs)."""

    def __init__(self, space: pymunk.Space, cows: list[pymunk.Body],
                 robots: list[pymunk.Body], fences: list[pymunk.Body], strike_speed: float
                 ) -> None:
        self.space = space
        self.m = len(cows)
        self.strike_speed = float(strike_speed)
        pairs = [(b.id, (COW << _INDEX_BITS) | i) for i, b in enumerate(cows)]
        pairs += [(b.id, (ROBOT << _INDEX_BITS) | i) for i, b in enumerate(robots)]
        pairs += [(b.id, (FENCE << _INDEX_BITS) | i) for i, b in enumerate(fences)]
        pairs.sort()
        self.ids = np.array([p[0] for p in pairs], dtype=np.int64)
        self.codes = np.array([p[1] for p in pairs], dtype=np.int64)
        layout = batch.get_arbiter_layout(_FIELDS)
        self._int_stride = layout.int_stride
        self._float_stride = layout.float_stride
        self._cols = np.array([layout[batch.ArbiterFields.BODY_A_ID][0],
                               layout[batch.ArbiterFields.BODY_B_ID][0],
                               layout[batch.ArbiterFields.CONTACT_COUNT][0],
                               layout[batch.ArbiterFields.NORMAL][0],
                               layout[batch.ArbiterFields.TOTAL_IMPULSE][0]], dtype=np.int64)
        self._buffer = batch.Buffer()
        self.contacts = Contacts()
        self._allocate(self.contacts.capacity)
        self._end_count = 0
        self._robot_count = 0
        self._counts = np.zeros(2, dtype=np.int64)
        self._stamp = 0
        self._cow_stamp = np.zeros(self.m, dtype=np.int64)
        self.events = np.zeros(4, dtype=np.int64)
        """This step's events: robot-cow contacts begun, strikes, robot-fence contacts begun,
        cows touching a fence at its end (slots ``BEGUN_ROBOT_COW`` ...)."""
        self.impulses = np.zeros(2)
        """This step's robot-cow impulses (N s): their sum and their largest."""
        self.last_strike = np.full(self.m, np.nan)
        """Time (s) of each cow's latest strike (NaN: never struck)."""

    def _allocate(self, capacity: int) -> None:
        old_end = getattr(self, "_end_keys", np.zeros(0, dtype=np.int64))
        old_robot = getattr(self, "_robot_keys", np.zeros(0, dtype=np.int64))
        self.contacts._allocate(capacity)
        self._scratch = np.zeros(capacity, dtype=np.int64)
        self._end_keys = np.zeros(capacity, dtype=np.int64)
        self._end_keys[: len(old_end)] = old_end
        self._robot_keys = np.zeros(capacity, dtype=np.int64)
        self._robot_keys[: len(old_robot)] = old_robot

    def begin_step(self) -> None:
        """Zero the event tally before a step."""
        self.events[:] = 0
        self.impulses[:] = 0.0
        self._stamp += 1

    def read(self, positions: np.ndarray, velocities: np.ndarray, t: float,
             end_of_step: bool) -> None:
        """Read the space's contacts now; ``positions`` and ``velocities`` are the bodies at
        the read before (for closing speeds)."""
        buf = self._buffer
        buf.clear()
        batch.get_space_arbiters(self.space, _FIELDS, buf)
        ints = np.frombuffer(buf.int_buf(), dtype=np.int64).reshape(-1, self._int_stride)
        floats = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(
            -1, self._float_stride)
        while not self._read_pairs(ints, floats, positions, velocities, t, end_of_step):
            self._allocate(max(int(self._counts[0]), 2 * self.contacts.capacity))

    def _read_pairs(self, ints: np.ndarray, floats: np.ndarray, positions: np.ndarray,
                    velocities: np.ndarray, t: float, end_of_step: bool) -> bool:
        contacts = self.contacts
        done = read_pairs(ints, floats, self._cols, self.ids, self.codes, end_of_step,
                          contacts._ints, contacts._floats, self._scratch, self._end_keys,
                          self._end_count, self._robot_keys, self._robot_count, positions,
                          velocities, self.m, self.strike_speed, t, self._stamp,
                          self._cow_stamp, self.events, self.impulses, self.last_strike,
                          self._counts)
        if done:
            self._robot_count = int(self._counts[1])
            if end_of_step:
                self._end_count = int(self._counts[0])
                contacts.count = self._end_count
        return bool(done)
