"""How far the farthest cow strays from the herd centre, measured, against the planner's estimate.

    python tools/studies/herd_radius.py [--cows 10 30 100 300] [--modes paper contact] [--seeds 3]
                                [--steps 8000]

The planner's default clearance is the path's bound plus the herd's expected radius
(:func:`herdphys.model.spread.expected_herd_radius`). This measures that radius: a herd of the
paper's model led by Method 1 along a straight 1.9 km path (so it walks as it does past a
danger region), and the same herd held still. After the first 1500 s (the start disc
contracts), every 10 s it takes the distance of the farthest cow from the herd centre;
it prints the mean of those distances, their 95th percentile, and the estimate.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.model.spread import expected_herd_radius

SETTLE = 1500


def world_for(cows: int, mode: str, seed: int, steps: int, moving: bool) -> Any:
    raw: dict[str, Any] = {
        "name": "herd-radius",
        "seed": seed,
        "map": {"width": 2000.0, "height": 400.0},
        "time": {"dt": 1.0, "duration": float(steps)},
        "physics": {"collisions": mode == "contact"},
        "herd": {"count": cows, "start": {"center": [50.0, 200.0],
                                          "radius": 25.0 * math.sqrt(max(cows, 30) / 30.0)}},
        "robots": {"count": 5, "start": {"center": [80.0, 200.0], "radius": 3.0}},
        "path": {"waypoints": [[50.0, 200.0], [1950.0, 200.0]], "bound": 50.0},
        "controller": {"method": "fixed_gain"} if moving else {"method": "hold"},
    }
    return parse_world(raw, "herd-radius")


def farthest(world: Any, steps: int) -> np.ndarray:
    sim = Simulation(world)
    out = []
    for k in range(steps):
        sim.step()
        if k >= SETTLE and k % 10 == 0:
            cows = sim.state.cows
            out.append(float(np.max(np.hypot(*(cows - cows.mean(axis=0)).T))))
    return np.array(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cows", type=int, nargs="+", default=[10, 30, 100, 300])
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=8000)
    args = parser.parse_args()
    print(f"{'mode':8} {'cows':>5} {'herd':8} {'mean farthest':>14} {'p95':>7} "
          f"{'estimate':>9}")
    for mode in args.modes:
        for cows in args.cows:
            for moving in (True, False):
                runs = [farthest(world_for(cows, mode, seed, args.steps, moving), args.steps)
                        for seed in range(args.seeds)]
                values = np.concatenate(runs)
                estimate = expected_herd_radius(world_for(cows, mode, 0, args.steps, moving))
                print(f"{mode:8} {cows:5d} {'walking' if moving else 'still':8} "
                      f"{values.mean():14.1f} {np.percentile(values, 95):7.1f} "
                      f"{estimate:9.1f}", flush=True)


if __name__ == "__main__":
    main()
