"""Large herds: steps per second of the exact and the approximate herd force, 300 to 100 000 cows.

    python tools/benchmarks/bench_scale.py [--cows 300 1000 3000 10000 30000 100000]
                                [--modes paper contact] [--seconds 4] [--exact-max 30000]
                                [--theta 0.6] [--record-every 1 [--pair-loop]]

Each world is the paper world (Method 1, robots, path) with ``--cows`` cows in a start disc
grown to keep the paper's density (25 m for 30 cows), no goal, on a map large enough to hold
it. A measurement builds the simulation once (the build time is reported: placing the herd and
making the pymunk space) and then times whole :meth:`Simulation.step` calls: controller, herd
force and noise, pymunk (8 substeps in contact mode), metrics. Steps per measurement are chosen
to take about ``--seconds``; the best of 3 measurements is kept below 10 000 cows, of 2 below
100 000 and 1 above, so the whole table takes minutes. The exact kernel is measured up to
``--exact-max`` cows (at 100 000 it would take about 90 s a step).

With ``--record-every N`` the world records every ``N`` steps (``output.record_every``) and
the loop keeps a row of the state when one is due, as a run does (the rows are dropped again:
only their cost is measured); the metrics then group the herd (the split,
:mod:`herdphys.model.split`) at every recorded step too, so ``--record-every 1`` is the cost of
a run recorded for a video. The table then adds the split's time per call on the state the
measurement ended in and its share of the approximate step (the goal: under a tenth). Without
it, a row is recorded every 1 000 steps, as before. ``--pair-loop`` measures each row a second
time with the split as it was, every pair of cows compared (the reference
``tools/shared/split_reference.py`` keeps), the two alternating so that a neighbour's load
falls on both.

Then the growth exponent ``k`` of the time per step, ``t ~ m^k``, fitted by least squares on
log-log from 1 000 cows up, and the goals: at 3 000 cows in paper mode the approximation at
least 5x faster than the exact kernel and the herd centre after 60 steps within 0.5 m of the
exact run's (same seed); 10 000 cows in paper mode at 30 steps/s or more; 100 000 runnable.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.io.loading import load_world
from herdphys.io.record import Recorder
from herdphys.model import split as split_module
from herdphys.model.split import HerdSplit
from herdphys.schema.world import World

ROOT = Path(__file__).resolve().parents[2]
WORLD = ROOT / "worlds" / "paper-fixed-gain.yaml"
QUIET_RECORDING = 1000
PAIR_LOOP_COST = 2.5e-9
"""Seconds per pair of cows of the split's old pair loop (2 cores), to size its measurements."""


def scaled_world(cows: int, mode: str, interaction: str, theta: float, steps: int,
                 record_every: int = QUIET_RECORDING) -> World:
    """The paper world with ``cows`` cows at the paper's start density and no goal."""
    radius = 25.0 * math.sqrt(cows / 30.0)
    overrides = [
        f"herd.count={cows}",
        f"herd.start.radius={radius}",
        f"herd.interaction={interaction}",
        f"herd.approximation.theta={theta}",
        f"physics.collisions={'true' if mode == 'contact' else 'false'}",
        f"time.duration={steps}",
        "map.width=100000",
        "map.height=100000",
        f"output.record_every={record_every}",
    ]
    return load_world(WORLD, overrides).model_copy(update={"goal": None})


def measure(world: World, steps: int, record: bool = False) -> tuple[float, float, Simulation]:
    """(build seconds, seconds per step, the simulation) of one simulation of ``world``;
    ``record``: keep a row when one is due, as :func:`herdphys.run.run_world` does."""
    start = time.perf_counter()
    sim = Simulation(world)
    built = time.perf_counter() - start
    recorder = Recorder(sim) if record else None
    every = world.output.record_every
    sim.step()                                    # kernels loaded, caches warm
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
        if recorder is not None and sim.state.step % every == 0:
            recorder.record()
            recorder.rows.clear()                 # the time of a row, not its memory
    return built, (time.perf_counter() - start) / steps, sim


def split_seconds(sim: Simulation) -> float:
    """Seconds per call of the herd's grouping on the simulation's state (best of a few)."""
    split = HerdSplit.from_world(sim.world)
    member = np.ones(sim.m, dtype=np.bool_)
    cows = np.ascontiguousarray(sim.state.cows)
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        split_module.main_group(cows, split.link, split.segments, member)
        best = min(best, time.perf_counter() - start)
    return best


def guess_seconds_per_step(cows: int, mode: str, interaction: str) -> float:
    """A rough prior (2 cores) to choose how many steps fill a measurement."""
    force = 9e-9 * cows * cows if interaction == "exact" else 1.2e-6 * cows
    physics = (2.5e-6 if mode == "contact" else 1e-7) * cows
    return 2e-5 + force + physics


def repeats_for(cows: int) -> int:
    return 3 if cows < 10_000 else 2 if cows < 100_000 else 1


def herd_centre_after(cows: int, mode: str, interaction: str, theta: float, steps: int,
                      record_every: int = QUIET_RECORDING) -> np.ndarray:
    sim = Simulation(scaled_world(cows, mode, interaction, theta, steps, record_every))
    for _ in range(steps):
        sim.step()
    return sim.state.cows.mean(axis=0)


def growth_exponent(sizes: list[int], seconds: list[float]) -> float | None:
    points = [(math.log(m), math.log(t)) for m, t in zip(sizes, seconds, strict=True)
              if m >= 1000]
    if len(points) < 2:
        return None
    x, y = np.array(points).T
    return float(np.polyfit(x, y, 1)[0])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, nargs="+",
                        default=[300, 1000, 3000, 10_000, 30_000, 100_000])
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--seconds", type=float, default=4.0,
                        help="approximate time per measurement")
    parser.add_argument("--exact-max", type=int, default=30_000,
                        help="largest herd the exact kernel is measured at")
    parser.add_argument("--theta", type=float, default=0.6)   # the world default
    parser.add_argument("--record-every", type=int, default=None,
                        help="record a row every N steps (1: as for a video)")
    parser.add_argument("--pair-loop", action="store_true",
                        help="also measure with the split's old pair loop, interleaved")
    args = parser.parse_args()
    record = args.record_every is not None
    every = args.record_every if record else QUIET_RECORDING
    splits = {"grid": split_module.main_group}
    if args.pair_loop:
        sys.path.insert(0, str(ROOT))
        from tools.shared.split_reference import compiled_reference

        splits["pairs"] = compiled_reference()

    measure(scaled_world(30, "paper", "approximate", args.theta, 3), 2)   # numba caches loaded
    measure(scaled_world(30, "contact", "approximate", args.theta, 3), 2)

    print(f"{'mode':<8} {'cows':>7} {'exact steps/s':>14} {'approx steps/s':>15} "
          f"{'speed-up':>9} {'build s':>8}" + (f" {'split ms':>9} {'of step':>8}" if record
                                               else "")
          + (f" {'split':>6}" if args.pair_loop else ""), flush=True)
    table: dict[tuple[str, str], list[tuple[int, float]]] = {}
    for mode in args.modes:
        for cows in args.cows:
            rows: dict[str, dict[str, float]] = {name: {} for name in splits}
            built = math.nan
            split = dict.fromkeys(splits, math.inf)
            for interaction in ("exact", "approximate"):
                if interaction == "exact" and cows > args.exact_max:
                    continue
                for _ in range(repeats_for(cows)):
                    for name, grouping in splits.items():
                        guess = guess_seconds_per_step(cows, mode, interaction)
                        if name == "pairs":
                            guess += PAIR_LOOP_COST * cows * cows / every
                        steps = max(1, min(2000, round(args.seconds / guess)))
                        world = scaled_world(cows, mode, interaction, args.theta, steps + 1,
                                             every)
                        split_module.main_group = grouping
                        build, per_step, sim = measure(world, steps, record)
                        row = rows[name]
                        row[interaction] = min(row.get(interaction, math.inf), per_step)
                        if interaction == "approximate":
                            built = build if math.isnan(built) else min(built, build)
                            if record:
                                split[name] = min(split[name], split_seconds(sim))
                split_module.main_group = splits["grid"]
                table.setdefault((mode, interaction), []).append(
                    (cows, rows["grid"][interaction]))
            for name, row in rows.items():
                exact = f"{1.0 / row['exact']:14.2f}" if "exact" in row else f"{'-':>14}"
                ratio = (f"{row['exact'] / row['approximate']:8.1f}x" if "exact" in row
                         else f"{'-':>9}")
                shares = (f" {split[name] * 1e3:9.3f} {split[name] / row['approximate']:8.1%}"
                          if record else "")
                label = f" {name:>6}" if args.pair_loop else ""
                print(f"{mode:<8} {cows:>7} {exact} {1.0 / row['approximate']:15.2f} {ratio} "
                      f"{built:8.2f}{shares}{label}", flush=True)

    print()
    for (mode, interaction), rows in table.items():
        sizes, seconds = zip(*rows, strict=True)
        k = growth_exponent(list(sizes), list(seconds))
        if k is not None:
            print(f"growth exponent, {mode} mode, {interaction}: time per step ~ m^{k:.2f}")

    if "paper" in args.modes:
        print()
        steps60 = [herd_centre_after(3000, "paper", kind, args.theta, 60, every)
                   for kind in ("exact", "approximate")]
        shift = float(np.hypot(*(steps60[0] - steps60[1])))
        paper = dict(table.get(("paper", "exact"), []))
        approx = dict(table.get(("paper", "approximate"), []))
        if 3000 in paper and 3000 in approx:
            print(f"goal: 3 000 cows, approximation {paper[3000] / approx[3000]:.1f}x faster "
                  f"than exact (goal 5x)")
        print(f"goal: 3 000 cows, herd centres after 60 steps {shift:.2e} m apart (goal 0.5 m)")
        if 10_000 in approx:
            print(f"goal: 10 000 cows in paper mode at {1.0 / approx[10_000]:.1f} steps/s "
                  f"(goal 30)")
        if 100_000 in approx:
            print(f"goal: 100 000 cows run, {1.0 / approx[100_000]:.2f} steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
