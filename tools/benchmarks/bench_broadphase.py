"""pymunk's broad phase for a large contact-mode herd: the default tree against a spatial hash.

    python tools/benchmarks/bench_broadphase.py [--cows 10000] [--steps 20] [--repeats 3]
                                     [--dims 1.0 1.5 2.25 3.0] [--counts 1 10]

Two herds of ``--cows`` bodies (radius 0.75 m) on the paper world in contact mode, with the
approximate herd force: *spread*, the paper's start density (no body touches another), and
*packed*, a hexagonal lattice of touching bodies that the herd force presses together (about
three contacts a body, every substep). Each runs ``--steps`` full simulation steps (8
substeps each) with the tree, and with ``Space.use_spatial_hash(dim, count)`` for every
``dim`` in ``--dims`` (in body diameters) and ``count`` in ``--counts`` (cells per body), and
with the world key ``physics.broadphase: hash`` (its default cell, 1.5 diameters, and ten
cells a body). Best of ``--repeats``, interleaved so that a neighbour's load falls on all alike.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.engine.substeps import substeps
from herdphys.io.loading import load_world
from herdphys.schema.world import World

ROOT = Path(__file__).resolve().parents[2]
WORLD = ROOT / "worlds" / "paper-fixed-gain.yaml"


def hex_lattice(count: int, spacing: float, center: tuple[float, float]) -> np.ndarray:
    """``count`` points of a hexagonal lattice, nearest to ``center`` first."""
    side = int(math.sqrt(count)) + 4
    i, j = np.meshgrid(np.arange(-side, side + 1), np.arange(-side, side + 1))
    x = (i + 0.5 * (j % 2)) * spacing
    y = j * spacing * math.sqrt(3.0) / 2.0
    points = np.c_[x.ravel(), y.ravel()]
    nearest = np.argsort(np.hypot(points[:, 0], points[:, 1]), kind="stable")[:count]
    return points[nearest] + np.asarray(center)


def herd_world(cows: int, packed: bool, steps: int) -> World:
    radius = 25.0 * math.sqrt(cows / 30.0)
    base = [f"herd.count={cows}", f"herd.start.radius={radius}", "physics.collisions=true",
            "herd.interaction=approximate", f"time.duration={steps}", "map.width=100000",
            "map.height=100000", "herd.start.center=[5000,5000]",
            "robots.start.center=[5100,5000]", "path.waypoints=[[5000,5000],[9000,5000]]",
            "goal.center=[9000,5000]"]
    world = load_world(WORLD, base).model_copy(update={"danger": []})
    if packed:
        points = hex_lattice(cows, 2.0 * world.herd.radius * 1.001, (5000.0, 5000.0))
        herd = world.herd.model_copy(update={"count": None, "start": None,
                                             "positions": [tuple(p) for p in points.tolist()]})
        world = world.model_copy(update={"herd": herd})
    return world


def seconds_per_step(world: World, steps: int, hash_cell: float | None, cells: int) -> float:
    """Steps of the world as given (``hash_cell`` None) or switched to a hash of that cell."""
    sim = Simulation(world)
    if hash_cell is not None:
        sim.space.use_spatial_hash(hash_cell, cells)
    sim.step()
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return (time.perf_counter() - start) / steps


def with_hash(world: World) -> World:
    """The world with ``physics.broadphase: hash`` and its default cell."""
    physics = world.physics.model_copy(update={"broadphase": "hash"})
    return world.model_copy(update={"physics": physics})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, default=10_000)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--dims", type=float, nargs="+", default=[1.0, 1.5, 2.25, 3.0],
                        help="hash cell sizes in body diameters")
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 10],
                        help="hash cells per body")
    args = parser.parse_args()

    for packed in (False, True):
        world = herd_world(args.cows, packed, args.steps + 1)
        diameter = 2.0 * world.herd.radius
        options: list[tuple[str, float | None, int]] = [("tree", None, 0),
                                                        ("physics.broadphase: hash", None, 1)]
        for dim in args.dims:
            for per_body in args.counts:
                options.append((f"hash dim {dim:g} d, {per_body} cells/body", dim * diameter,
                                per_body * args.cows))
        best = {label: math.inf for label, _, _ in options}
        for _ in range(args.repeats):
            for label, cell, cells in options:
                here = with_hash(world) if cells == 1 else world
                best[label] = min(best[label], seconds_per_step(here, args.steps, cell, cells))
        tree = best["tree"]
        print(f"{'packed' if packed else 'spread'} herd of {args.cows} bodies, contact mode, "
              f"{substeps(world)} substeps")
        for label, _, _ in options:
            print(f"  {label:<32} {1e3 * best[label]:8.1f} ms/step  "
                  f"{1.0 / best[label]:7.1f} steps/s  x{tree / best[label]:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
