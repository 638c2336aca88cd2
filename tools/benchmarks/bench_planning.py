"""Planning time and robustness on generated maps: the visibility-graph libraries and RRT*.

    python tools/benchmarks/bench_planning.py [--maps 30] [--regions 4] [--fences] [--size 600x400]
                                   [--rrt-star]

On the free space of each generated map (``herdphys map random --seed 0..N-1``, contact mode
so fences count), it finds the shortest path two ways and compares them:

* ``extremitypathfinder``: that library's visibility graph over the free space's
  extremities, then A*;
* ``shapely + networkx`` (what :mod:`herdphys.planning.visibility` uses): each candidate edge
  between two reflex vertices kept when it is tangent at both ends and shapely says the free
  space covers it, then networkx's A*.

It prints, per approach, the median and largest time, how often it failed (an exception or
no path where one exists), and how far its path length is from the other's. With
``--rrt-star`` it also runs OMPL's RRT* (the option ``method: rrt_star``) and reports its time
and its length over the shortest. Last, the whole ``plan_path`` (the default method with
corner rounding and clearance measurement), as the loader runs it, and the time to generate
a map (candidates drawn until one is solvable in both modes).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

from shapely.geometry import LineString, Polygon
from shapely.geometry.polygon import orient

from herdphys.io.loading import parse_world
from herdphys.io.maps import MapOptions, parse_size, random_map
from herdphys.planning import herd_start_centre, plan_path, resolved_path_plan
from herdphys.planning import obstacles as obs
from herdphys.planning.sampling import available as ompl_available
from herdphys.planning.sampling import rrt_star_path
from herdphys.planning.visibility import ring_coordinates, shortest_path


def extremity_shortest_path(piece: Polygon, start: Sequence[float], goal: Sequence[float]
                            ) -> list[tuple[float, float]] | None:
    """The shortest path with extremitypathfinder's visibility graph and A*."""
    from extremitypathfinder import PolygonEnvironment

    piece = orient(piece, sign=1.0)   # exterior counter-clockwise, holes clockwise
    env = PolygonEnvironment()
    holes = [ring_coordinates(h.coords) for h in piece.interiors]
    env.store(ring_coordinates(piece.exterior.coords), [h for h in holes if len(h) >= 3])
    path, _ = env.find_shortest_path(tuple(map(float, start)), tuple(map(float, goal)),
                                     verify=False)
    if not path:
        return None
    return [(float(x), float(y)) for x, y in path]


def length(points: Sequence[Sequence[float]] | None) -> float:
    if not points:
        return math.nan
    return float(LineString(points).length)


def timed(fn: Callable[[], Any]) -> tuple[Any, float, str | None]:
    began = time.perf_counter()
    try:
        out = fn()
    except Exception as exc:        # counting failures is the point of the benchmark
        return None, time.perf_counter() - began, f"{type(exc).__name__}: {exc}"
    return out, time.perf_counter() - began, None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=30)
    parser.add_argument("--regions", type=int, default=4)
    parser.add_argument("--fences", action="store_true")
    parser.add_argument("--size", default="600x400", metavar="WxH")
    parser.add_argument("--rrt-star", action="store_true")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    options = {"regions": args.regions, "fences": args.fences, "width": width,
               "height": height}

    names = ["extremitypathfinder", "shapely+networkx"]
    if args.rrt_star:
        names.append("rrt_star")
    times: dict[str, list[float]] = {k: [] for k in [*names, "plan_path"]}
    failures: dict[str, int] = dict.fromkeys(names, 0)
    ratios: dict[str, list[float]] = {k: [] for k in names}
    vertices = []
    generation: list[float] = []
    attempts: list[int] = []
    # Warm up the compiled parts so that the first map does not carry their start-up.
    warm = random_map(MapOptions(seed=10_000, **options))
    plan_path(parse_world({**warm.raw, "physics": {"collisions": True}}, "warm", plan=False))
    for seed in range(args.maps):
        began = time.perf_counter()
        made = random_map(MapOptions(seed=seed, **options))
        generation.append(time.perf_counter() - began)
        attempts.append(made.attempts)
        world = parse_world({**made.raw, "physics": {"collisions": True}}, "bench", plan=False)
        spec, _ = resolved_path_plan(world)
        assert spec.clearance is not None and spec.fence_clearance is not None
        assert world.goal is not None
        start, goal = herd_start_centre(world), tuple(world.goal.center)
        field = obs.Obstacles.from_world(world)
        piece = obs.component_with(field.free_space(spec.clearance, spec.fence_clearance),
                                   start)
        assert piece is not None
        vertices.append(len(piece.exterior.coords) + sum(len(r.coords) for r in piece.interiors))
        found: dict[str, float] = {}
        runs: dict[str, Callable[[], Any]] = {
            "extremitypathfinder": lambda p=piece, s=start, g=goal:
                extremity_shortest_path(p, s, g),
            "shapely+networkx": lambda p=piece, s=start, g=goal: shortest_path(p, s, g),
        }
        if args.rrt_star:
            runs["rrt_star"] = lambda p=piece, s=start, g=goal, w=world: rrt_star_path(
                p, s, g, 5000, w.seed)
        for name in names:
            out, seconds, error = timed(runs[name])
            times[name].append(seconds)
            if error is not None or not out:
                failures[name] += 1
                print(f"seed {seed}: {name} failed: {error or 'no path'}")
                continue
            found[name] = length(out)
        best = min((found[k] for k in names[:2] if k in found), default=math.nan)
        for name, value in found.items():
            ratios[name].append(value / best)
        _, seconds, _ = timed(lambda w=world: plan_path(w))
        times["plan_path"].append(seconds)

    print(f"{args.maps} maps of {args.size} m, {args.regions} regions, "
          f"fences {'on' if args.fences else 'off'}, "
          f"contact mode; free-space vertices median {statistics.median(vertices):.0f}, "
          f"max {max(vertices)}")
    print(f"{'approach':22} {'median s':>9} {'max s':>7} {'failed':>7} "
          f"{'length / shortest (median, max)':>32}")
    for name in [*names, "plan_path"]:
        t = times[name]
        r = ratios.get(name, [])
        spread = (f"{statistics.median(r):.4f}, {max(r):.4f}" if r else "-")
        print(f"{name:22} {statistics.median(t):9.3f} {max(t):7.3f} "
              f"{failures.get(name, 0):7d} {spread:>32}")
    print(f"generating a map (herdphys.io.maps.random_map): median "
          f"{statistics.median(generation):.2f} s, max {max(generation):.2f} s; "
          f"candidates drawn: median "
          f"{statistics.median(attempts):.0f}, max {max(attempts)}")
    if args.rrt_star and not ompl_available():
        print("(OMPL is not installed: pip install 'ompl>=2.0,<3')")


if __name__ == "__main__":
    main()
