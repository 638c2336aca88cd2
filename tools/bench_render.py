"""Frames per second of drawing and of drawing plus encoding, at 1280x864 by default.

    python tools/bench_render.py [--world worlds/paper-fixed-gain.yaml] [--size 1280x864]
                                 [--frames 600] [--repeat 3] [--formats draw mp4 gif]

The world is simulated once (not timed); its rows then go through the same path as
``herdphys render``: the timeline, the scene's drawing, and the encoder, one frame at a time
(the MP4 encoder is the ffmpeg of the imageio-ffmpeg wheel, running in its own process). "draw"
is the drawing alone. Each format is timed ``--repeat`` times; the best and the median are
printed with the command line that produced them.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from herdphys.render import use_dummy_drivers

use_dummy_drivers()

from herdphys.loading import load_world  # noqa: E402  (SDL's drivers are chosen first)
from herdphys.render.movie import Movie  # noqa: E402
from herdphys.render.options import RenderOptions, parse_size  # noqa: E402
from herdphys.render.scene import Scene  # noqa: E402
from herdphys.render.timeline import Timeline  # noqa: E402
from herdphys.rows import rows_of  # noqa: E402
from herdphys.run import run_world  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def simulate(world_path: Path, frames: int, speed: float, fps: float) -> tuple[object, list]:
    """The world's rows for at least ``frames`` frames (the run is cut short to that)."""
    seconds = frames * speed / fps
    world = load_world(world_path, [f"time.duration={seconds + 10}", "goal=null"])
    result = run_world(world, str(world_path))
    assert result.recorder is not None
    return world, list(rows_of(result.recorder.arrays()))


def time_draw(world: object, rows: list, size: tuple[int, int], frames: int, fps: float,
              speed: float) -> tuple[float, int]:
    scene = Scene(world, size, speed=speed)  # type: ignore[arg-type]
    timeline = Timeline(fps, speed)
    done = 0
    start = time.perf_counter()
    for row in rows:
        for frame in timeline.push(row):
            scene.draw(frame)
            done += 1
            if done == frames:
                return time.perf_counter() - start, done
    return time.perf_counter() - start, done


def time_encode(world: object, rows: list, size: tuple[int, int], frames: int, fps: float,
                speed: float, suffix: str, folder: Path) -> tuple[float, int]:
    path = folder / f"bench{suffix}"
    options = RenderOptions(size=size, fps=fps, speed=speed)
    start = time.perf_counter()
    movie = Movie(world, path, None, options, force=True)  # type: ignore[arg-type]
    for row in rows:
        movie(row)
        if movie.frames >= frames:
            break
    movie.close()
    elapsed = time.perf_counter() - start
    path.unlink()
    return elapsed, movie.frames


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=Path, default=ROOT / "worlds" / "paper-fixed-gain.yaml")
    parser.add_argument("--size", type=parse_size, default=(1280, 864))
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--speed", type=float, default=300.0)
    parser.add_argument("--formats", nargs="+", default=["draw", "mp4"],
                        choices=["draw", "mp4", "gif"])
    args = parser.parse_args()
    width, height = args.size
    size = (width, height if height is not None else round(width * 27 / 40))

    world, rows = simulate(args.world, args.frames, args.speed, args.fps)
    print(f"command: python {' '.join(sys.argv)}")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"world {args.world.name}, {size[0]}x{size[1]}, {args.frames} frames per trial, "
          f"best and median of {args.repeat}")
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in args.formats:
            rates = []
            for _ in range(args.repeat):
                if fmt == "draw":
                    elapsed, n = time_draw(world, rows, size, args.frames, args.fps, args.speed)
                else:
                    elapsed, n = time_encode(world, rows, size, args.frames, args.fps,
                                             args.speed, f".{fmt}", Path(tmp))
                rates.append(n / elapsed)
            label = "draw only" if fmt == "draw" else f"draw + {fmt}"
            print(f"{label:<12} best {max(rates):7.1f} frames/s   median "
                  f"{statistics.median(rates):7.1f} frames/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
