"""Where frames go: MP4 (H.264 through imageio-ffmpeg), GIF (Pillow) and PNG files.

Every sink takes frames one at a time and keeps none of them: the MP4 goes down a pipe to the
ffmpeg that ships inside the imageio-ffmpeg wheel, the GIF is written frame by frame, PNGs one
file each. A video is written under a hidden temporary name beside its target and renamed only
when complete, so a file with the asked-for name is always a whole video; an interrupted or
failed write leaves nothing behind. Paths are checked when a sink is made, before any
simulating, and the encoder starts with the first frame.
"""

from __future__ import annotations

import atexit
import contextlib
import fcntl
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from herdphys.render._pygame import pygame
from herdphys.schema.errors import UsageError

MP4_PRESET = "ultrafast"
MP4_CRF = 20
"""x264 quality (lower is better); the flat colours of a map compress well at this setting."""
PNG_COMPRESSION = 1
"""zlib level for frame PNGs: a little larger than level 6, several times faster to write."""


class FrameSink(Protocol):
    path: Path
    frames: int

    def write(self, surface: pygame.Surface) -> None: ...

    def close(self) -> None: ...

    def abort(self) -> None: ...


def surface_buffer(surface: pygame.Surface) -> tuple[Any, str]:
    """The pixels and their ffmpeg pixel format, with as little copying as can be.

    A 32-bit surface with SDL's usual masks is, in memory, B G R x on a little-endian machine:
    its raw buffer is handed over as it is (drop the view before drawing again: it locks the
    surface). Anything else is copied out as RGB.
    """
    w = surface.get_width()
    masks = surface.get_masks()[:3]
    if (surface.get_bitsize() == 32 and masks == (0xFF0000, 0xFF00, 0xFF)
            and sys.byteorder == "little" and surface.get_pitch() == 4 * w):
        return surface.get_view("0"), "bgr0"
    return pygame.image.tobytes(surface, "RGB"), "rgb24"


def surface_bytes(surface: pygame.Surface) -> tuple[bytes, str]:
    """Like :func:`surface_buffer`, as a copy."""
    view, pix_fmt = surface_buffer(surface)
    data = bytes(view)
    del view
    return data, pix_fmt


def check_output_file(path: Path, force: bool, flag: str = "--video") -> None:
    if path.is_dir():
        raise UsageError(f"{flag} {path}: is a folder")
    if path.exists() and not force:
        raise UsageError(f"{flag} {path}: exists (use --force to overwrite)")
    if not path.parent.exists():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"{flag} {path}: cannot create folder: {exc.strerror}") from None
    if not os.access(path.parent, os.W_OK):
        raise UsageError(f"{flag} {path}: folder is not writable")


def _temp_name(path: Path) -> Path:
    """Hidden, beside the target, same extension (ffmpeg picks the container by it)."""
    return path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")


class _FileSink:
    """Temporary file, rename on close, delete on abort (also at exit if never closed)."""

    def __init__(self, path: Path, force: bool) -> None:
        check_output_file(path, force)
        self.path = path
        self.tmp = _temp_name(path)
        self.frames = 0
        self._open = False
        atexit.register(self.abort)

    def _finish(self) -> None:
        os.replace(self.tmp, self.path)
        atexit.unregister(self.abort)

    def abort(self) -> None:
        self._open = False
        self.tmp.unlink(missing_ok=True)
        atexit.unregister(self.abort)


class Mp4Sink(_FileSink):
    """H.264 in MP4 (yuv420p, so every player plays it), by the ffmpeg in imageio-ffmpeg.

    ffmpeg runs as its own process (the encoding overlaps the drawing) in its own session, so
    a Ctrl-C meant for the run does not kill it before the frames so far are written. Its pipe
    is widened to 1 MiB where Linux allows: a 1280x864 frame is 4.4 MB, and at the default
    64 KiB the pipe alone costs more than drawing the frame.
    """

    def __init__(self, path: Path, size: tuple[int, int], fps: float, force: bool) -> None:
        super().__init__(path, force)
        if size[0] % 16 or size[1] % 16:
            raise UsageError(f"frame size {size[0]}x{size[1]}: must be multiples of 16")
        self.size = size
        self.fps = fps
        self._proc: subprocess.Popen[bytes] | None = None
        self._log: Any = None

    def _start(self, pix_fmt: str) -> None:
        import imageio_ffmpeg  # type: ignore[import-untyped]

        w, h = self.size
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-y", "-loglevel", "error",
               "-f", "rawvideo", "-pix_fmt", pix_fmt, "-s", f"{w}x{h}", "-r", f"{self.fps:g}",
               "-i", "pipe:0", "-an", "-c:v", "libx264", "-preset", MP4_PRESET,
               "-crf", str(MP4_CRF), "-pix_fmt", "yuv420p", "-movflags", "+faststart",
               "-f", "mp4", str(self.tmp)]
        self._log = tempfile.TemporaryFile()  # noqa: SIM115  (ffmpeg's messages, kept to the end)
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                      stderr=self._log, start_new_session=True)
        self._open = True
        assert self._proc.stdin is not None
        with contextlib.suppress(AttributeError, OSError):
            fcntl.fcntl(self._proc.stdin.fileno(), fcntl.F_SETPIPE_SZ, 1 << 20)

    def write(self, surface: pygame.Surface) -> None:
        view, pix_fmt = surface_buffer(surface)
        if self._proc is None:
            self._start(pix_fmt)
        assert self._proc is not None and self._proc.stdin is not None
        try:
            self._proc.stdin.write(view)
        except BrokenPipeError:
            raise RuntimeError(f"ffmpeg stopped: {self._ffmpeg_says()}") from None
        finally:
            del view  # the surface stays locked while a view of it lives
        self.frames += 1

    def _ffmpeg_says(self) -> str:
        """ffmpeg's last line of complaint (it runs with ``-loglevel error``)."""
        if self._proc is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._proc.wait(timeout=10)
        if self._log is None:
            return "no message"
        self._log.seek(0)
        text = self._log.read().decode("utf-8", "replace").strip()
        return text.splitlines()[-1] if text else "no message"

    def close(self) -> None:
        proc = self._proc
        if proc is None:
            return
        assert proc.stdin is not None
        with contextlib.suppress(BrokenPipeError):
            proc.stdin.close()
        code = proc.wait()
        if code != 0:
            message = self._ffmpeg_says()
            self.abort()
            raise RuntimeError(f"ffmpeg failed: {message}")
        self._proc = None
        self._open = False
        self._log.close()
        self._finish()

    def abort(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            with contextlib.suppress(Exception):
                if proc.stdin is not None:
                    proc.stdin.close()
            with contextlib.suppress(Exception):
                proc.kill()
                proc.wait(timeout=10)
        if self._log is not None:
            self._log.close()
            self._log = None
        super().abort()


class GifSink(_FileSink):
    """An animated GIF written frame by frame with one fixed palette.

    The palette is the first frame's 240 most telling colours plus ``reserved`` ones (colours
    that appear later, such as a cow inside a danger region). After the first frame only the
    rectangle that changed is stored, which keeps a GIF of a mostly still map small. Delays are
    whole centiseconds, spread so that the average rate is ``fps``.
    """

    def __init__(self, path: Path, size: tuple[int, int], fps: float, force: bool,
                 reserved: list[tuple[int, int, int]] | None = None) -> None:
        super().__init__(path, force)
        self.size = size
        self.fps = fps
        self.reserved = list(dict.fromkeys(reserved or []))[:16]
        self._fh: Any = None
        self._palette: Any = None
        self._prev: np.ndarray | None = None

    def _start(self, first: Any) -> None:
        from PIL import Image

        fixed = first.quantize(colors=256 - len(self.reserved), method=Image.Quantize.MEDIANCUT,
                               dither=Image.Dither.NONE)
        colours = (fixed.getpalette() or [])[: 3 * (256 - len(self.reserved))]
        colours += [c for rgb in self.reserved for c in rgb]
        colours += [0] * (768 - len(colours))
        self._palette = Image.new("P", (1, 1))
        self._palette.putpalette(colours)
        w, h = self.size
        self._fh = open(self.tmp, "wb")  # noqa: SIM115  (held open across frames)
        self._open = True
        self._fh.write(b"GIF89a" + w.to_bytes(2, "little") + h.to_bytes(2, "little")
                       + bytes([0xF7, 0, 0]) + bytes(colours)
                       # loop forever (NETSCAPE2.0 application extension)
                       + b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")

    def write(self, surface: pygame.Surface) -> None:
        from PIL import GifImagePlugin, Image

        data, pix_fmt = surface_bytes(surface)
        raw = "BGRX" if pix_fmt == "bgr0" else "RGB"
        image = Image.frombuffer("RGB", self.size, data, "raw", raw, 0, 1)
        if self._fh is None:
            self._start(image)
        indexed = image.quantize(palette=self._palette, dither=Image.Dither.NONE)
        pixels = np.asarray(indexed)
        box = (0, 0, self.size[0], self.size[1])
        if self._prev is not None:
            changed = pixels != self._prev
            if changed.any():
                rows = np.flatnonzero(changed.any(axis=1))
                cols = np.flatnonzero(changed.any(axis=0))
                box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
            else:
                box = (0, 0, 1, 1)
        self._prev = pixels
        cs_end = round((self.frames + 1) * 100 / self.fps)
        delay = cs_end - round(self.frames * 100 / self.fps)
        # Graphic control extension: disposal 1 (keep the previous frame under this one).
        self._fh.write(b"!\xf9\x04\x04" + delay.to_bytes(2, "little") + b"\x00\x00")
        part = indexed.crop(box)
        part.putpalette(self._palette.getpalette())
        for chunk in GifImagePlugin.getdata(part, offset=box[:2]):
            self._fh.write(chunk)
        self.frames += 1

    def close(self) -> None:
        if self._fh is None:
            return
        self._fh.write(b";")
        self._fh.close()
        self._fh = None
        self._open = False
        self._finish()

    def abort(self) -> None:
        fh, self._fh = self._fh, None
        if fh is not None:
            fh.close()
        super().abort()


class PngFrames:
    """``DIR/frame_000000.png``, ... one file per frame, each written whole then renamed."""

    def __init__(self, folder: Path, force: bool) -> None:
        if folder.exists() and not folder.is_dir():
            raise UsageError(f"--frames {folder}: exists and is not a folder")
        old = sorted(folder.glob("frame_*.png")) if folder.is_dir() else []
        if old and not force:
            raise UsageError(f"--frames {folder}: holds frames already (use --force to replace)")
        self.path = folder
        self.frames = 0
        self._old = old

    def write(self, surface: pygame.Surface) -> None:
        from PIL import Image

        if self.frames == 0:
            self.path.mkdir(parents=True, exist_ok=True)
            for old in self._old:
                old.unlink(missing_ok=True)
        data, pix_fmt = surface_bytes(surface)
        raw = "BGRX" if pix_fmt == "bgr0" else "RGB"
        image = Image.frombuffer("RGB", surface.get_size(), data, "raw", raw, 0, 1)
        final = self.path / f"frame_{self.frames:06d}.png"
        tmp = self.path / f".frame_{self.frames:06d}.partial.png"
        image.save(tmp, format="PNG", compress_level=PNG_COMPRESSION)
        os.replace(tmp, final)
        self.frames += 1

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass


def open_video(path: Path, size: tuple[int, int], fps: float, force: bool,
               reserved: list[tuple[int, int, int]] | None = None) -> FrameSink:
    """The sink for a video file, chosen by its extension (.mp4 or .gif)."""
    suffix = path.suffix.lower()
    if suffix == ".mp4":
        return Mp4Sink(path, size, fps, force)
    if suffix == ".gif":
        return GifSink(path, size, fps, force, reserved)
    raise UsageError(f"--video {path}: unsupported format ({suffix or 'no extension'}); "
                     "use .mp4 or .gif")
