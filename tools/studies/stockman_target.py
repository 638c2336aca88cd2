"""The stockman's target run: the paper's map and its five robots, Schwager cattle that fear
the robots (``robots_as: {threat: {radius: 10, balance: true}}``), contact mode, 20 000 s, a
few seeds. Prints each seed's outcome and welfare numbers, how far (m) the herd centre ended
from B, and the count that reached B with no cow apart. Wall times are the shared machine's.

    nice -n 10 python tools/studies/stockman_target.py [--seeds 5] [--duration 20000] [--robots 5]
        [--radius 10] [--radius-sd SD] [--controller YAML]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import yaml

from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.run import run_world

ROOT = Path(__file__).resolve().parents[2]
COLUMNS = ("reached_goal", "time_to_goal", "cows_apart_at_end", "robot_cow_strikes",
           "cow_flight_seconds", "cow_deep_flight_seconds", "blind_spot_seconds",
           "cow_running_seconds")


def target_world(seed: int, duration: float, robots: int, controller: dict,
                 radius: float = 10.0, radius_sd: float | None = None) -> dict:
    raw = yaml.safe_load((ROOT / "worlds" / "paper-fixed-gain.yaml").read_text())
    raw["seed"] = seed
    raw["time"]["duration"] = duration
    raw["physics"]["collisions"] = True
    zone: dict = {"radius": radius, "balance": True}
    if radius_sd is not None:
        zone["radius_sd"] = radius_sd
    raw["herd"]["robots_as"] = {"threat": zone}
    raw["robots"]["count"] = robots
    raw["controller"] = controller
    return raw


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=20000.0)
    parser.add_argument("--robots", type=int, default=5)
    parser.add_argument("--radius", type=float, default=10.0, help="the flight zone (m)")
    parser.add_argument("--radius-sd", type=float, default=None,
                        help="the spread of the cows' zones (m; default none)")
    parser.add_argument("--controller", default="{method: stockman}",
                        help="the controller section, as YAML")
    args = parser.parse_args(argv)
    controller = yaml.safe_load(args.controller)
    print("seed  " + "  ".join(COLUMNS) + "  herd_to_B_m  wall_s")
    good = 0
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        world = parse_world(target_world(seed, args.duration, args.robots, controller,
                                         args.radius, args.radius_sd),
                            f"stockman-target-{seed}")
        start = time.perf_counter()
        sim = Simulation(world)
        metrics = run_world(world, record=False, simulation=sim).metrics
        wall = time.perf_counter() - start
        goal = world.goal
        assert goal is not None
        left = math.dist(sim.state.herd_center, goal.center)
        values = [metrics.get(name) for name in COLUMNS]
        print(f"{seed:4d}  " + "  ".join(
            f"{v:.0f}" if isinstance(v, float) else str(v) for v in values)
            + f"  {left:.0f}  {wall:.0f}",
            flush=True)
        good += bool(metrics.get("reached_goal")) and metrics.get("cows_apart_at_end") == 0
    print(f"reached B with no cow apart: {good} of {args.seeds}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
