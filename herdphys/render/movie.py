"""Videos and frame folders of runs, during a run (an observer) or from a saved run folder.

Both ways feed recorded rows, in order, through the same :class:`~herdphys.render.timeline.
Timeline` and :class:`~herdphys.render.scene.Scene`, so they give the same pictures bit for bit.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from herdphys.render import style
from herdphys.render.options import RenderOptions
from herdphys.render.scene import Scene
from herdphys.render.timeline import Frame, Timeline
from herdphys.render.video import FrameSink, PngFrames, open_video
from herdphys.render.view import frame_size, world_extent
from herdphys.schema.errors import HerdphysError, UsageError
from herdphys.schema.rows import Row, rows_of
from herdphys.schema.world import World

RESERVED_COLOURS = [style.COW_IN_DANGER, style.COW, style.COW_EVADER, style.LEADER, style.ROBOT,
                    style.HERD_CENTER, style.LEADER_TRAIL, style.DANGER, style.TEXT,
                    style.FIELD_ARROW, (255, 255, 255)]
"""Colours a GIF's palette keeps even if its first frame does not show them."""


class Movie:
    """Renders rows into a video and/or a frame folder. Call it with each row, then
    :meth:`close`; as a run observer it never stops the run.

    An encoder failure (disk full, say) does not stop the simulation either: rendering stops,
    partial files are removed, and :meth:`close` raises the error once the run folder is safe.
    """

    def __init__(self, world: World, video: Path | None = None, frames: Path | None = None,
                 options: RenderOptions | None = None, force: bool = False,
                 announce: bool = False, start: float | None = None,
                 end: float | None = None) -> None:
        if video is None and frames is None:
            raise UsageError("nothing to render: give --video FILE and/or --frames DIR")
        options = options or RenderOptions()
        self.size = frame_size(world_extent(world), options.size_request(video))
        self.fps = options.fps_for(video)
        self.speed = options.speed
        self.sinks: list[FrameSink] = []
        if video is not None:
            self.sinks.append(open_video(video, self.size, self.fps, force, RESERVED_COLOURS))
        self.png: PngFrames | None = None
        if frames is not None:
            self.png = PngFrames(frames, force)
            self.sinks.append(self.png)
        self.every = options.frames_every
        """The frame folder gets frames 0, every, 2 every, ... and the last."""
        self._unwritten: Frame | None = None
        """The latest frame the frame folder skipped (written at the end if it is the last)."""
        self.timeline = Timeline(self.fps, self.speed, start, end)
        self.scene = Scene(world, self.size, speed=self.speed)
        self.frames = 0
        self.on_frame: Callable[[Frame], None] | None = None
        self._error: str | None = None
        self.announce = announce
        """Print :meth:`report` on stdout when closed."""

    def __call__(self, row: Row, sim: Any = None) -> None:
        if self._error is None:
            self._emit(self.timeline.push(row))

    def _emit(self, frames: Iterable[Frame]) -> None:
        try:
            with _interrupt_between_frames():
                for frame in frames:
                    # Every frame is drawn (the trails grow frame by frame), so a frame the
                    # folder keeps is the same picture with or without --every.
                    surface = self.scene.draw(frame)
                    skip = self.png if self.frames % self.every else None
                    for sink in self.sinks:
                        if sink is not skip:
                            sink.write(surface)
                    self._unwritten = frame if skip is not None else None
                    self.frames += 1
                    if self.on_frame is not None:
                        self.on_frame(frame)
        except (OSError, RuntimeError) as exc:
            self._error = str(exc).strip().splitlines()[0] if str(exc).strip() else repr(exc)
            self.abort()
        except Exception:
            self.abort()
            raise

    def close(self) -> None:
        """Render the last frame, finish every file; raises if writing failed on the way."""
        if self._error is None:
            self._emit(self.timeline.finish())
        if self._error is None and self._unwritten is not None and self.png is not None:
            try:   # the frame folder ends on the last frame, as the video does
                self.png.write(self.scene.draw(self._unwritten))
            except OSError as exc:
                self._error = str(exc).strip().splitlines()[0] if str(exc).strip() else repr(exc)
                self.abort()
            self._unwritten = None
        if self._error is None:
            try:
                for sink in self.sinks:
                    sink.close()
            except (OSError, RuntimeError) as exc:
                self._error = str(exc).strip().splitlines()[0]
                self.abort()
        if self._error is not None:
            names = ", ".join(str(s.path) for s in self.sinks)
            raise HerdphysError(f"could not write {names}: {self._error}")
        if self.announce:
            print(self.report())

    def abort(self) -> None:
        for sink in self.sinks:
            sink.abort()

    def report(self) -> str:
        """One line per output, for the terminal."""
        w, h = self.size
        seconds = self.frames / self.fps
        lines = []
        for sink in self.sinks:
            if sink is self.png and self.every > 1:
                lines.append(f"frames  {sink.path}  ({sink.frames} of {self.frames} frames: "
                             f"one in {self.every} and the last, {w}x{h})")
                continue
            frames = f"{self.frames} frame{'' if self.frames == 1 else 's'}"
            lines.append(f"{'frames' if sink is self.png else 'video':<6}  {sink.path}  "
                         f"({frames}, {w}x{h}, {self.fps:g} fps, {seconds:.1f} s "
                         f"at {self.speed:g}x)")
        return "\n".join(lines)


@contextlib.contextmanager
def _interrupt_between_frames() -> Iterator[None]:
    """Hold a Ctrl-C until the frames being written are whole, then raise it.

    A run that is interrupted still writes its folder, and its video then ends with the last
    recorded row; a frame cut off half-way down the encoder's pipe would garble the rest.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield
        return
    caught: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


def render_run(run_dir: Path, video: Path | None, frames: Path | None,
               options: RenderOptions, force: bool = False,
               progress: Callable[[int, int], None] | None = None,
               start: float | None = None, end: float | None = None) -> Movie:
    """Render a saved run folder (its ``world.yaml`` and ``trajectory.npz``) without
    simulating, optionally only sim times ``start`` to ``end``. ``progress`` gets (rows done,
    rows in all)."""
    from herdphys.io.record import read_run_folder

    world, trajectory = read_run_folder(run_dir)
    t = trajectory["t"]
    if start is not None and start > float(t[-1]):
        raise UsageError(f"--start {start:g}: the run ends at t = {float(t[-1]):g} s")
    movie = Movie(world, video, frames, options, force, start=start, end=end)
    total = len(t)
    try:
        for i, row in enumerate(rows_of(trajectory)):
            movie(row)
            if progress is not None:
                progress(i + 1, total)
            if movie.timeline.done(row):
                break
    except BaseException:
        movie.abort()
        raise
    movie.close()
    return movie

