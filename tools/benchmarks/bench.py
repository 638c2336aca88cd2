"""Steps per second of the full simulation step against the bare physics loop.

    python tools/benchmarks/bench.py [--world worlds/paper-fixed-gain.yaml] [--cows 30 300 3000]
                          [--modes paper contact] [--seconds 3]

"full" is :func:`herdphys.run.run_world`'s loop as a user runs it: the Method 1 controller, the
formation, herd forces and noise, metrics every step, and recording every
``output.record_every`` steps. "bare" is the least a step can do in the same process on the
same world: bulk read, herd force (with its noise), bulk write, ``Space.step`` (times the
substeps). The ratio full / bare says what everything besides the physics costs.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from herdphys.engine.sim import Simulation
from herdphys.engine.substeps import substeps
from herdphys.io.loading import load_world
from herdphys.run import run_world
from herdphys.schema.world import World

ROOT = Path(__file__).resolve().parents[2]


def scaled_world(path: Path, cows: int, mode: str, steps: int) -> World:
    """The paper world with ``cows`` cows at the paper's density and no goal to end the run."""
    radius = 25.0 * math.sqrt(cows / 30.0)
    overrides = [
        f"herd.count={cows}",
        f"herd.start.radius={radius}",
        f"physics.collisions={'true' if mode == 'contact' else 'false'}",
        f"time.duration={steps}",
        "time.dt=1.0",
        "map.width=100000",
        "map.height=100000",
    ]
    world = load_world(path, overrides)
    return world.model_copy(update={"goal": None})


def bare_steps_per_second(world: World, steps: int) -> float:
    sim = Simulation(world)
    state, m, table, space = sim.state, sim.m, sim.regime.table, sim.space
    model = sim.herd_model
    forces = sim.forces
    substeps = sim.regime.substeps
    h = world.time.dt / substeps
    contact = sim.regime.has_contacts
    start = time.perf_counter()
    for _ in range(steps):
        table.read(state.positions, state.velocities)
        model.applied_forces(state, forces[:m])
        if contact:
            table.write_forces(forces)
        else:
            table.write(state.velocities, forces)
        space.step(h)
        for _ in range(substeps - 1):
            table.write_forces(forces)
            space.step(h)
    return steps / (time.perf_counter() - start)


def full_steps_per_second(world: World) -> float:
    result = run_world(world, record=True)
    return float(result.metrics["steps_per_second"])


def steps_for(cows: int, seconds: float) -> int:
    """Roughly ``seconds`` of work per measurement (cost grows with cows squared)."""
    per_step = 12e-6 + 3e-9 * cows * cows
    return max(20, int(seconds / per_step))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=Path, default=ROOT / "worlds" / "paper-fixed-gain.yaml")
    parser.add_argument("--cows", type=int, nargs="+", default=[30, 300, 3000])
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--seconds", type=float, default=3.0,
                        help="approximate time per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many")
    args = parser.parse_args()

    warm = scaled_world(args.world, 30, "contact", 50)
    run_world(warm, record=True)
    run_world(scaled_world(args.world, 30, "paper", 50), record=True)

    print(f"{'mode':<8} {'cows':>5} {'substeps':>8} {'full steps/s':>13} "
          f"{'bare steps/s':>13} {'full/bare':>9}")
    for mode in args.modes:
        for cows in args.cows:
            steps = steps_for(cows, args.seconds) // (4 if mode == "contact" else 1)
            world = scaled_world(args.world, cows, mode, steps)
            # Interleaved, so a neighbour's load falls on both sides alike; best of each.
            fulls, bares = [], []
            for _ in range(args.repeats):
                fulls.append(full_steps_per_second(world))
                bares.append(bare_steps_per_second(world, steps))
            full, bare = max(fulls), max(bares)
            print(f"{mode:<8} {cows:>5} {substeps(world):>8} {full:>13.0f} {bare:>13.0f} "
                  f"{full / bare:>9.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
