"""Throughput of a sweep on each executor: this process, 1 and 2 pool workers, Dask LocalCluster.

    python tools/benchmarks/bench_sweep.py [--world worlds/paper-fixed-gain.yaml] [--runs 80]
                                [--workers 2] [--set KEY=VALUE ...] [--short-runs 200]
                                [--repeat 3]

Every executor runs the same sweep (one combination, ``--runs`` seeds) in this process, one
after the other, so the numbers compare. ``wall`` is the whole ``run_sweep`` call: starting the
pool or cluster, the runs, writing results.csv, stopping the workers. ``startup`` is what the
executor costs before its first run (a pool spawning its processes, a LocalCluster starting
scheduler and workers, each worker importing herdphys and loading its compiled kernels),
measured on its own with a few one-step runs. ``runs/s`` is runs / (wall - startup), the steady
rate; ``x serial`` and ``x 1 worker`` compare it with this process and with a one-process
pool. The second table does the same with very short runs (``time.duration=20``) to show each
executor's cost per run. On a machine shared with other work, ``--repeat`` keeps the best of
several interleaved measurements (other programs only ever slow one down).

Each table ends with the machine itself, measured between the sweeps: the same plain-Python CPU
work in this process and in ``--workers`` processes at once. A virtual machine's cores are often
not independent (shared physical cores, neighbours' load), and no sweep scales past that line.
"""

from __future__ import annotations

import argparse
import multiprocessing
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from herdphys.experiments.batch.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from herdphys.experiments.batch.plan import SweepPlan, plan_sweep
from herdphys.experiments.batch.runner import run_tasks
from herdphys.experiments.batch.sweep import run_one, run_sweep

ROOT = Path(__file__).resolve().parents[2]
EXECUTORS = ("serial", "processes-1", "processes-2", "dask-local-2")


def make(name: str, workers: int) -> SerialExecutor | ProcessExecutor | DaskExecutor:
    if name == "serial":
        return SerialExecutor()
    kind, n = name.rsplit("-", 1)
    n_workers = workers if n == "2" else int(n)
    return ProcessExecutor(n_workers) if kind == "processes" else DaskExecutor(None, n_workers)


SPIN = 5_000_000


def spin(n: int) -> int:
    """Plain CPU work: no memory traffic, no I/O, nothing shared."""
    total = 0
    for i in range(n):
        total += i
    return total


def machine_sample(pool: ProcessPoolExecutor, workers: int) -> tuple[float, float]:
    """Seconds for the same plain CPU work in this process and spread over the pool."""
    tasks = [SPIN] * (4 * workers)
    start = time.perf_counter()
    for n in tasks:
        spin(n)
    alone = time.perf_counter() - start
    start = time.perf_counter()
    list(pool.map(spin, tasks))
    return alone, time.perf_counter() - start


def startup_seconds(name: str, workers: int) -> float:
    """Start the executor, run a few one-step runs (so every worker has imported herdphys and
    loaded its compiled kernels), stop it."""
    runs = plan_sweep(ROOT / "worlds" / "paper-fixed-gain.yaml", seeds=4 * max(1, workers),
                      overrides=["time.duration=1"]).runs()
    start = time.perf_counter()
    ex = make(name, workers)
    try:
        run_tasks(run_one, runs, executor=ex)
    finally:
        ex.close()
    return time.perf_counter() - start


def timed_sweep(plan: SweepPlan, name: str, workers: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        ex = None
        start = time.perf_counter()
        try:
            ex = make(name, workers)
            run_sweep(plan.world_path, plan=plan, out=Path(tmp) / "sweep", executor=ex)
        finally:
            if ex is not None:
                ex.close()
        return time.perf_counter() - start


def table(plan: SweepPlan, workers: int, names: Sequence[str], title: str, repeat: int
          ) -> None:
    """Each executor measured ``repeat`` times, interleaved; the best of each is shown."""
    walls: dict[str, list[float]] = {name: [] for name in names}
    startups: dict[str, list[float]] = {name: [] for name in names}
    alone: list[float] = []
    together: list[float] = []
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(spin, [1] * workers))
        for _ in range(repeat):
            for name in names:
                startups[name].append(startup_seconds(name, workers))
                walls[name].append(timed_sweep(plan, name, workers))
            a, t = machine_sample(pool, workers)
            alone.append(a)
            together.append(t)
    print(f"\n{title}: {plan.size} runs, best of {repeat}")
    print(f"{'executor':<16}{'wall s':>9}{'startup s':>11}{'runs/s':>9}{'x serial':>10}"
          f"{'x 1 worker':>12}")
    rates: dict[str, float] = {}
    for name in names:
        startup, wall = min(startups[name]), min(walls[name])
        rates[name] = rate = plan.size / max(wall - startup, 1e-9)

        def ratio(base: str, rate: float = rate) -> str:
            return f"{rate / rates[base]:.2f}x" if base in rates else "-"

        label = name.replace("-2", f"-{workers}")
        print(f"{label:<16}{wall:>9.2f}{startup:>11.2f}{rate:>9.2f}{ratio('serial'):>10}"
              f"{ratio('processes-1'):>12}")
    print(f"(the machine: plain CPU work in {workers} processes ran "
          f"{min(alone) / min(together):.2f}x one process, measured between the sweeps)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=Path, default=ROOT / "worlds" / "paper-fixed-gain.yaml")
    parser.add_argument("--runs", type=int, default=80, help="0: skip the whole runs")
    parser.add_argument("--short-runs", type=int, default=200, help="0: skip the short runs")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=3,
                        help="measure each executor this many times and keep the best (other "
                             "programs on the machine only ever slow a measurement down)")
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    parser.add_argument("--executors", nargs="+", default=list(EXECUTORS), choices=EXECUTORS)
    args = parser.parse_args()
    world = plan_sweep(args.world, seeds=1, overrides=args.overrides).combos[0].world
    print(f"world {args.world.name}: {world.mode} mode, {world.herd.size} cows, "
          f"up to {world.max_steps} steps a run")
    if args.runs:
        full = plan_sweep(args.world, seeds=args.runs, overrides=args.overrides)
        table(full, args.workers, args.executors, "whole runs", args.repeat)
    if args.short_runs:
        short = plan_sweep(args.world, seeds=args.short_runs,
                           overrides=[*args.overrides, "time.duration=20"])
        table(short, args.workers, args.executors, "20-step runs (executor cost per run)",
              args.repeat)


if __name__ == "__main__":
    main()
