"""The live window: watch a run while it simulates (``herdphys WORLD`` without ``--headless``).

It is a run observer: every recorded row is drawn (at most 60 times a wall-clock second) and
playback is held to ``speed`` sim seconds per wall second, or runs as fast as the simulation
can when that is slower. Keys:

    space      pause / resume
    .          step one recorded row (pauses first)
    + / -      double / halve the speed
    q, Esc     quit: the run stops and its folder is still written (``end_reason: stopped``)

Closing the window is the same as ``q``. When the run ends by itself the window stays on its
last frame until closed (not under SDL's dummy driver, where nobody is watching).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from herdphys.render._pygame import pygame
from herdphys.render.options import RenderOptions
from herdphys.render.scene import Scene
from herdphys.render.timeline import Frame, History, frame_from_row
from herdphys.render.view import frame_size, world_extent
from herdphys.schema.rows import Row
from herdphys.schema.world import World

MAX_FPS = 60.0
MIN_SPEED, MAX_SPEED = 1 / 64, 2.0**20
FIT_DESKTOP = 0.9
"""A window without ``--size`` is at most this share of the desktop."""
PAUSED = "paused · space resumes · . steps"

_QUIT_KEYS = {pygame.K_q, pygame.K_ESCAPE}
_FASTER_KEYS = {pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS}
_SLOWER_KEYS = {pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_UNDERSCORE}
_STEP_KEYS = {pygame.K_PERIOD, pygame.K_KP_PERIOD}


class LiveWindow:
    """A window that plays the run as it simulates; returns False to stop the run on quit."""

    def __init__(self, world: World, options: RenderOptions | None = None,
                 clock: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        options = options or RenderOptions()
        pygame.display.init()
        pygame.font.init()
        size = frame_size(world_extent(world), options.size)
        if options.size is None:
            size = self._fit_desktop(world, size)
        self.screen = pygame.display.set_mode(size)
        pygame.display.set_caption(f"herdphys · {world.name}")
        self.speed = options.speed
        self.scene = Scene(world, size, speed=self.speed)
        self.history = History()
        self.paused = False
        self.quit = False
        self.frames_drawn = 0
        self._clock = clock
        self._sleep = sleep
        self._pending: deque[Any] = deque()
        self._ref: tuple[float, float] | None = None  # (wall time, sim time) in step
        self._last_draw = -math.inf
        self._interrupted = False
        self._closed = False
        self._last_frame: Frame | None = None

    @staticmethod
    def _fit_desktop(world: World, size: tuple[int, int]) -> tuple[int, int]:
        try:
            desk_w, desk_h = pygame.display.get_desktop_sizes()[0]
        except (pygame.error, IndexError):
            return size
        shrink = min(1.0, FIT_DESKTOP * desk_w / size[0], FIT_DESKTOP * desk_h / size[1])
        if shrink >= 1.0:
            return size
        return frame_size(world_extent(world), (max(16, int(size[0] * shrink) // 16 * 16),
                                                None))

    # -- the observer -----------------------------------------------------------------------

    def __call__(self, row: Row, sim: Any = None) -> bool:
        try:
            return self._show(row)
        except KeyboardInterrupt:
            self._interrupted = True
            raise

    def _show(self, row: Row) -> bool:
        frame = frame_from_row(row, self.history)
        self._last_frame = frame
        t = frame.t
        self._handle_pending(block=False)
        if self.quit:
            return False
        if not self.paused:
            self._wait_until(t)
            if self.quit:
                return False
        if self.paused:
            self._draw(frame)
            return self._paused_loop()
        if self._clock() - self._last_draw >= 1.0 / MAX_FPS:
            self._draw(frame)
        return True

    def _wait_until(self, t: float) -> None:
        """Hold playback to ``speed``; keep reading keys while waiting."""
        now = self._clock()
        if self._ref is None:
            self._ref = (now, t)
        target = self._ref[0] + (t - self._ref[1]) / self.speed
        if now - target > 0.25:  # the simulation is slower than the speed asked: don't catch up
            self._ref = (now, t)
            return
        while (left := target - self._clock()) > 0 and not self.paused and not self.quit:
            self._sleep(min(left, 0.02))
            self._handle_pending(block=False)
            if self._ref is None:  # the speed changed: re-anchor at this row
                self._ref = (self._clock(), t)
                target = self._ref[0]

    def _paused_loop(self) -> bool:
        """Wait while paused; True to go on by one row (step or resume), False to quit."""
        while self.paused and not self.quit:
            if self._handle_pending(block=True) == "step":
                return True
        return not self.quit

    def _draw(self, frame: Frame, status: str | None = None) -> None:
        self.scene.speed = self.speed
        self.scene.status = status or (PAUSED if self.paused else None)
        self.screen.blit(self.scene.draw(frame), (0, 0))
        pygame.display.flip()
        self.frames_drawn += 1
        self._last_draw = self._clock()

    # -- keys -------------------------------------------------------------------------------

    def _handle_pending(self, block: bool) -> str | None:
        """Apply queued events in order; returns "step" when one asks to step.

        While paused, only the paused loop (``block``) takes events, so that keys queued
        together (pause, step, step, quit) act one row at a time. With ``block``, waits up to
        0.1 s for an event when none is queued.
        """
        self._pending.extend(pygame.event.get())
        if block and not self._pending:
            event = pygame.event.wait(100)
            if event.type != pygame.NOEVENT:
                self._pending.append(event)
        while self._pending and not self.quit:
            if self.paused and not block:
                return None
            if self._apply(self._pending.popleft()) == "step":
                return "step"
        return None

    def _apply(self, event: Any) -> str | None:
        if event.type == pygame.QUIT:
            self.quit = True
            return "quit"
        if event.type != pygame.KEYDOWN:
            return None
        key = event.key
        if key in _QUIT_KEYS:
            self.quit = True
            return "quit"
        if key == pygame.K_SPACE:
            self.paused = not self.paused
            self._ref = None
            return "pause" if self.paused else "resume"
        if key in _STEP_KEYS:
            if not self.paused:
                self.paused = True
                self._ref = None
                return "pause"
            return "step"
        if key in _FASTER_KEYS or getattr(event, "unicode", "") == "+":
            self.speed = min(MAX_SPEED, self.speed * 2)
            self._ref = None
        elif key in _SLOWER_KEYS:
            self.speed = max(MIN_SPEED, self.speed / 2)
            self._ref = None
        return None

    # -- the end ----------------------------------------------------------------------------

    def close(self) -> None:
        """Keep the last frame up until the window is closed, then close it."""
        if self._closed:
            return
        self._closed = True
        try:
            if self._last_frame is not None and not self.quit and not self._interrupted:
                self._draw(self._last_frame, "run finished · q closes")
                while not self.quit and pygame.display.get_driver() != "dummy":
                    self._handle_pending(block=True)
        except KeyboardInterrupt:
            pass
        finally:
            pygame.display.quit()
