"""Rendering options shared by ``run``, ``render`` and the live window (no pygame imported here).

A frame's size is kept to multiples of 16 (what H.264 encoders and players handle without
padding); when only a width is given, or none, the height follows the world's aspect ratio.
"""

from __future__ import annotations

import argparse
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from herdphys.schema.errors import UsageError

if TYPE_CHECKING:
    pass

DEFAULT_BOX = (1280, 864)
"""The default frame fits inside this box (the paper's 600 m x 400 m map fills it exactly)."""
DEFAULT_GIF_WIDTH = 640
DEFAULT_FPS = 30.0
DEFAULT_GIF_FPS = 15.0
DEFAULT_SPEED = 300.0
"""Sim seconds per video second: one recorded row (10 steps of 1 s) per frame at 30 fps."""
VIDEO_SUFFIXES = (".mp4", ".gif")
MAX_SIDE = 8192
MAX_GIF_FPS = 50.0
"""GIF delays are whole centiseconds and players stretch delays under 2 cs."""


@dataclass(frozen=True)
class RenderOptions:
    """What the user asked for; ``size`` is (width, height), (width, None) or None."""

    size: tuple[int, int | None] | None = None
    fps: float | None = None
    speed: float = DEFAULT_SPEED
    frames_every: int = 1
    """``--every K``: the frame folder keeps every K-th video frame (and the last)."""

    def fps_for(self, video: Path | None) -> float:
        if self.fps is not None:
            return self.fps
        return DEFAULT_GIF_FPS if video is not None and video.suffix.lower() == ".gif" \
            else DEFAULT_FPS

    def size_request(self, video: Path | None) -> tuple[int, int | None] | None:
        if self.size is None and video is not None and video.suffix.lower() == ".gif":
            return (DEFAULT_GIF_WIDTH, None)
        return self.size


def round16(x: float) -> int:
    """Nearest multiple of 16 (halves round up), at least 16."""
    return max(16, math.floor(x / 16.0 + 0.5) * 16)


def parse_size(text: str) -> tuple[int, int | None]:
    """``1280x864`` or ``1280`` (height from the world's aspect ratio)."""
    match = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+)\s*)?", text)
    if match is None:
        raise argparse.ArgumentTypeError(f"'{text}' is not WIDTHxHEIGHT or WIDTH (pixels)")
    width = int(match.group(1))
    height = int(match.group(2)) if match.group(2) else None
    for side in (width, height):
        if side is not None and not 16 <= side <= MAX_SIDE:
            raise argparse.ArgumentTypeError(f"'{text}': each side must be 16..{MAX_SIDE} px")
    return width, height


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' must be a positive number")
    return value


def _whole(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"'{text}' must be a whole number >= 1")
    return value


def add_view_arguments(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    parser.add_argument("--size", type=parse_size, default=None, metavar="WxH",
                        help="frame size in pixels, WIDTHxHEIGHT or WIDTH (height from the "
                             "map), kept to multiples of 16 (default fits 1280x864; "
                             f"{DEFAULT_GIF_WIDTH} wide for GIF)")
    parser.add_argument("--fps", type=_positive, default=None,
                        help=f"video frames per second (default {DEFAULT_FPS:g}; "
                             f"{DEFAULT_GIF_FPS:g} for GIF)")
    parser.add_argument("--speed", type=_positive, default=DEFAULT_SPEED, metavar="S",
                        help="playback speed: sim seconds per video (or window) second "
                             f"(default {DEFAULT_SPEED:g})")


def add_output_arguments(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    parser.add_argument("--video", type=Path, default=None, metavar="FILE",
                        help="write a video of the run: .mp4 (H.264) or .gif")
    parser.add_argument("--frames", type=Path, default=None, metavar="DIR",
                        help="write every video frame as DIR/frame_000000.png, ...")
    parser.add_argument("--every", type=_whole, default=1, metavar="K",
                        help="with --frames: write only every K-th frame (and the last), "
                             "numbered on from frame_000000.png")


def add_render_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``run`` command's video, frame and view options, in their own help group."""
    group = parser.add_argument_group("video and frames")
    add_output_arguments(group)
    add_view_arguments(group)


def options_from_args(args: argparse.Namespace) -> RenderOptions:
    every = getattr(args, "every", 1)
    options = RenderOptions(size=args.size, fps=args.fps, speed=args.speed, frames_every=every)
    if every != 1 and getattr(args, "frames", None) is None:
        raise UsageError(f"--every {every}: thins the frames of --frames DIR, which is not "
                         "given (a video's frames are set by --fps and --speed)")
    video = getattr(args, "video", None)
    if video is not None:
        check_video_suffix(video)
        if video.suffix.lower() == ".gif" and options.fps_for(video) > MAX_GIF_FPS:
            raise UsageError(f"--fps {options.fps_for(video):g}: a GIF plays at most "
                             f"{MAX_GIF_FPS:g} frames per second")
    return options


def check_video_suffix(path: Path) -> None:
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        shown = path.suffix or "no extension"
        raise UsageError(f"--video {path}: unsupported format ({shown}); use .mp4 or .gif")
