"""Contacts in bulk: every touching pair of bodies from one ``pymunk.batch`` call a step.

At the end of every step the :class:`ContactSensor` reads every arbiter of the space in one call
(``pymunk.batch.get_space_arbiters``: the two bodies, the contact count, normal and impulse)
and one compiled call maps the bodies to (kind, index), orders each pair by kind (see
:class:`~herdphys.model.state.Contacts`), marks the pairs that were not touching at the end of the
step before (``new``) and counts the step's events. No Python runs per contact.

pymunk hands the arbiters over in an order that follows memory addresses, so it differs from
process to process. The pairs are therefore sorted by their key (kind and index of the first
body, then of the second) before anything reads them, and every float summed over contacts
(here, in a layer, in a plugin) is summed in that order: the same world and seed give the same
bits in every process.

The one exception is the moment a robot touches a cow, which pymunk reports with a ``begin``
callback (for robot-cow pairs only, so it runs once per contact begun, not per contact per
step): it is the only moment the closing speed can be measured exactly, before the collision is
solved, and it catches contacts that begin and end within one step.

Events of a step (:mod:`herdphys.engine.metrics` sums them over the run):

* a robot-cow contact *begins* when pymunk first sees the two touch; it is a *strike* when the
  robot was then moving toward the cow faster than ``strike_speed`` (its own velocity along the
  contact normal: a cow that walks into a robot is not struck by it), and its *impact impulse*
  is what stops the two bodies' closing speed in an inelastic collision,
  ``m_robot m_cow / (m_robot + m_cow) * (v_robot - v_cow) . normal`` (N s); a strike is
  *commanded* when the robot's own command of the step (what its controller asked, not what
  the herd's shoves made of it) also pointed at the cow faster than ``strike_speed``: the
  rest are strikes the herd caused, a robot pushed by cows onto another cow;
* the robot-cow *push*: the impulses of the robot-cow pairs touching at the end of the step, in
  its last substep, times the substeps (the step's impulse at that rate; N s);
* a robot-fence contact begins when a robot touches a fence it did not touch at the end of the
  step before;
* ``cows_on_fences``: how many cows touch a fence at the end of the step.

pymunk keeps arbiters that stopped touching for a few more steps (cached, without contact
points): only pairs with contact points count as touching.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as batch

from herdphys.engine.bulk import BulkReader
from herdphys.model.kernels import njit
from herdphys.model.state import COW, FENCE, ROBOT, Contacts

_FIELDS = (batch.ArbiterFields.BODY_A_ID | batch.ArbiterFields.BODY_B_ID
           | batch.ArbiterFields.CONTACT_COUNT | batch.ArbiterFields.NORMAL
           | batch.ArbiterFields.TOTAL_IMPULSE)
_INDEX_BITS = 24   # a body's code is kind << 24 | index: up to 16.7 million of one kind
_CODE_BITS = 27    # a pair's key is code_a << 27 | code_b

# Slots of ContactSensor.events (counts are kept as floats, exact to 2**53, so that the step's
# events travel in one array).
BEGUN_ROBOT_COW = 0
STRIKES = 1
BEGUN_ROBOT_FENCE = 2
COWS_ON_FENCES = 3
PUSH = 4
IMPACT_MAX = 5
COMMANDED_STRIKES = 6
N_EVENTS = 7


@njit(cache=True)
def _known(sorted_keys: np.ndarray, count: int, key: int) -> bool:
    if count == 0:
        return False
    i = np.searchsorted(sorted_keys[:count], key)
    return bool(i < count and sorted_keys[i] == key)


@njit(cache=True)
def _before(floats: np.ndarray, i: int, j: int) -> bool:
    """Whether row i's normal and impulse sort before row j's (ties of one pair key)."""
    for c in range(floats.shape[1]):
        if floats[i, c] != floats[j, c]:
            return bool(floats[i, c] < floats[j, c])
    return False


@njit(cache=True)
def _pair_order(keys: np.ndarray, floats: np.ndarray) -> np.ndarray:
    """The rows in order of pair key, ties (one pair, two arbiters) by normal and impulse.

    Independent of the order the rows came in, so the same contacts give the same order in
    every process. O(k log k) for k pairs; a tie run is a handful of rows at most.
    """
    order = np.argsort(keys, kind="mergesort")
    k = keys.shape[0]
    start = 0
    while start < k:
        end = start + 1
        while end < k and keys[order[end]] == keys[order[start]]:
            end += 1
        for i in range(start + 1, end):          # insertion sort of the tie run
            row = order[i]
            j = i - 1
            while j >= start and _before(floats, row, order[j]):
                order[j + 1] = order[j]
                j -= 1
            order[j + 1] = row
        start = end
    return order


# Slots of read_pairs' integer parameters and tally.
I_END_COUNT, I_M, I_STAMP, I_SUBSTEPS = 0, 1, 2, 3
I_COLS = 4          # five layout columns: body A, body B, contact count, normal, impulse
N_IPARAMS = 9
T_PAIRS = 0         # tally[0]: the pairs now


@njit(cache=True)
def read_pairs(raw_ints: np.ndarray, raw_floats: np.ndarray, bodies: np.ndarray,
               iparams: np.ndarray, out_ints: np.ndarray, out_floats: np.ndarray,
               keys: np.ndarray, cow_stamp: np.ndarray, events: np.ndarray,
               tally: np.ndarray, begun: int, strikes: int, impact: float) -> bool:
    """The end-of-step read: see the module's docs.

    ``bodies`` (N, 2) holds the body ids, sorted, and their codes (kind << 24 | index);
    ``iparams`` the ``I_*`` slots; ``keys`` (2, capacity) the sorted pairs of the step before
    and scratch. Every touching pair goes to ``out_*``; ``events`` gets the step's events,
    with those the ``begin`` callback counted (``begun``, ``strikes``, ``impact``), and
    ``tally`` the number of pairs.

    Returns False, doing nothing, when the buffers (all of one capacity) are too small;
    ``tally[T_PAIRS]`` then says how many pairs there are.
    """
    end_count = iparams[I_END_COUNT]
    stamp = iparams[I_STAMP]
    substeps = iparams[I_SUBSTEPS]
    col_a = iparams[I_COLS]
    col_b = iparams[I_COLS + 1]
    col_count = iparams[I_COLS + 2]
    col_normal = iparams[I_COLS + 3]
    col_impulse = iparams[I_COLS + 4]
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

    iparams[I_STAMP] += 1
    stamp += 1
    events[BEGUN_ROBOT_COW] = begun
    events[STRIKES] = strikes
    events[BEGUN_ROBOT_FENCE] = 0.0
    events[COWS_ON_FENCES] = 0.0
    events[PUSH] = 0.0
    events[IMPACT_MAX] = max(impact, 0.0)
    prev_keys = keys[0]
    scratch = keys[1]
    n_all = 0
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
        # pymunk: the normal points from body A to body B; TOTAL_IMPULSE is what A received.
        nx = raw_floats[r, col_normal]
        ny = raw_floats[r, col_normal + 1]
        jx = -raw_floats[r, col_impulse]
        jy = -raw_floats[r, col_impulse + 1]
        if cb < ca:
            ca, cb = cb, ca
            nx, ny, jx, jy = -nx, -ny, -jx, -jy
        key = (ca << _CODE_BITS) | cb
        out_ints[n_all, 0] = ca & mask
        out_ints[n_all, 1] = cb & mask
        out_ints[n_all, 2] = ca >> _INDEX_BITS
        out_ints[n_all, 3] = cb >> _INDEX_BITS
        out_ints[n_all, 4] = 0 if _known(prev_keys, end_count, key) else 1
        out_floats[n_all, 0] = nx
        out_floats[n_all, 1] = ny
        out_floats[n_all, 2] = jx
        out_floats[n_all, 3] = jy
        scratch[n_all] = key
        n_all += 1
    # pymunk hands the arbiters over in an order that follows memory addresses, which differ
    # between processes: put the pairs in an order of their own (by pair key) before anything,
    # a float sum here or in a controller, reads them.
    order = _pair_order(scratch[:n_all], out_floats[:n_all])
    out_ints[:n_all] = out_ints[:n_all][order]
    out_floats[:n_all] = out_floats[:n_all][order]
    # Two arbiters can join one pair (a robot at a fence's corner): the keys need not be unique.
    prev_keys[:n_all] = scratch[:n_all][order]
    for r in range(n_all):
        a = out_ints[r, 0]
        ka = out_ints[r, 2]
        kb = out_ints[r, 3]
        new = out_ints[r, 4] == 1
        if ka == COW and kb == ROBOT:
            jx = out_floats[r, 2]
            jy = out_floats[r, 3]
            events[PUSH] += math.sqrt(jx * jx + jy * jy) * substeps
        elif ka == ROBOT and kb == FENCE and new:
            events[BEGUN_ROBOT_FENCE] += 1.0
        elif ka == COW and kb == FENCE and cow_stamp[a] != stamp:
            cow_stamp[a] = stamp
            events[COWS_ON_FENCES] += 1.0
    tally[T_PAIRS] = n_all
    return True


class ContactLog:
    """Robot-cow contacts begun, one row each as pymunk reports them (``begin``): when, which
    robot and cow, the robot's speed toward the cow, the impact impulse, whether it was a
    strike, and where the two bodies were. Strikes between two recorded rows stay apart here,
    at any ``record_every``.

    Rows come in the order the contacts began within a substep's callbacks; :meth:`arrays`
    sorts them by (time, robot, cow), an order that does not depend on the process.
    """

    COLUMNS: tuple[tuple[str, type], ...] = (
        ("t", np.float64), ("robot", np.int32), ("cow", np.int32), ("speed", np.float64),
        ("impulse", np.float64), ("strike", np.bool_), ("robot_x", np.float64),
        ("robot_y", np.float64), ("cow_x", np.float64), ("cow_y", np.float64))
    """``events.npz``'s arrays, in the order of a row, and their types."""

    def __init__(self) -> None:
        self._rows: list[tuple[float, int, int, float, float, bool, float, float, float,
                               float]] = []

    def __len__(self) -> int:
        return len(self._rows)

    def add(self, t: float, robot: int, cow: int, speed: float, impulse: float,
            strike: bool, robot_x: float, robot_y: float, cow_x: float, cow_y: float) -> None:
        self._rows.append((t, robot, cow, speed, impulse, strike, robot_x, robot_y, cow_x,
                           cow_y))

    def arrays(self) -> dict[str, np.ndarray]:
        """The rows as ``events.npz`` holds them, sorted by (time, robot, cow)."""
        rows = sorted(self._rows)
        columns = list(zip(*rows, strict=True)) if rows else [()] * len(self.COLUMNS)
        return {name: np.array(values, dtype=dtype)
                for (name, dtype), values in zip(self.COLUMNS, columns, strict=True)}


class ContactSensor:
    """Reads a space's contacts and tallies each step's events (see the module's docs)."""

    def __init__(self, space: pymunk.Space, cows: list[pymunk.Body],
                 robots: list[pymunk.Body], fences: list[pymunk.Body], substeps: int,
                 strike_speed: float) -> None:
        self.space = space
        self.m = len(cows)
        pairs = [(b.id, (COW << _INDEX_BITS) | i) for i, b in enumerate(cows)]
        pairs += [(b.id, (ROBOT << _INDEX_BITS) | i) for i, b in enumerate(robots)]
        pairs += [(b.id, (FENCE << _INDEX_BITS) | i) for i, b in enumerate(fences)]
        pairs.sort()
        self._bodies = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        self._reader = BulkReader(space, _FIELDS)
        layout = self._reader.layout
        self._iparams = np.zeros(N_IPARAMS, dtype=np.int64)
        self._iparams[I_M] = self.m
        self._iparams[I_SUBSTEPS] = substeps
        self._iparams[I_COLS:I_COLS + 5] = [
            layout[batch.ArbiterFields.BODY_A_ID][0], layout[batch.ArbiterFields.BODY_B_ID][0],
            layout[batch.ArbiterFields.CONTACT_COUNT][0], layout[batch.ArbiterFields.NORMAL][0],
            layout[batch.ArbiterFields.TOTAL_IMPULSE][0]]
        self.contacts = Contacts()
        self._keys = np.zeros((2, self.contacts.capacity), dtype=np.int64)
        self._cow_stamp = np.zeros(self.m, dtype=np.int64)
        self._tally = np.zeros(1, dtype=np.int64)
        self.events = np.zeros(N_EVENTS)
        """This step's events: robot-cow contacts begun, strikes, robot-fence contacts begun,
        cows touching a fence at its end, the robot-cow push, the largest impact impulse
        (N s) and the commanded strikes (slots ``BEGUN_ROBOT_COW`` ...
        ``COMMANDED_STRIKES``)."""
        self.last_strike = np.full(self.m, np.nan)
        """Time (s) of each cow's latest strike (NaN: never struck)."""
        self.strike_speed = float(strike_speed)
        self.begun = 0
        self.strikes = 0
        self.commanded = 0
        self.impact = 0.0
        self._commands = np.zeros((len(robots), 2))
        self.now = 0.0
        """The time of the substep being stepped (the mode sets it): a strike's time."""
        self.log: ContactLog | None = None
        """Every robot-cow contact begun, as it happens (None: not kept; the recorder asks
        for it, so that a run that records nothing keeps nothing)."""
        self._cow_of = {b.id: i for i, b in enumerate(cows)}
        self._robot_of = {b.id: i for i, b in enumerate(robots)}
        if cows and robots:
            mass = cows[0].mass * robots[0].mass / (cows[0].mass + robots[0].mass)
            self._reduced_mass = float(mass)
            space.on_collision(ROBOT, COW, begin=self._robot_meets_cow)

    def begin_step(self, commands: np.ndarray) -> None:
        """Zero the counts the ``begin`` callback keeps during a step; ``commands`` (n, 2) are
        the robots' commands of the step (read, not kept beyond it)."""
        self.begun = 0
        self.strikes = 0
        self.commanded = 0
        self.impact = 0.0
        self._commands = commands

    def _robot_meets_cow(self, arbiter: pymunk.Arbiter, space: pymunk.Space,
                         data: object) -> None:
        """pymunk's ``begin`` for robot-cow pairs: the speeds just before the impact."""
        robot_shape, cow_shape = arbiter.shapes
        normal = arbiter.normal                  # from the first shape (robot) to the cow
        robot, cow = robot_shape.body, cow_shape.body
        assert robot is not None and cow is not None   # shapes of bodies in the space
        self.begun += 1
        toward = robot.velocity.dot(normal)
        struck = toward > self.strike_speed
        if struck:
            self.strikes += 1
            self.last_strike[self._cow_of[cow.id]] = self.now
            command = self._commands[self._robot_of[robot.id]]
            if command[0] * normal.x + command[1] * normal.y > self.strike_speed:
                self.commanded += 1
        closing = (robot.velocity - cow.velocity).dot(normal)
        impact = self._reduced_mass * closing
        self.impact = max(self.impact, impact)
        if self.log is not None:
            rp, cp = robot.position, cow.position
            self.log.add(self.now, self._robot_of[robot.id], self._cow_of[cow.id], toward,
                         max(impact, 0.0), struck, rp.x, rp.y, cp.x, cp.y)

    def read(self) -> None:
        """Read every contact at the end of a step (see the module's docs)."""
        ints, floats = self._reader.read()
        contacts, tally = self.contacts, self._tally
        while not read_pairs(ints, floats, self._bodies, self._iparams, contacts._ints,
                             contacts._floats, self._keys, self._cow_stamp, self.events,
                             tally, self.begun, self.strikes, self.impact):
            self._grow(int(tally[T_PAIRS]))
        self.events[COMMANDED_STRIKES] = self.commanded
        self._iparams[I_END_COUNT] = tally[T_PAIRS]
        contacts.count = int(tally[T_PAIRS])

    def _grow(self, needed: int) -> None:
        capacity = max(needed, 2 * self.contacts.capacity)
        keys = np.zeros((2, capacity), dtype=np.int64)
        keys[:, : self._keys.shape[1]] = self._keys
        self._keys = keys
        self.contacts._allocate(capacity)
