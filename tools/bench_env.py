"""Environment steps per second against the simulation's own step rate, at 30 cows.

    python tools/bench_env.py [--world worlds/paper-fixed-gain.yaml] [--steps 3000]
                              [--repeats 5] [--modes paper contact]

In one process, interleaved, best of ``--repeats`` rounds, each rate over ``--steps`` steps of
this thread's CPU time (on a shared machine, wall time also counts the waits for a core):

* ``sim (method 1)``: ``Simulation.step()`` with the world's own controller (Method 1);
* ``sim (agent)``: ``Simulation.step()`` with the environment's ``agent`` controller holding a
  fixed command (the same simulation work the environment asks for);
* ``env (raw)``: ``HerdingEnv.step(action)`` (actions drawn beforehand);
* ``env (make)``: the same through ``gymnasium.make`` (its checker and order wrappers).

The ratio env / sim is what the environment costs on top of the simulation: the observation
(one compiled call), the reward (the run's own accumulators), the action and ``info``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium
import numpy as np

import herdphys.envs  # noqa: F401 (registers the environment)
from herdphys.engine.sim import Simulation
from herdphys.envs.gym_env import HerdingEnv
from herdphys.io.loading import load_world

ROOT = Path(__file__).resolve().parent.parent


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=Path, default=ROOT / "worlds" / "paper-fixed-gain.yaml")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"])
    args = parser.parse_args()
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
