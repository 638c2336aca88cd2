"""From recorded rows to video frames: frame k shows sim time ``t0 + k * speed / fps``.

Rows arrive in time order, one at a time, whether from a running simulation (its observers) or
from a saved ``trajectory.npz``; both go through :class:`Timeline`, which is why rendering a
saved run gives the same frames as rendering while it ran. Positions between two recorded rows
are interpolated linearly, so a video can be smoother than the recording; the heads-up values
(gain, counts) are those of the latest row at or before the frame's time. The last frame always
shows the last row, so a video ends on the run's final state.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from herdphys.schema.rows import Row


class History:
    """The herd centre and the leader at every recorded row so far (for the trails)."""

    def __init__(self) -> None:
        self._centers = np.zeros((256, 2))
        self._leaders = np.zeros((256, 2))
        self.count = 0

    def append(self, row: Row) -> None:
        if self.count == len(self._centers):
            self._centers = np.concatenate([self._centers, np.zeros_like(self._centers)])
            self._leaders = np.concatenate([self._leaders, np.zeros_like(self._leaders)])
        self._centers[self.count] = row.herd_center
        if len(row.robots):
            self._leaders[self.count] = row.robots[0]
        self.count += 1

    @property
    def centers(self) -> np.ndarray:
        return self._centers[: self.count]

    @property
    def leaders(self) -> np.ndarray:
        return self._leaders[: self.count]


@dataclass(frozen=True)
class Frame:
    """What one picture shows. Trails run through ``history`` rows ``[0, trail)`` to the head
    (this frame's herd centre and leader)."""

    index: int
    t: float
    cows: np.ndarray
    robots: np.ndarray
    herd_center: np.ndarray
    row: Row
    history: History
    trail: int
    headings: np.ndarray | None = None
    """The robots' headings (rad; NaN for holonomic robots), interpolated like positions."""


class Timeline:
    """Turns rows into frames at a fixed rate: :meth:`push` each row, then :meth:`finish`.

    ``start`` and ``end`` (sim seconds) keep the frames to a part of the run; the rows before
    ``start`` still draw the trails.
    """

    def __init__(self, fps: float, speed: float, start: float | None = None,
                 end: float | None = None) -> None:
        self.frame_dt = speed / fps
        self.start = start
        self.end = end
        self.history = History()
        self._prev: Row | None = None
        self._t0 = 0.0
        self._next = 0
        self._last_shown = -np.inf

    def push(self, row: Row) -> Iterator[Frame]:
        """The frames whose time falls after the previous row, up to and including this one."""
        t = row.t
        prev = self._prev
        if prev is not None and t <= prev.t:
            return
        if prev is None:
            self._t0 = t if self.start is None else max(t, self.start)
        i = self.history.count
        self.history.append(row)
        self._prev = row
        end = t if self.end is None else min(t, self.end)
        taus: list[float] = []
        while (tau := self._t0 + self._next * self.frame_dt) <= end:
            taus.append(tau)
            self._next += 1
        if self.end is not None and t >= self.end and self._t0 <= self.end and (
                not taus or taus[-1] < self.end) and self._last_shown < self.end:
            taus.append(self.end)  # the last frame of a part is its end
            self._next += 1
        for k, tau in enumerate(taus, start=self._next - len(taus)):
            if prev is None or tau == t:
                yield self._exact(row, tau, i, k)
            else:
                yield self._between(prev, row, tau, i, k)
            self._last_shown = tau

    def done(self, row: Row) -> bool:
        """Whether rows from ``row`` on can no longer add a frame (it is past ``end``)."""
        return self.end is not None and row.t >= self.end

    def finish(self) -> Iterator[Frame]:
        """A last frame at the last row's time, unless the frame rate landed on it (or the
        frames stopped at ``end`` before it)."""
        row = self._prev
        if row is None or (self.end is not None and row.t >= self.end):
            return
        if self._last_shown < row.t and row.t >= self._t0:
            self._next += 1
            yield self._exact(row, row.t, self.history.count - 1, self._next - 1)
            self._last_shown = row.t

    def _exact(self, row: Row, tau: float, i: int, k: int) -> Frame:
        return Frame(k, tau, row.cows, row.robots, row.herd_center, row, self.history, i,
                     row.robot_headings)

    def _between(self, prev: Row, row: Row, tau: float, i: int, k: int) -> Frame:
        t0, t1 = prev.t, row.t
        alpha = (tau - t0) / (t1 - t0)

        def lerp(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            out: np.ndarray = a + alpha * (b - a)
            return out

        return Frame(k, tau, lerp(prev.cows, row.cows), lerp(prev.robots, row.robots),
                     lerp(prev.herd_center, row.herd_center), prev, self.history, i,
                     lerp(prev.robot_headings, row.robot_headings))


def frame_from_row(row: Row, history: History) -> Frame:
    """The frame of one recorded row as it arrives (the live window): ``history`` gains it."""
    i = history.count
    history.append(row)
    return Frame(i, row.t, row.cows, row.robots, row.herd_center, row, history, i,
                 row.robot_headings)


def frame_count(t0: float, t_end: float, fps: float, speed: float) -> int:
    """How many frames a run from ``t0`` to ``t_end`` renders to (see :class:`Timeline`)."""
    frame_dt = speed / fps
    k = 0
    while t0 + k * frame_dt <= t_end:
        k += 1
    return k + (0 if t0 + (k - 1) * frame_dt == t_end else 1)
