"""Frames per second of drawing and of drawing plus encoding, at 1280x864 by default.

    python tools/benchmarks/bench_render.py [--world worlds/paper-fixed-gain.yaml] [--size 1280x864]
                                 [--frames 600] [--repeat 3] [--formats draw mp4 gif]
    python tools/benchmarks/bench_render.py --cows 30 1000 10000 [--map 3000x2000] [--frames 120]
                                 [--speed 30] [--repeat 3]

The world is simulated once (not timed); its rows then go through the same path as
``herdphys render``: the timeline, the scene's drawing, and the encoder, one frame at a time
(the MP4 encoder is the ffmpeg of the imageio-ffmpeg wheel, running in its own process). "draw"
is the drawing alone. Each format is timed ``--repeat`` times; the best and the median are
printed with the command line that produced them.

With ``--cows``, each herd size is the world with that many cows at the paper's start density
(a disc of 25 m for 30 cows), the approximate herd force, on a ``--map`` large enough that a
cow is narrower than a pixel (3 km x 2 km: 0.6 px at 1280 wide). Its frames are drawn twice in
turn, ``--repeat`` times each: with every cow a disc (the drawing before points existed) and as
the scene draws them (points from ``scene.POINT_HERD`` cows on), in the same process; each
``--formats`` encoder (mp4 by default) is then timed on the frames as drawn now.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from herdphys.render import use_dummy_drivers

use_dummy_drivers()

from herdphys.io.loading import load_world  # noqa: E402  (SDL's drivers are chosen first)
from herdphys.render.movie import Movie  # noqa: E402
from herdphys.render.options import RenderOptions, parse_size  # noqa: E402
from herdphys.render.scene import POINT_HERD, Scene  # noqa: E402
from herdphys.render.timeline import Timeline  # noqa: E402
from herdphys.run import run_world  # noqa: E402
from herdphys.schema.rows import rows_of  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def simulate(world_path: Path, frames: int, speed: float, fps: float,
             overrides: tuple[str, ...] = ()) -> tuple[object, list]:
    """The world's rows for at least ``frames`` frames (the run is cut short to that)."""
    seconds = frames * speed / fps
    world = load_world(world_path, [f"time.duration={seconds + 10}", "goal=null", *overrides])
    result = run_world(world, str(world_path))
    assert result.recorder is not None
    return world, list(rows_of(result.recorder.arrays()))


def herd_overrides(cows: int, map_size: tuple[int, int | None]) -> tuple[str, ...]:
    """``cows`` cows at the paper's start density, the approximate force, on a large map."""
    width, height = map_size
    return (f"herd.count={cows}", f"herd.start.radius={25.0 * math.sqrt(cows / 30.0):.1f}",
            "herd.interaction=approximate", f"map.width={width}",
            f"map.height={height if height is not None else width}")


def time_draw(world: object, rows: list, size: tuple[int, int], frames: int, fps: float,
              speed: float, cows_as_points: bool | None = None) -> tuple[float, int]:
    scene = Scene(world, size, speed=speed,  # type: ignore[arg-type]
                  cows_as_points=cows_as_points)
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
    parser.add_argument("--cows", type=int, nargs="+",
                        help="herd sizes: draw each as discs and as the scene draws them")
    parser.add_argument("--map", type=parse_size, default=(3000, 2000),
                        help="the map with --cows (default 3000x2000 m)")
    args = parser.parse_args()
    width, height = args.size
    size = (width, height if height is not None else round(width * 27 / 40))
    if args.cows:
        return herd_sizes(args, size)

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


def herd_sizes(args: argparse.Namespace, size: tuple[int, int]) -> int:
    """Draw-only frames/s per herd size, with every cow a disc and as the scene draws them."""
    frames = 120 if args.frames == 600 else args.frames   # the default suits 30 cows
    speed = 30.0 if args.speed == 300.0 else args.speed
    print(f"command: python {' '.join(sys.argv)}")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"world {args.world.name} on a {args.map[0]}x{args.map[1]} m map, {size[0]}x{size[1]}, "
          f"{frames} frames per trial at {speed:g}x, best and median of {args.repeat}; "
          f"points from {POINT_HERD} cows")
    encode = [fmt for fmt in args.formats if fmt != "draw"]
    print(f"{'cows':>7}  {'cow px':>6}  {'discs best':>10}  {'median':>7}  {'drawn as':>8}  "
          f"{'best':>7}  {'median':>7}  {'best / discs':>12}"
          + "".join(f"  {'+ ' + fmt + ' best':>11}" for fmt in encode))
    for cows in args.cows:
        world, rows = simulate(args.world, frames, speed, args.fps,
                               herd_overrides(cows, args.map))
        scene = Scene(world, size)  # type: ignore[arg-type]
        drawn = "points" if scene.cows_as_points else "discs"
        rates: dict[bool | None, list[float]] = {False: [], None: []}
        encoded: dict[str, list[float]] = {fmt: [] for fmt in encode}
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(args.repeat):
                for mode, found in rates.items():
                    elapsed, n = time_draw(world, rows, size, frames, args.fps, speed, mode)
                    found.append(n / elapsed)
                for fmt, found in encoded.items():
                    elapsed, n = time_encode(world, rows, size, frames, args.fps, speed,
                                             f".{fmt}", Path(tmp))
                    found.append(n / elapsed)
        discs, now = rates[False], rates[None]
        width = 2.0 * world.herd.radius * scene.view.scale  # type: ignore[attr-defined]
        print(f"{cows:>7}  {width:>6.2f}  {max(discs):>10.1f}  "
              f"{statistics.median(discs):>7.1f}  {drawn:>8}  {max(now):>7.1f}  "
              f"{statistics.median(now):>7.1f}  {max(now) / max(discs):>11.1f}x"
              + "".join(f"  {max(found):>11.1f}" for found in encoded.values()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
