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


# Slots of read_pairs' integer parameters and tally.
I_END_OF_STEP, I_END_COUNT, I_ROBOT_COUNT, I_M, I_STAMP = 0, 1, 2, 3, 4
I_COLS = 5          # five layout columns: body A, body B, contact count, normal, impulse
N_IPARAMS = 10
T_EVENTS = 0        # tally[0:4]: the step's events; tally[4]: pairs now; tally[5]: robot pairs
T_PAIRS, T_ROBOT_PAIRS = 4, 5


@njit(cache=True)
def read_pairs(raw_ints: np.ndarray, raw_floats: np.ndarray, bodies: np.ndarray,
               iparams: np.ndarray, fparams: np.ndarray, out_ints: np.ndarray,
               out_floats: np.ndarray, keys: np.ndarray, before: np.ndarray,
               cow_stamp: np.ndarray, impulses: np.ndarray, last_strike: np.ndarray,
               tally: np.ndarray) -> bool:
    """One read: see the module's docs.

    ``bodies`` (N, 2) holds the body ids, sorted, and their codes (kind << 24 | index);
    ``iparams`` the ``I_*`` slots, ``fparams`` [strike speed, time]; ``keys`` (3, capacity) the
    sorted pairs of the last step's end, those of the last read with a robot, and scratch;
    ``before`` (2, m + n, 2) the bodies' positions and velocities at the read before. At the
    end of a step every pair goes to ``out_*``; at a substep only robot pairs are looked at.
    ``tally`` gets the events (added) and this read's pair counts.

    Returns False, doing nothing, when the buffers (all of one capacity) are too small;
    ``tally[T_PAIRS]`` then says how many pairs there are.
    """
    end_of_step = iparams[I_END_OF_STEP] != 0
    end_count = iparams[I_END_COUNT]
    robot_count = iparams[I_ROBOT_COUNT]
    m = iparams[I_M]
    stamp = iparams[I_STAMP]
    col_a = iparams[I_COLS]
    col_b = iparams[I_COLS + 1]
    col_count = iparams[I_COLS + 2]
    col_normal = iparams[I_COLS + 3]
    col_impulse = iparams[I_COLS + 4]
    strike_speed = fparams[0]
    t = fparams[1]
    capacity = out_ints.shape[0]
    ids = bodies[:, 0]
    n_ids = ids.shape[0]
    needed = 0
    for r in range(raw_ints.shape[0]):
        if raw_ints[r, col_count] > 0:
            needed += 1
    if needed > capacity:
        tally[T_PAIRS] = needed
        return False

    end_keys = keys[0]
    robot_keys = keys[1]
    scratch = keys[2]
    positions = before[0]
    velocities = before[1]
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
        ca = bodies[ia, 1]
        cb = bodies[ib, 1]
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
                    tally[T_EVENTS + BEGUN_ROBOT_COW] += 1
                    robot = m + b
                    dx = positions[a, 0] - positions[robot, 0]
                    dy = positions[a, 1] - positions[robot, 1]
                    dist = math.sqrt(dx * dx + dy * dy)
                    if dist > 0.0:
                        closing = ((velocities[robot, 0] - velocities[a, 0]) * dx
                                   + (velocities[robot, 1] - velocities[a, 1]) * dy) / dist
                        if closing > strike_speed:
                            tally[T_EVENTS + STRIKES] += 1
                            last_strike[a] = t
            elif ka == ROBOT and kb == FENCE and begun:
                tally[T_EVENTS + BEGUN_ROBOT_FENCE] += 1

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
                tally[T_EVENTS + COWS_ON_FENCES] += 1
            n_all += 1

    robot_keys[:n_robot] = np.sort(scratch[:n_robot])
    tally[T_ROBOT_PAIRS] = n_robot
    if end_of_step:
        for i in range(n_all):
            scratch[i] = (((out_ints[i, 2] << _INDEX_BITS) | out_ints[i, 0]) << _CODE_BITS) \
                | ((out_ints[i, 3] << _INDEX_BITS) | out_ints[i, 1])
        end_keys[:n_all] = np.sort(scratch[:n_all])
        tally[T_PAIRS] = n_all
    return True


class ContactSensor:
    """Reads a space's contacts in bulk and tallies each step's events (module docs)."""

    def __init__(self, space: pymunk.Space, cows: list[pymunk.Body],
                 robots: list[pymunk.Body], fences: list[pymunk.Body], strike_speed: float
                 ) -> None:
        self.space = space
        self.m = len(cows)
        pairs = [(b.id, (COW << _INDEX_BITS) | i) for i, b in enumerate(cows)]
        pairs += [(b.id, (ROBOT << _INDEX_BITS) | i) for i, b in enumerate(robots)]
        pairs += [(b.id, (FENCE << _INDEX_BITS) | i) for i, b in enumerate(fences)]
        pairs.sort()
        self._bodies = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        layout = batch.get_arbiter_layout(_FIELDS)
        self._int_stride = layout.int_stride
        self._float_stride = layout.float_stride
        self._iparams = np.zeros(N_IPARAMS, dtype=np.int64)
        self._iparams[I_M] = self.m
        self._iparams[I_COLS:I_COLS + 5] = [
            layout[batch.ArbiterFields.BODY_A_ID][0], layout[batch.ArbiterFields.BODY_B_ID][0],
            layout[batch.ArbiterFields.CONTACT_COUNT][0], layout[batch.ArbiterFields.NORMAL][0],
            layout[batch.ArbiterFields.TOTAL_IMPULSE][0]]
        self._fparams = np.array([float(strike_speed), 0.0])
        self._buffer = batch.Buffer()
        self.contacts = Contacts()
        self._keys = np.zeros((3, self.contacts.capacity), dtype=np.int64)
        self._cow_stamp = np.zeros(self.m, dtype=np.int64)
        self._tally = np.zeros(6, dtype=np.int64)
        self.events = self._tally[T_EVENTS:T_EVENTS + 4]
        """This step's events: robot-cow contacts begun, strikes, robot-fence contacts begun,
        cows touching a fence at its end (slots ``BEGUN_ROBOT_COW`` ...)."""
        self.impulses = np.zeros(2)
        """This step's robot-cow impulses (N s): their sum and their largest."""
        self.last_strike = np.full(self.m, np.nan)
        """Time (s) of each cow's latest strike (NaN: never struck)."""

    def begin_step(self) -> None:
        """Zero the event tally before a step."""
        self.events[:] = 0
        self.impulses[:] = 0.0
        self._iparams[I_STAMP] += 1

    def read(self, before: np.ndarray, t: float, end_of_step: bool) -> None:
        """Read the space's contacts now; ``before`` (2, m + n, 2) holds the bodies' positions
        and velocities at the read before (for closing speeds)."""
        buf = self._buffer
        buf.clear()
        batch.get_space_arbiters(self.space, _FIELDS, buf)
        ints = np.frombuffer(buf.int_buf(), dtype=np.int64).reshape(-1, self._int_stride)
        floats = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(
            -1, self._float_stride)
        iparams = self._iparams
        iparams[I_END_OF_STEP] = end_of_step
        self._fparams[1] = t
        contacts, tally = self.contacts, self._tally
        while not read_pairs(ints, floats, self._bodies, iparams, self._fparams,
                             contacts._ints, contacts._floats, self._keys, before,
                             self._cow_stamp, self.impulses, self.last_strike, tally):
            self._grow(int(tally[T_PAIRS]))
        iparams[I_ROBOT_COUNT] = tally[T_ROBOT_PAIRS]
        if end_of_step:
            iparams[I_END_COUNT] = tally[T_PAIRS]
            contacts.count = int(tally[T_PAIRS])

    def _grow(self, needed: int) -> None:
        capacity = max(needed, 2 * self.contacts.capacity)
        keys = np.zeros((3, capacity), dtype=np.int64)
        keys[:, : self._keys.shape[1]] = self._keys
        self._keys = keys
        self.contacts._allocate(capacity)
