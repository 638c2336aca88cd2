"""Environment steps per second against the simulation's own step rate, at 30 cows.

    python tools/benchmarks/bench_env.py [--world worlds/paper-fixed-gain.yaml] [--steps 3000]
                              [--repeats 5] [--modes paper contact]
    python tools/benchmarks/bench_env.py --vectors [--copies 1 2 4] [--steps 3000] [--repeats 3]
                              [--action-repeat 20]

In one process, interleaved, best of ``--repeats`` rounds, each rate over ``--steps`` steps of
this thread's CPU time (on a shared machine, wall time also counts the waits for a core):

* ``sim (method 1)``: ``Simulation.step()`` with the world's own controller (Method 1);
* ``sim (agent)``: ``Simulation.step()`` with the environment's ``agent`` controller holding a
  fixed command (the same simulation work the environment asks for);
* ``env (raw)``: ``HerdingEnv.step(action)`` (actions drawn beforehand);
* ``env (make)``: the same through ``gymnasium.make`` (its checker and order wrappers).

The ratio env / sim is what the environment costs on top of the simulation: the observation
(one compiled call), the reward (the run's own accumulators), the action and ``info``.

``--vectors``: environment steps per second of wall time, in total, of one environment against
Gymnasium's ``SyncVectorEnv`` and ``AsyncVectorEnv`` (fork workers, shared memory) of
``--copies`` copies each, interleaved in one process, best of ``--repeats``; actions drawn
beforehand. Wall time, because an async vector's work happens in its workers; on a shared
machine the load (printed) moves every number, the ratios measured side by side less so.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.envs import ENV_ID as ENV
from herdphys.envs.gym_env import HerdingEnv
from herdphys.io.loading import load_world

ROOT = Path(__file__).resolve().parents[2]


def rate(step: Callable[[], object], steps: int) -> float:
    """Steps per second of this thread's CPU time (the machine is shared: time spent waiting
    for a core is not the code's)."""
    start = time.thread_time()
    for _ in range(steps):
        step()
    return steps / (time.thread_time() - start)


def measure(world_path: Path, mode: str, steps: int, repeats: int) -> dict[str, float]:
    overrides = [f"physics.collisions={'true' if mode == 'contact' else 'false'}",
                 "time.duration=1000000"]
    total = steps * (repeats + 1)
    world = load_world(world_path, overrides)
    method1 = Simulation(world, jit=True)
    raw = HerdingEnv(world_path, overrides=overrides)
    raw.reset(seed=0)
    agent = Simulation(raw.episode.world_for(0), jit=True)
    made = gymnasium.make("herdphys/Herding-v0", world=world_path, overrides=overrides)
    made.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.02, 0.02, size=(total, 2))
    it_raw = iter(actions)
    it_made = iter(actions.copy())
    runs: dict[str, Callable[[], object]] = {
        "sim (method 1)": method1.step,
        "sim (agent)": agent.step,
        "env (raw)": lambda: raw.step(next(it_raw)),
        "env (make)": lambda: made.step(next(it_made)),
    }
    for step in runs.values():           # warm up: compiled kernels, caches
        for _ in range(steps // 10):
            step()
    best = dict.fromkeys(runs, 0.0)
    for _ in range(repeats):
        for name, step in runs.items():
            best[name] = max(best[name], rate(step, steps))
    return best


def vector_rates(world_path: Path, mode: str, copies: list[int], steps: int,
                 repeats: int, action_repeat: int = 1) -> dict[str, float]:
    """Total environment steps per wall second: one env, then Sync and Async vectors."""
    overrides = [f"physics.collisions={'true' if mode == 'contact' else 'false'}",
                 "time.duration=1000000"]
    kwargs = {"world": str(world_path), "overrides": overrides, "action_repeat": action_repeat}
    one = HerdingEnv(world_path, overrides=overrides, action_repeat=action_repeat)
    one.reset(seed=0)
    envs: dict[str, tuple[Any, int]] = {"one env": (one, 1)}
    for n in copies:
        fns = [lambda: gymnasium.make(ENV, **kwargs) for _ in range(n)]
        envs[f"sync x{n}"] = (gymnasium.vector.SyncVectorEnv(fns), n)
        envs[f"async x{n}"] = (gymnasium.vector.AsyncVectorEnv(fns, shared_memory=True,
                                                               context="fork"), n)
    rng = np.random.default_rng(0)
    actions = {name: rng.uniform(-0.02, 0.02, size=(steps, 2) if n == 1 and name == "one env"
                                 else (steps, n, 2)) for name, (_, n) in envs.items()}
    for name, (env, n) in envs.items():
        if name != "one env":
            env.reset(seed=list(range(n)))
        for a in actions[name][: max(1, steps // 10)]:      # warm up
            env.step(a)
    best = dict.fromkeys(envs, 0.0)
    for _ in range(repeats):
        for name, (env, n) in envs.items():
            block = actions[name]
            start = time.perf_counter()
            for a in block:
                env.step(a)
            best[name] = max(best[name], n * len(block) / (time.perf_counter() - start))
    for env, _ in envs.values():
        env.close()
    return best


def main_vectors(args: argparse.Namespace) -> None:
    print(f"load before: {os.getloadavg()[0]:.1f} (1 min), {os.cpu_count()} cores")
    for mode in args.modes:
        steps = args.steps if mode == "paper" else max(1, args.steps // 3)
        steps = max(1, steps // args.action_repeat)
        best = vector_rates(args.world, mode, args.copies, steps, args.repeats,
                            args.action_repeat)
        one = best["one env"]
        print(f"{mode} mode, 30 cows, action_repeat {args.action_repeat}, best of "
              f"{args.repeats} x {steps} vector steps (total env steps per wall second):")
        for name, value in best.items():
            print(f"  {name:<10} {value:>9.0f} steps/s   {value / one:5.2f} x one env")
    print(f"load after: {os.getloadavg()[0]:.1f} (1 min)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=Path, default=ROOT / "worlds" / "paper-fixed-gain.yaml")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"])
    parser.add_argument("--vectors", action="store_true",
                        help="one env against Sync and Async vector envs (wall time)")
    parser.add_argument("--copies", nargs="+", type=int, default=[1, 2, 4])
    parser.add_argument("--action-repeat", type=int, default=1,
                        help="--vectors: simulation steps per environment step")
    args = parser.parse_args()
    if args.vectors:
        main_vectors(args)
        return
    for mode in args.modes:
        steps = args.steps if mode == "paper" else max(1, args.steps // 3)
        best = measure(args.world, mode, steps, args.repeats)
        sim = best["sim (method 1)"]
        print(f"{mode} mode, 30 cows, best of {args.repeats} x {steps} steps:")
        for name, value in best.items():
            print(f"  {name:<16} {value:>9.0f} steps/s   {value / sim:5.2f} x sim (method 1)"
                  f"   {value / best['sim (agent)']:5.2f} x sim (agent)")


if __name__ == "__main__":
    main()
