"""What the collision-aware layers cost a contact-mode step, in one process.

    python tools/benchmarks/bench_layers.py [--repeats 5] [--steps 1500] [--herd members followers]
        [--cows 30 3000 30000]

Runs the paper's world (worlds/paper-fixed-gain.yaml) in contact mode with and without
``[unblock, slide, gentle]``, the two interleaved so that a neighbour's load falls on both
alike, best of ``--repeats`` each, after one run of each to load the compiled kernels. Prints
steps/s of both and their ratio (with layers / without): 1.00 is "the layers cost nothing".
``members`` is the world's own herd (the paper's cows, which keep a distance from the robots);
``followers`` is Strömbom's sheep all following the robots, a crowd about every robot, where
``gentle`` has most to do. Both runs of a pair take the same seed. ``--cows`` runs herds of
other sizes, spread over a start disc of the same density (radius ``25 sqrt(N / 30)`` m),
with ``--steps`` scaled down by ``N / 30`` (at least 20).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings
from pathlib import Path

from herdphys.io.loading import load_world
from herdphys.run import run_world

ROOT = Path(__file__).resolve().parents[2]
HERDS = {
    "members": [],
    "followers": ["herd.model={kind: strombom}", "herd.robots_as={mixed: {followers: 1.0}}"],
}


def steps_per_second(herd: str, layers: bool, steps: int, cows: int = 30) -> float:
    radius = 25.0 * math.sqrt(cows / 30)
    sets = ["physics.collisions=true", f"time.duration={steps}", *HERDS[herd],
            f"herd.count={cows}", f"herd.start.radius={radius:.3f}"]
    if layers:
        sets.append("controller.collision_aware=[unblock, slide, gentle]")
    world = load_world(ROOT / "worlds" / "paper-fixed-gain.yaml", sets)
    world = world.model_copy(update={"goal": None})
    start = time.perf_counter()
    result = run_world(world, record=False)
    return result.metrics["steps"] / (time.perf_counter() - start)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--herd", nargs="+", default=list(HERDS), choices=list(HERDS))
    parser.add_argument("--cows", nargs="+", type=int, default=[30])
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    print("| herd | cows | steps/s, bare | steps/s, with the layers | ratio |")
    print("|---|---:|---:|---:|---:|")
    for herd in args.herd:
        for cows in args.cows:
            steps = max(20, round(args.steps * 30 / cows))
            steps_per_second(herd, False, 20, cows)
            steps_per_second(herd, True, 20, cows)
            bare = layered = 0.0
            for _ in range(args.repeats):
                bare = max(bare, steps_per_second(herd, False, steps, cows))
                layered = max(layered, steps_per_second(herd, True, steps, cows))
            print(f"| {herd} | {cows:,} | {bare:,.1f} | {layered:,.1f} | {layered / bare:.2f} |"
                  .replace(",", " "))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
