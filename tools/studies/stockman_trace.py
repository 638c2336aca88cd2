"""Where the stockman's pressure goes in a target run (tools/studies/stockman_target.py's
world): every ``--every`` s, the herd centre and its distance from B, the mean pressure depth,
the herd's speed toward the target, the share of robot-steps spent driving, collecting and going
round,
how many cows are in a robot's zone a step (the feared radius is the herd's mean), the herd's
spread (farthest cow from the centre) and each robot's place from the centre along and across
the way to the target.

    nice -n 10 python tools/studies/stockman_trace.py [--seed 0] [--robots 1] [--duration 10000]
        [--every 1000] [--radius 10] [--radius-sd SD] [--controller YAML]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from herdphys.controllers.stockman import Stockman
from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from tools.studies.stockman_target import target_world


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", type=int, default=1)
    parser.add_argument("--duration", type=float, default=10000.0)
    parser.add_argument("--every", type=int, default=1000, help="steps between lines")
    parser.add_argument("--radius", type=float, default=10.0)
    parser.add_argument("--radius-sd", type=float, default=None)
    parser.add_argument("--controller", default="{method: stockman}")
    args = parser.parse_args(argv)
    world = parse_world(target_world(args.seed, args.duration, args.robots,
                                     yaml.safe_load(args.controller), args.radius,
                                     args.radius_sd), f"stockman-trace-{args.seed}")
    sim = Simulation(world)
    controller = getattr(sim.controller, "base", sim.controller)
    if not isinstance(controller, Stockman):
        print("stockman_trace.py: the controller is not stockman", file=sys.stderr)
        return 2
    goal = world.goal
    assert goal is not None
    modes = np.zeros(3)
    depth = in_zone = 0.0
    steps = 0
    print("t  herd_x herd_y  to_B_m  depth  speed_toward  drive collect round  "
          "cows_in_zone  spread_m  robots_along_across_m")
    while sim.state.t < args.duration and not sim.goal_reached:
        sim.step()
        state = sim.state
        modes += np.bincount(controller.modes, minlength=3)
        depth += controller.depth
        gaps = state.cows[:, None, :] - state.robots[None, :, :]
        in_zone += float(np.count_nonzero(np.hypot(gaps[..., 0], gaps[..., 1]).min(axis=1)
                                          < controller.R))
        steps += 1
        if state.step % args.every:
            continue
        g = np.asarray(state.herd_center, dtype=float)
        tx, ty = controller.target.at(g)
        u = np.array([tx - g[0], ty - g[1]])
        u /= max(float(np.hypot(*u)), 1e-12)
        across = np.array([-u[1], u[0]])
        rel = state.robots - g
        places = " ".join(f"({p @ u:+.1f},{p @ across:+.1f})" for p in rel)
        spread = float(np.hypot(*(state.cows - g).T).max())
        share = modes / (steps * len(state.robots))
        print(f"{state.t:.0f}  {g[0]:.1f} {g[1]:.1f}  {math.dist(g, goal.center):.1f}  "
              f"{depth / steps:.2f}  {controller.speed_toward:+.3f}  "
              f"{share[0]:.2f} {share[1]:.2f} {share[2]:.2f}  {in_zone / steps:.1f}  "
              f"{spread:.1f}  {places}", flush=True)
        modes[:] = 0.0
        depth = in_zone = 0.0
        steps = 0
    print(f"reached B: {sim.goal_reached} at {sim.state.t:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
