"""Whether a herd holds together: its cows in groups by single linkage, and who is left behind.

Two cows are linked when their centres are less than the **link distance** apart and, where
fences hold (contact mode), the straight line between them crosses no fence; a group is a set
of cows joined by links (single linkage). The herd's main group is its largest; every other cow
is **apart**. A cow apart for the **patience** time in a row has been **left behind**.

* The link distance is the herd's expected radius R
(:func:`herdphys.model.spread.expected_herd_radius`,
  29.4 m for 30 cows of the paper's model): a cow with no herd-mate within the herd's own radius
  is not walking with it. Fences count only where they hold: in paper mode cows walk through
  them, so a fence between two cows does not part them.
* The patience is the time the herd takes to walk its own radius, ``R / v`` (``v``:
  :func:`herdphys.model.spread.herd_walking_speed`; 553 s for 30 cows and 5 robots). The model's
  noise
  throws single cows out past R now and then (the largest gap single linkage must bridge, the
  longest edge of the cows' minimum spanning tree, reached 64 m on generated maps), but the
  herd's pull, which does not fade with distance, brings them back within minutes (the
  longest a cow was apart in 600 runs of tools/bench_maps.py: 300 s; docs/maps.md). A cow
  held behind a fence, or a herd parted round a region, stays apart far longer.

:class:`HerdSplit` keeps the numbers over a run, one state at a time (the per-step form, for a
simulation's metrics); :func:`split_of_rows` computes them from recorded rows of cow positions
(what tools/bench_maps.py does):

* ``cows_left_behind``: the most cows left behind at once (0: the herd held together);
* ``longest_apart``: the longest time (s) one cow was apart in a row;
* ``cows_apart_at_end``: cows apart in the last state, for however long.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from herdphys.model.kernels import njit

if TYPE_CHECKING:
    from herdphys.schema.world import World


@njit(cache=True)
def _crosses(ax: float, ay: float, bx: float, by: float, segments: np.ndarray) -> bool:
    """Whether the segment a-b crosses any fence segment's centre line."""
    for k in range(segments.shape[0]):
        cx = segments[k, 0]
        cy = segments[k, 1]
        dx = segments[k, 2]
        dy = segments[k, 3]
        d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
        d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
        d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
        if d1 * d2 < 0.0 and d3 * d4 < 0.0:
            return True
    return False


CELL_SHRINK = 1e-6
"""A cell's side is ``link / sqrt(2)`` shortened by this share, so that the farthest two points
of one cell are nearer than ``link`` also after rounding (cell indices are exact to about
``1e-16`` times the index, far below it while the herd spans fewer than :data:`MAX_CELLS`)."""
MAX_CELLS = 1e7
"""The most cells the herd may span along an axis (about 2e8 m at a 30 m link distance)."""
FENCE_MARGIN = 1e-3
"""A fence counts as touching a box when it comes this share of the link distance near it:
wider than any rounding, so that a fence that does not touch a box decides nothing inside it."""
NEAR_LINE = 1e-6
"""A cow nearer than this share of the link distance to a fence's line (the line, not only the
fence) is compared pair by pair: which side of the fence it is on is then left to the exact
test's rounding, which the shortcuts do not guess."""


@njit(cache=True)
def _side(ax: float, ay: float, segments: np.ndarray, k: int) -> float:
    """Which side of fence segment ``k``'s line the point a is on: ``d3`` of :func:`_crosses`,
    written the same way, so the same bits."""
    cx = segments[k, 0]
    cy = segments[k, 1]
    dx = segments[k, 2]
    dy = segments[k, 3]
    return (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)


@njit(cache=True)
def _clip(segments: np.ndarray, k: int, x0: float, y0: float, x1: float, y1: float) -> int:
    """Whether fence segment ``k`` meets the box: 0 no, 1 it crosses the box from side to side
    (its line's chord through the box lies within the segment), 2 it ends inside the box."""
    cx = segments[k, 0]
    cy = segments[k, 1]
    ux = segments[k, 2] - cx
    uy = segments[k, 3] - cy
    t0 = -np.inf
    t1 = np.inf
    if ux == 0.0:
        if cx < x0 or cx > x1:
            return 0
    else:
        ta = (x0 - cx) / ux
        tb = (x1 - cx) / ux
        t0 = max(t0, min(ta, tb))
        t1 = min(t1, max(ta, tb))
    if uy == 0.0:
        if cy < y0 or cy > y1:
            return 0
    else:
        ta = (y0 - cy) / uy
        tb = (y1 - cy) / uy
        t0 = max(t0, min(ta, tb))
        t1 = min(t1, max(ta, tb))
    if t0 > t1 or t1 < 0.0 or t0 > 1.0:
        return 0
    return 1 if t0 > 0.0 and t1 < 1.0 else 2


@njit(cache=True)
def _root(parent: np.ndarray, i: int) -> int:
    while parent[i] != i:                 # path halving keeps the trees flat
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def _join(parent: np.ndarray, i: int, j: int) -> None:
    """Join the groups of cows i and j; a group's root stays its lowest cow."""
    ri = _root(parent, i)
    rj = _root(parent, j)
    if ri != rj:
        parent[max(ri, rj)] = min(ri, rj)


@njit(cache=True)
def _lookup(keys: np.ndarray, cells: np.ndarray, mask: int, qx: int, qy: int) -> tuple[int, int]:
    """(cell id or -1, slot) of grid cell (qx, qy) in the open-addressing table."""
    h = ((qx * 73856093) ^ (qy * 19349663)) & mask
    while cells[h] >= 0:
        if keys[h, 0] == qx and keys[h, 1] == qy:
            return cells[h], h
        h = (h + 1) & mask
    return -1, h


@njit(cache=True)
def _search(cows: np.ndarray, link2: float, segments: np.ndarray, parent: np.ndarray,
            members: np.ndarray, groups: np.ndarray, boxes: np.ndarray, g1: int, g2: int,
            fence_test: bool) -> None:
    """Join groups g1 and g2 (each one component already) if any of their pairs is a link:
    closer than the link distance and, with ``fence_test``, crossing no fence (the exact
    test, lower cow first, as the pair loop made it). Cows of g1 farther than the link
    distance from g2's bounding box are skipped (with a margin for rounding)."""
    bx0 = boxes[g2, 0]
    by0 = boxes[g2, 1]
    bx1 = boxes[g2, 2]
    by1 = boxes[g2, 3]
    for p in range(groups[g1, 0], groups[g1, 1]):
        i = members[p]
        xi = cows[i, 0]
        yi = cows[i, 1]
        ex = max(bx0 - xi, xi - bx1, 0.0)
        ey = max(by0 - yi, yi - by1, 0.0)
        if (ex * ex + ey * ey) * (1.0 - 1e-9) >= link2:
            continue
        for q in range(groups[g2, 0], groups[g2, 1]):
            j = members[q]
            dx = cows[j, 0] - xi
            dy = cows[j, 1] - yi
            if dx * dx + dy * dy >= link2:
                continue
            if fence_test:
                lo = min(i, j)
                hi = max(i, j)
                if _crosses(cows[lo, 0], cows[lo, 1], cows[hi, 0], cows[hi, 1], segments):
                    continue
            _join(parent, i, j)
            return


@njit(cache=True)
def _link_cows(cows: np.ndarray, link: float, segments: np.ndarray, parent: np.ndarray
               ) -> None:
    """Join in ``parent`` the cows that single linkage joins (see :func:`main_group`)."""
    m = cows.shape[0]
    link2 = link * link
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(m):
        x = cows[i, 0]
        y = cows[i, 1]
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError("herd split: cow positions must be finite")
        xmin = min(xmin, x)
        ymin = min(ymin, y)
        xmax = max(xmax, x)
        ymax = max(ymax, y)
    extent = max(xmax - xmin, ymax - ymin)
    grid = min(abs(link), 2.0 * extent + 1.0)    # a herd narrower than the link: one cell
    side = grid / math.sqrt(2.0) * (1.0 - CELL_SHRINK)
    if extent / side > MAX_CELLS:
        raise ValueError("herd split: the herd spans too many link distances")

    # The cells the cows are in: an open-addressing table of (qx, qy) -> cell id.
    size = 2
    while size < 2 * m:
        size *= 2
    mask = size - 1
    keys = np.empty((size, 2), dtype=np.int64)
    slots = np.full(size, -1, dtype=np.int64)
    cell_q = np.empty((m, 2), dtype=np.int64)
    cell_of = np.empty(m, dtype=np.int64)
    cells = 0
    for i in range(m):
        qx = math.floor((cows[i, 0] - xmin) / side)
        qy = math.floor((cows[i, 1] - ymin) / side)
        c, h = _lookup(keys, slots, mask, qx, qy)
        if c < 0:
            c = cells
            cells += 1
            keys[h, 0] = qx
            keys[h, 1] = qy
            slots[h] = c
            cell_q[c, 0] = qx
            cell_q[c, 1] = qy
        cell_of[i] = c
    start = np.zeros(cells + 1, dtype=np.int64)
    for i in range(m):
        start[cell_of[i] + 1] += 1
    for c in range(cells):
        start[c + 1] += start[c]
    fill = start[:cells].copy()
    order = np.empty(m, dtype=np.int64)
    for i in range(m):
        order[fill[cell_of[i]]] = i
        fill[cell_of[i]] += 1

    # Fences: the segments of nonzero length (one of length 0 crosses nothing), and the cows
    # too near a fence's line for the shortcuts.
    live = np.empty(segments.shape[0], dtype=np.int64)
    fences = 0
    for k in range(segments.shape[0]):
        for e in range(4):
            if not math.isfinite(segments[k, e]):
                raise ValueError("herd split: fence segments must be finite")
        if segments[k, 2] != segments[k, 0] or segments[k, 3] != segments[k, 1]:
            live[fences] = k
            fences += 1
    live = live[:fences]
    margin = FENCE_MARGIN * grid
    near = np.zeros(m, dtype=np.bool_)
    if fences:
        tolerance = np.empty(fences)
        for f in range(fences):
            k = live[f]
            tolerance[f] = NEAR_LINE * grid * (abs(segments[k, 2] - segments[k, 0])
                                               + abs(segments[k, 3] - segments[k, 1]))
        for i in range(m):
            for f in range(fences):
                if abs(_side(cows[i, 0], cows[i, 1], segments, live[f])) <= tolerance[f]:
                    near[i] = True
                    break

    # The fences touching each cell (its box widened by the margin), and whether one ends
    # inside it.
    touch_start = np.zeros(cells + 1, dtype=np.int64)
    complex_cell = np.zeros(cells, dtype=np.bool_)
    if fences:
        for c in range(cells):
            x0 = xmin + cell_q[c, 0] * side - margin
            y0 = ymin + cell_q[c, 1] * side - margin
            x1 = xmin + (cell_q[c, 0] + 1) * side + margin
            y1 = ymin + (cell_q[c, 1] + 1) * side + margin
            for f in range(fences):
                how = _clip(segments, live[f], x0, y0, x1, y1)
                if how:
                    touch_start[c + 1] += 1
                    if how == 2:
                        complex_cell[c] = True
        for c in range(cells):
            touch_start[c + 1] += touch_start[c]
    touching = np.empty(touch_start[cells], dtype=np.int64)
    if fences:
        for c in range(cells):
            x0 = xmin + cell_q[c, 0] * side - margin
            y0 = ymin + cell_q[c, 1] * side - margin
            x1 = xmin + (cell_q[c, 0] + 1) * side + margin
            y1 = ymin + (cell_q[c, 1] + 1) * side + margin
            n = touch_start[c]
            for f in range(fences):
                if _clip(segments, live[f], x0, y0, x1, y1):
                    touching[n] = live[f]
                    n += 1

    # Groups: in each cell, the cows on the same side of every fence touching it (all pairs
    # of a cell are closer than the link distance, and no fence parts them: a clique), and
    # each cow near a fence's line on its own. groups[g] = (first, end) in members, the
    # cow ids arranged by group; boxes[g] = the group's bounding box.
    members = np.empty(m, dtype=np.int64)
    groups = np.empty((m, 2), dtype=np.int64)
    single = np.zeros(m, dtype=np.bool_)
    cell_groups = np.empty(cells + 1, dtype=np.int64)
    codes = np.empty(m, dtype=np.int64)
    spot = 0
    count = 0
    for c in range(cells):
        cell_groups[c] = count
        t0 = touch_start[c]
        t1 = touch_start[c + 1]
        sided = fences > 0 and t1 - t0 <= 62
        n = 0
        for p in range(start[c], start[c + 1]):
            i = order[p]
            if fences and (near[i] or not sided):
                continue
            code = 0
            for t in range(t0, t1):
                if _side(cows[i, 0], cows[i, 1], segments, touching[t]) > 0.0:
                    code |= 1 << (t - t0)
            members[spot + n] = i
            codes[n] = code
            n += 1
        mixed = False
        for r in range(1, n):
            if codes[r] != codes[0]:
                mixed = True
                break
        if mixed:                         # a fence crosses the cell: one group per side
            run = members[spot:spot + n].copy()
            ranked = np.argsort(codes[:n], kind="mergesort")
            first = 0
            for r in range(n):
                members[spot + r] = run[ranked[r]]
                if r + 1 == n or codes[ranked[r + 1]] != codes[ranked[first]]:
                    groups[count, 0] = spot + first
                    groups[count, 1] = spot + r + 1
                    count += 1
                    first = r + 1
        elif n:
            groups[count, 0] = spot
            groups[count, 1] = spot + n
            count += 1
        spot += n
        if fences:
            for p in range(start[c], start[c + 1]):
                i = order[p]
                if near[i] or not sided:
                    members[spot] = i
                    groups[count, 0] = spot
                    groups[count, 1] = spot + 1
                    single[count] = True
                    count += 1
                    spot += 1
    cell_groups[cells] = count
    boxes = np.empty((count, 4))
    for g in range(count):
        boxes[g, 0] = np.inf
        boxes[g, 1] = np.inf
        boxes[g, 2] = -np.inf
        boxes[g, 3] = -np.inf
        for p in range(groups[g, 0], groups[g, 1]):
            i = members[p]
            boxes[g, 0] = min(boxes[g, 0], cows[i, 0])
            boxes[g, 1] = min(boxes[g, 1], cows[i, 1])
            boxes[g, 2] = max(boxes[g, 2], cows[i, 0])
            boxes[g, 3] = max(boxes[g, 3], cows[i, 1])

    # Within a cell: each group joined; two groups of a cell meet only where a cow is near a
    # fence's line or a fence ends in the cell (else a fence crossing the cell parts them).
    for c in range(cells):
        for g in range(cell_groups[c], cell_groups[c + 1]):
            first = members[groups[g, 0]]
            for p in range(groups[g, 0] + 1, groups[g, 1]):
                _join(parent, first, members[p])
        for g in range(cell_groups[c], cell_groups[c + 1]):
            for h in range(g + 1, cell_groups[c + 1]):
                if (single[g] or single[h] or complex_cell[c]) and _root(
                        parent, members[groups[g, 0]]) != _root(parent, members[groups[h, 0]]):
                    _search(cows, link2, segments, parent, members, groups, boxes, g, h, True)

    # Between cells: a link spans at most two cells along an axis. Neighbours first, so
    # that most farther pairs of cells are joined already.
    offsets = np.array([[1, -1], [1, 0], [1, 1], [0, 1],
                        [2, -2], [2, -1], [2, 0], [2, 1], [2, 2], [1, -2], [1, 2], [0, 2]])
    box_fences = np.empty(fences, dtype=np.int64)
    for o in range(offsets.shape[0]):
        for c in range(cells):
            d, _ = _lookup(keys, slots, mask, cell_q[c, 0] + offsets[o, 0],
                           cell_q[c, 1] + offsets[o, 1])
            if d < 0:
                continue
            g0 = cell_groups[c]
            g1 = cell_groups[c + 1]
            h0 = cell_groups[d]
            h1 = cell_groups[d + 1]
            root = _root(parent, members[groups[g0, 0]])
            apart = False
            for g in range(g0 + 1, g1):
                if _root(parent, members[groups[g, 0]]) != root:
                    apart = True
            for h in range(h0, h1):
                if _root(parent, members[groups[h, 0]]) != root:
                    apart = True
            if not apart:
                continue
            # The fences touching the two cells' box (a link between them lies inside it).
            in_box = 0
            crossed = False
            if fences:
                x0 = xmin + min(cell_q[c, 0], cell_q[d, 0]) * side - margin
                y0 = ymin + min(cell_q[c, 1], cell_q[d, 1]) * side - margin
                x1 = xmin + (max(cell_q[c, 0], cell_q[d, 0]) + 1) * side + margin
                y1 = ymin + (max(cell_q[c, 1], cell_q[d, 1]) + 1) * side + margin
                for f in range(fences):
                    how = _clip(segments, live[f], x0, y0, x1, y1)
                    if how:
                        box_fences[in_box] = live[f]
                        in_box += 1
                        if how == 2:
                            crossed = True      # a fence ends in the box: test every pair
            for g in range(g0, g1):
                for h in range(h0, h1):
                    a = members[groups[g, 0]]
                    b = members[groups[h, 0]]
                    if _root(parent, a) == _root(parent, b):
                        continue
                    test = single[g] or single[h] or crossed
                    if not test:
                        # Every fence in the box crosses it from side to side, and each group
                        # is on one side of each: groups on the same sides meet by distance
                        # alone, groups on opposite sides of one never.
                        same = True
                        for t in range(in_box):
                            sa = _side(cows[a, 0], cows[a, 1], segments, box_fences[t]) > 0.0
                            sb = _side(cows[b, 0], cows[b, 1], segments, box_fences[t]) > 0.0
                            if sa != sb:
                                same = False
                                break
                        if not same:
                            continue
                    _search(cows, link2, segments, parent, members, groups, boxes, g, h, test)


@njit(cache=True)
def main_group(cows: np.ndarray, link: float, segments: np.ndarray, member: np.ndarray) -> int:
    """Mark in ``member`` (m,) the cows of the largest single-linkage group; return how many
    cows are apart from it (see the module's docs). Ties go to the group of the lowest cow.

    ``segments`` (k, 4) are the fences that hold, ``(ax, ay, bx, by)`` each (centre lines: a
    cow's body keeps its centre off a fence, so a link that crosses one crosses its line);
    none in paper mode.

    The groups are those of the pair loop (every pair closer than ``link`` and crossing no
    fence, by :func:`_crosses`) to the bit, found on a grid in O(m) for a herd with no fence
    near it instead of O(m^2). The grid's cells have side ``link / sqrt(2)``, so the cows of
    a cell are one clique unless a fence crosses the cell; then the cows on each side of it
    are. Cliques of cells up to two apart are joined by one link found between them (the first
    pair tried mostly). Only where a fence ends (or a polyline bends) inside a cell, or a cow
    sits on a fence's line to within rounding, are pairs put to the fence test one by one.
    """
    m = cows.shape[0]
    parent = np.arange(m)
    if math.isnan(link):
        raise ValueError("herd split: the link distance is NaN")
    if m > 1 and link * link > 0.0:
        _link_cows(cows, link, segments, parent)
    sizes = np.zeros(m, dtype=np.int64)
    for i in range(m):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
        sizes[r] += 1
    if m == 0:
        return 0
    biggest = int(np.argmax(sizes))
    for i in range(m):
        member[i] = parent[i] == biggest
    return m - int(sizes[biggest])


@njit(cache=True)
def largest_gap(cows: np.ndarray, segments: np.ndarray) -> float:
    """The smallest link distance that joins every cow in one group: the longest edge of the
    minimum spanning tree (Prim's, over pairs no fence parts); inf if a fence parts them."""
    m = cows.shape[0]
    if m < 2:
        return 0.0
    best = np.full(m, np.inf)
    done = np.zeros(m, dtype=np.bool_)
    best[0] = 0.0
    widest = 0.0
    for _ in range(m):
        k = -1
        for i in range(m):
            if not done[i] and (k < 0 or best[i] < best[k]):
                k = i
        if not math.isfinite(best[k]):
            return np.inf
        done[k] = True
        widest = max(widest, best[k])
        for i in range(m):
            if done[i]:
                continue
            dx = cows[i, 0] - cows[k, 0]
            dy = cows[i, 1] - cows[k, 1]
            d = math.sqrt(dx * dx + dy * dy)
            if d < best[i] and not (segments.shape[0] and _crosses(
                    cows[k, 0], cows[k, 1], cows[i, 0], cows[i, 1], segments)):
                best[i] = d
    return widest


def link_distance(world: World) -> float:
    """The link distance of the module's docs: the herd's expected radius (m)."""
    from herdphys.model.spread import expected_herd_radius

    return expected_herd_radius(world)


def holding_fences(world: World) -> np.ndarray:
    """The fences that part cows, as segments ``(ax, ay, bx, by)`` (k, 4): every fence in
    contact mode, none in paper mode."""
    segments: list[tuple[float, float, float, float]] = []
    if world.enforces_fences:
        for fence in world.fences:
            for (ax, ay), (bx, by) in itertools.pairwise(fence.points):
                segments.append((ax, ay, bx, by))
    return np.array(segments, dtype=np.float64).reshape(-1, 4)


def patience(world: World) -> float:
    """How long (s) a cow may be apart before it counts as left behind (the module's docs):
    the time the herd takes to walk its radius; without a walking speed, ten times the herd's
    velocity time constant per metre of radius."""
    from herdphys.model.spread import expected_herd_radius, herd_walking_speed

    speed = herd_walking_speed(world)
    radius = expected_herd_radius(world)
    if not 0.0 < speed < math.inf:
        return radius * 10.0 * world.time.dt / max(1.0 - world.herd.model.damping, 1e-9)
    return radius / speed


class HerdSplit:
    """The split numbers of one run, updated with each state (see the module's docs)."""

    def __init__(self, cows: int, link: float, patience: float,
                 segments: np.ndarray | None = None) -> None:
        self.link = float(link)
        self.patience = float(patience)
        self.segments = (np.zeros((0, 4)) if segments is None
                         else np.ascontiguousarray(segments, dtype=np.float64).reshape(-1, 4))
        self.member = np.ones(cows, dtype=np.bool_)
        self.apart_for = np.zeros(cows)
        self.left_behind = 0
        self.longest = 0.0
        self.apart_now = 0
        self.seen = False

    @classmethod
    def from_world(cls, world: World) -> HerdSplit:
        return cls(world.herd.size, link_distance(world), patience(world),
                   holding_fences(world))

    def observe(self, cows: np.ndarray, seconds: float) -> int:
        """Take in one state, which stands for ``seconds`` of the run; returns the cows left
        behind in it."""
        self.apart_now = main_group(np.ascontiguousarray(cows, dtype=np.float64), self.link,
                                    self.segments, self.member)
        apart_for = self.apart_for
        apart_for[self.member] = 0.0
        apart_for[~self.member] += seconds
        behind = int(np.count_nonzero(apart_for >= self.patience))
        self.left_behind = max(self.left_behind, behind)
        if self.apart_now:
            self.longest = max(self.longest, float(apart_for.max()))
        self.seen = True
        return behind

    def summary(self) -> dict[str, Any]:
        if not self.seen:
            return dict.fromkeys(("cows_left_behind", "longest_apart", "cows_apart_at_end"))
        return {"cows_left_behind": self.left_behind, "longest_apart": self.longest,
                "cows_apart_at_end": self.apart_now}


def split_of_rows(world: World, cows: np.ndarray, every: float) -> dict[str, Any]:
    """The split numbers from recorded rows of cow positions (rows, m, 2), ``every`` seconds
    apart (coarser than every step: an absence shorter than ``every`` can be missed, and one
    is timed to the nearest ``every``)."""
    split = HerdSplit.from_world(world)
    for row in np.asarray(cows, dtype=np.float64):
        split.observe(row, every)
    return split.summary()
