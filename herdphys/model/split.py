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


@njit(cache=True)
def main_group(cows: np.ndarray, link: float, segments: np.ndarray, member: np.ndarray) -> int:
    """Mark in ``member`` (m,) the cows of the largest single-linkage group; return how many
    cows are apart from it (see the module's docs).

    ``segments`` (k, 4) are the fences that hold, ``(ax, ay, bx, by)`` each (centre lines: a
    cow's body keeps its centre off a fence, so a link that crosses one crosses its line);
    none in paper mode. Union-find over the pairs closer than ``link``.
    """
    m = cows.shape[0]
    parent = np.arange(m)
    link2 = link * link
    for i in range(m):
        xi = cows[i, 0]
        yi = cows[i, 1]
        for j in range(i + 1, m):
            dx = cows[j, 0] - xi
            dy = cows[j, 1] - yi
            if dx * dx + dy * dy >= link2:
                continue
            ri = i
            while parent[ri] != ri:           # path halving keeps the trees flat
                parent[ri] = parent[parent[ri]]
                ri = parent[ri]
            rj = j
            while parent[rj] != rj:
                parent[rj] = parent[parent[rj]]
                rj = parent[rj]
            if ri == rj:
                continue
            if segments.shape[0] and _crosses(xi, yi, cows[j, 0], cows[j, 1], segments):
                continue
            parent[max(ri, rj)] = min(ri, rj)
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
