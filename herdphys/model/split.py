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
  longest a cow was apart in 600 runs of tools/studies/bench_maps.py: 300 s; docs/maps.md). A cow
  held behind a fence, or a herd parted round a region, stays apart far longer.

:class:`HerdSplit` keeps the numbers over a run, one state at a time (the per-step form, for a
simulation's metrics); :func:`split_of_rows` computes them from recorded rows of cow positions
(what tools/studies/bench_maps.py does):

* ``cows_left_behind``: the most cows left behind at once (0: the herd held together);
* ``longest_apart``: the longest time (s) one cow was apart in a row;
* ``cows_apart_at_end``: cows apart in the last state, for however long.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from herdphys.model.kernels import njit
from herdphys.model.mapgeometry import Fences, segments_cross, side

if TYPE_CHECKING:
    from herdphys.schema.world import World


@njit(cache=True)
def _crosses(ax: float, ay: float, bx: float, by: float, segments: np.ndarray) -> bool:
    """Whether the segment a-b crosses any fence segment's centre line."""
    for k in range(segments.shape[0]):
        if segments_cross(ax, ay, bx, by, segments[k, 0], segments[k, 1], segments[k, 2],
                          segments[k, 3]):
            return True
    return False


CELL_SHRINK = 1e-6
"""A cell's side is ``link / sqrt(2)`` shortened by this share, so that the farthest two points
of one cell are nearer than ``link`` also after rounding (cell indices are exact to about
``1e-16`` times the index, far below it while the herd spans fewer than :data:`MAX_CELLS`)."""
MAX_CELLS = 1e7
"""The most cells the herd may span along an axis (about 2e8 m at a 30 m link distance)."""
FENCE_MARGIN = 1e-3
"""A fence counts as meeting a region when it comes this share of the link distance near it:
far wider than any rounding, so that what a fence does not meet, it decides nothing in."""
NEAR_LINE = 1e-6
"""A cow nearer than this share of the link distance to a fence's line (the line, not only the
fence) is compared pair by pair: which side of the fence it is on is then left to the exact
test's rounding, which the shortcuts do not guess."""
LEAF_PAIRS = 64
"""Two parts of groups with this many pairs or fewer are compared pair by pair, not split."""
STACK = 256
"""Depth of the stack of part pairs still to compare (each split halves a part's box)."""


@njit(cache=True)
def _side(ax: float, ay: float, segments: np.ndarray, k: int) -> float:
    """Which side of fence segment ``k``'s line the point a is on: the same
    :func:`~herdphys.model.mapgeometry.side` the crossing test reads, so the same bits."""
    return side(ax, ay, segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3])


@njit(cache=True)
def _box_polygon(x0: float, y0: float, x1: float, y1: float, poly: np.ndarray) -> int:
    poly[0, 0] = x0
    poly[0, 1] = y0
    poly[1, 0] = x1
    poly[1, 1] = y0
    poly[2, 0] = x1
    poly[2, 1] = y1
    poly[3, 0] = x0
    poly[3, 1] = y1
    return 4


@njit(cache=True)
def _hull(boxes: np.ndarray, margin: float, poly: np.ndarray) -> int:
    """The convex hull, counter-clockwise into ``poly`` (8, 2), of two boxes (2, 4)
    ``(x0, y0, x1, y1)`` widened by ``margin``: where a link between them lies. Returns its
    number of corners (monotone chain over the boxes' eight corners)."""
    points = np.empty((8, 2))
    for b in range(2):
        x0 = boxes[b, 0] - margin
        y0 = boxes[b, 1] - margin
        x1 = boxes[b, 2] + margin
        y1 = boxes[b, 3] + margin
        _box_polygon(x0, y0, x1, y1, points[4 * b:4 * b + 4])
    for i in range(1, 8):                        # insertion sort by (x, y)
        px = points[i, 0]
        py = points[i, 1]
        j = i - 1
        while j >= 0 and (points[j, 0] > px or (points[j, 0] == px and points[j, 1] > py)):
            points[j + 1, 0] = points[j, 0]
            points[j + 1, 1] = points[j, 1]
            j -= 1
        points[j + 1, 0] = px
        points[j + 1, 1] = py
    chain = np.empty((17, 2))
    n = 0
    for sweep in range(2):                       # lower hull left to right, upper back
        base = n
        for r in range(8):
            i = r if sweep == 0 else 7 - r
            while n - base >= 2 and (
                    (chain[n - 1, 0] - chain[n - 2, 0]) * (points[i, 1] - chain[n - 2, 1])
                    - (chain[n - 1, 1] - chain[n - 2, 1]) * (points[i, 0] - chain[n - 2, 0])
                    <= 0.0):
                n -= 1
            chain[n, 0] = points[i, 0]
            chain[n, 1] = points[i, 1]
            n += 1
        n -= 1                                   # each half's last point starts the other
    for i in range(n):
        poly[i, 0] = chain[i, 0]
        poly[i, 1] = chain[i, 1]
    return n


@njit(cache=True)
def _meets(poly: np.ndarray, corners: int, segments: np.ndarray, k: int) -> int:
    """Whether fence segment ``k`` meets the convex polygon (counter-clockwise): 0 no, 1 it
    crosses it from side to side (its line's chord through the polygon lies within the
    segment), 2 it ends inside (Cyrus-Beck clipping of its line)."""
    cx = segments[k, 0]
    cy = segments[k, 1]
    ux = segments[k, 2] - cx
    uy = segments[k, 3] - cy
    t0 = -np.inf
    t1 = np.inf
    for e in range(corners):
        vx = poly[e, 0]
        vy = poly[e, 1]
        f = (e + 1) % corners
        ex = poly[f, 0] - vx
        ey = poly[f, 1] - vy
        inside = ex * (cy - vy) - ey * (cx - vx)     # >= 0: c is on the polygon's side
        rate = ex * uy - ey * ux
        if rate == 0.0:
            if inside < 0.0:
                return 0
        elif rate > 0.0:
            t0 = max(t0, -inside / rate)
        else:
            t1 = min(t1, -inside / rate)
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
def _pairs(cows: np.ndarray, link2: float, segments: np.ndarray, parent: np.ndarray,
           members: np.ndarray, lo1: int, hi1: int, lo2: int, hi2: int, box2: np.ndarray,
           fence_test: bool, budget: int) -> int:
    """Look for a link between cows ``members[lo1:hi1]`` and ``members[lo2:hi2]`` pair by
    pair, as the pair loop made it: closer than the link distance and, with ``fence_test``,
    crossing no fence (:func:`_crosses`, lower cow first). Joins the first found and returns
    1; 0 if there is none; -1 if ``budget`` pairs (0: no limit) went by without one. Cows of
    the first part farther than the link distance from ``box2``, the second's bounding box,
    are skipped (with a margin for rounding)."""
    bx0 = box2[0]
    by0 = box2[1]
    bx1 = box2[2]
    by1 = box2[3]
    tried = 0
    for p in range(lo1, hi1):
        i = members[p]
        xi = cows[i, 0]
        yi = cows[i, 1]
        ex = max(bx0 - xi, xi - bx1, 0.0)
        ey = max(by0 - yi, yi - by1, 0.0)
        if (ex * ex + ey * ey) * (1.0 - 1e-9) >= link2:
            continue
        for q in range(lo2, hi2):
            tried += 1
            if budget and tried > budget:
                return -1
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
            return 1
    return 0


@njit(cache=True)
def _part_box(cows: np.ndarray, members: np.ndarray, lo: int, hi: int, out: np.ndarray) -> None:
    out[0] = np.inf
    out[1] = np.inf
    out[2] = -np.inf
    out[3] = -np.inf
    for p in range(lo, hi):
        i = members[p]
        out[0] = min(out[0], cows[i, 0])
        out[1] = min(out[1], cows[i, 1])
        out[2] = max(out[2], cows[i, 0])
        out[3] = max(out[3], cows[i, 1])


@njit(cache=True)
def _resolve(cows: np.ndarray, link2: float, segments: np.ndarray, live: np.ndarray,
             margin: float, parent: np.ndarray, members: np.ndarray, first: np.ndarray,
             second: np.ndarray, first_box: np.ndarray, second_box: np.ndarray,
             ranges: np.ndarray, boxes: np.ndarray, poly: np.ndarray) -> None:
    """Join two groups (each one component, none of its cows near a fence's line), given as
    ``first`` and ``second`` ``(lo, hi)`` in ``members`` with their bounding boxes, if any of
    their pairs is a link.

    A pair of parts (first the groups themselves) is settled by its bounding boxes where it
    can be: farther apart than the link distance everywhere, no link; a fence crossing their
    hull from side to side with the parts on its two sides, no link (it crosses every pair);
    nearer than the link distance everywhere and no fence ending in their hull, a link. Else
    a few pairs are tried, and if none links, the part with the larger box is halved and each
    half compared (a dual tree): the pairs put to the test one by one are those near where a
    fence ends and those near the link distance. Where no fence is tested, one cow of a part
    on one spot stands for all (their pairs are the same numbers). ``ranges`` (STACK, 4),
    ``boxes`` (STACK, 2, 4) and ``poly`` (8, 2) are scratch."""
    fences = live.shape[0]
    ranges[0, 0] = first[0]
    ranges[0, 1] = first[1]
    ranges[0, 2] = second[0]
    ranges[0, 3] = second[1]
    boxes[0, 0] = first_box
    boxes[0, 1] = second_box
    top = 1
    while top:
        top -= 1
        lo1 = ranges[top, 0]
        hi1 = ranges[top, 1]
        lo2 = ranges[top, 2]
        hi2 = ranges[top, 3]
        box = boxes[top]
        gx = max(box[1, 0] - box[0, 2], box[0, 0] - box[1, 2], 0.0)
        gy = max(box[1, 1] - box[0, 3], box[0, 1] - box[1, 3], 0.0)
        if (gx * gx + gy * gy) * (1.0 - 1e-9) >= link2:
            continue
        fence_test = False
        if fences:
            corners = _hull(box, margin, poly)
            a = members[lo1]
            b = members[lo2]
            parted = False
            for f in range(fences):
                k = live[f]
                how = _meets(poly, corners, segments, k)
                if how == 1:
                    if ((_side(cows[a, 0], cows[a, 1], segments, k) > 0.0)
                            != (_side(cows[b, 0], cows[b, 1], segments, k) > 0.0)):
                        parted = True
                        break
                elif how == 2:
                    fence_test = True
            if parted:
                continue
        if not fence_test:
            wx = max(box[0, 2] - box[1, 0], box[1, 2] - box[0, 0])
            wy = max(box[0, 3] - box[1, 1], box[1, 3] - box[0, 1])
            if (wx * wx + wy * wy) * (1.0 + 1e-9) < link2:
                _join(parent, members[lo1], members[lo2])
                return
        if not fence_test:            # a part on one spot: one of its cows stands for all
            if box[0, 0] == box[0, 2] and box[0, 1] == box[0, 3]:
                hi1 = lo1 + 1
            if box[1, 0] == box[1, 2] and box[1, 1] == box[1, 3]:
                hi2 = lo2 + 1
        leaf = (hi1 - lo1) * (hi2 - lo2) <= LEAF_PAIRS
        found = _pairs(cows, link2, segments, parent, members, lo1, hi1, lo2, hi2, box[1],
                       fence_test, 0 if leaf else LEAF_PAIRS)
        if found == 1:
            return
        if found == 0:
            continue
        e1 = max(box[0, 2] - box[0, 0], box[0, 3] - box[0, 1])
        e2 = max(box[1, 2] - box[1, 0], box[1, 3] - box[1, 1])
        if e1 == 0.0 and e2 == 0.0:
            continue                  # each part on one spot: every pair is the pair tried
        part = 0 if e1 >= e2 else 1
        axis = 0 if box[part, 2] - box[part, 0] >= box[part, 3] - box[part, 1] else 1
        mid = 0.5 * (box[part, axis] + box[part, axis + 2])
        lo = lo1 if part == 0 else lo2
        hi = hi1 if part == 0 else hi2
        i = lo
        j = hi - 1
        while i <= j:
            if cows[members[i], axis] < mid:
                i += 1
            else:
                swap = members[i]
                members[i] = members[j]
                members[j] = swap
                j -= 1
        cut = i
        if cut in (lo, hi) or top + 2 > ranges.shape[0]:
            if _pairs(cows, link2, segments, parent, members, lo1, hi1, lo2, hi2, box[1],
                      fence_test, 0) == 1:
                return
            continue
        other = box[1 - part].copy()
        for half in range(2):
            t = top + half
            ranges[t, 0] = lo1
            ranges[t, 1] = hi1
            ranges[t, 2] = lo2
            ranges[t, 3] = hi2
            ranges[t, 2 * part] = lo if half == 0 else cut
            ranges[t, 2 * part + 1] = cut if half == 0 else hi
            boxes[t, 1 - part] = other
            _part_box(cows, members, ranges[t, 2 * part], ranges[t, 2 * part + 1],
                      boxes[t, part])
        top += 2


@njit(cache=True)
def _sweep_link(cows: np.ndarray, link2: float, segments: np.ndarray, parent: np.ndarray
                ) -> None:
    """Single linkage by a sweep along x, for a herd too wide for the grid (a link distance
    tiny against the herd, as extreme worlds have): each cow meets only the cows within the
    link distance of it in x, so the pairs tested are those the grid would test, and the
    groups are the pair loop's."""
    m = cows.shape[0]
    order = np.argsort(cows[:, 0].copy(), kind="mergesort")
    fence_test = segments.shape[0] > 0
    for a in range(m):
        i = order[a]
        xi = cows[i, 0]
        yi = cows[i, 1]
        for b in range(a + 1, m):
            j = order[b]
            dx = cows[j, 0] - xi
            if dx * dx >= link2:          # sorted by x: every later cow is as far or farther
                break
            dy = cows[j, 1] - yi
            if dx * dx + dy * dy >= link2:
                continue
            if fence_test:
                lo = min(i, j)
                hi = max(i, j)
                if _crosses(cows[lo, 0], cows[lo, 1], cows[hi, 0], cows[hi, 1], segments):
                    continue
            _join(parent, i, j)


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
    if not extent / side <= MAX_CELLS:   # cells past a 64-bit index: sweep instead
        _sweep_link(cows, link2, segments, parent)
        return

    # The cells the cows are in: an open-addressing table of (qx, qy) -> cell id, and the
    # cows sorted by cell (counting sort).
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
    for f in range(fences):
        k = live[f]
        tolerance = NEAR_LINE * grid * (abs(segments[k, 2] - segments[k, 0])
                                        + abs(segments[k, 3] - segments[k, 1]))
        for i in range(m):
            if abs(_side(cows[i, 0], cows[i, 1], segments, k)) <= tolerance:
                near[i] = True

    # The fences meeting each cell (its box widened by the margin).
    poly = np.empty((8, 2))
    touch_start = np.zeros(cells + 1, dtype=np.int64)
    touching = np.empty(0, dtype=np.int64)
    if fences:
        for sweep in range(2):                   # count, then list
            n = 0
            for c in range(cells):
                touch_start[c] = n
                corners = _box_polygon(xmin + cell_q[c, 0] * side - margin,
                                       ymin + cell_q[c, 1] * side - margin,
                                       xmin + (cell_q[c, 0] + 1) * side + margin,
                                       ymin + (cell_q[c, 1] + 1) * side + margin, poly)
                for f in range(fences):
                    if _meets(poly, corners, segments, live[f]):
                        if sweep:
                            touching[n] = live[f]
                        n += 1
            touch_start[cells] = n
            if sweep == 0:
                touching = np.empty(n, dtype=np.int64)

    # Groups: in each cell, the cows on the same side of every fence meeting it (all pairs of
    # a cell are closer than the link distance and no fence parts them: a clique), and each
    # cow near a fence's line on its own. groups[g] = (first, end) in members, the cow ids
    # arranged by group.
    members = np.empty(m, dtype=np.int64)
    groups = np.empty((m, 2), dtype=np.int64)
    single = np.zeros(m, dtype=np.bool_)
    cell_groups = np.empty(cells + 1, dtype=np.int64)
    codes = np.empty(m, dtype=np.int64)
    kind_codes = np.empty(9, dtype=np.int64)
    spot = 0
    count = 0
    for c in range(cells):
        cell_groups[c] = count
        t0 = touch_start[c]
        t1 = touch_start[c + 1]
        sided = t1 - t0 <= 62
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
        kinds = 0                         # the distinct codes, in order of appearance
        for r in range(n):
            seen = False
            for q in range(kinds):
                if kind_codes[q] == codes[r]:
                    seen = True
                    break
            if not seen:
                kind_codes[kinds] = codes[r]
                kinds += 1
                if kinds == kind_codes.shape[0]:
                    break
        if kinds == kind_codes.shape[0]:  # many sides: sorted by code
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
        elif kinds > 1:                   # a fence crosses the cell: one group per side
            run = members[spot:spot + n].copy()
            at = spot
            for q in range(kinds):
                groups[count, 0] = at
                for r in range(n):
                    if codes[r] == kind_codes[q]:
                        members[at] = run[r]
                        at += 1
                groups[count, 1] = at
                count += 1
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
    group_boxes = np.empty((count, 4))
    for g in range(count):
        first = members[groups[g, 0]]
        for p in range(groups[g, 0] + 1, groups[g, 1]):
            _join(parent, first, members[p])
        _part_box(cows, members, groups[g, 0], groups[g, 1], group_boxes[g])

    # Pairs of groups: of one cell (parted by a fence, or a cow near a fence's line), then of
    # neighbouring cells, then of cells two apart (a link spans at most two cells along an
    # axis): by then most are joined already.
    offsets = np.array([[0, 0], [1, -1], [1, 0], [1, 1], [0, 1],
                        [2, -2], [2, -1], [2, 0], [2, 1], [2, 2], [1, -2], [1, 2], [0, 2]])
    ranges = np.empty((STACK, 4), dtype=np.int64)
    boxes = np.empty((STACK, 2, 4))
    test_all = segments.shape[0] > 0
    for o in range(offsets.shape[0]):
        for c in range(cells):
            if o == 0:
                d = c
            else:
                d, _ = _lookup(keys, slots, mask, cell_q[c, 0] + offsets[o, 0],
                               cell_q[c, 1] + offsets[o, 1])
                if d < 0:
                    continue
            g0 = cell_groups[c]
            g1 = cell_groups[c + 1]
            h0 = cell_groups[d]
            h1 = cell_groups[d + 1]
            if o == 0 and g1 - g0 == 1:
                continue
            for g in range(g0, g1):
                for h in range(h0 if o else g + 1, h1):
                    a = members[groups[g, 0]]
                    b = members[groups[h, 0]]
                    if _root(parent, a) == _root(parent, b):
                        continue
                    if single[g] or single[h]:
                        _pairs(cows, link2, segments, parent, members, groups[g, 0],
                               groups[g, 1], groups[h, 0], groups[h, 1], group_boxes[h],
                               test_all, 0)
                    else:
                        _resolve(cows, link2, segments, live, margin, parent, members,
                                 groups[g], groups[h], group_boxes[g], group_boxes[h],
                                 ranges, boxes, poly)


@njit(cache=True)
def main_group(cows: np.ndarray, link: float, segments: np.ndarray, member: np.ndarray) -> int:
    """Mark in ``member`` (m,) the cows of the largest single-linkage group; return how many
    cows are apart from it (see the module's docs). Ties go to the group of the lowest cow.

    ``segments`` (k, 4) are the fences that hold, ``(ax, ay, bx, by)`` each (centre lines: a
    cow's body keeps its centre off a fence, so a link that crosses one crosses its line);
    none in paper mode.

    The groups are those of the pair loop it replaced (every pair closer than ``link`` and
    crossing no fence; ``tools/shared/split_reference.py`` keeps it, ``tests/test_split.py``
    compares) to the bit, in about O(m) time instead of O(m^2): the metric runs at every
    recorded step, and a video records every step. The cows are put on a grid of cells of side
    ``link / sqrt(2)``, so all pairs of a cell are links (a clique) unless a fence meets the
    cell; then the cows on each side of every fence meeting it are. Groups of cells up to two
    apart are compared by :func:`_resolve`, whose bounding-box and hull tests settle most
    pairs of groups at once; the fence test is left to each pair only near where a fence ends
    or bends, and for the rare cow within rounding of a fence's line. Positions must be
    finite (a simulation faults before a state that is not).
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
    contact mode (the map's :class:`~herdphys.model.mapgeometry.Fences`), none in paper
    mode."""
    if not world.enforces_fences:
        return np.zeros((0, 4), dtype=np.float64)
    return Fences.from_world(world).segments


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
