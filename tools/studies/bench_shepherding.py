"""Seed statistics of the shepherding controllers (docs/shepherding.md).

    python tools/studies/bench_shepherding.py                  # the done-when table, 5 seeds each
    python tools/studies/bench_shepherding.py --seeds 10
    python tools/studies/bench_shepherding.py --set herd.model.kind=... (extra --set for every run)

Rows: collect_drive on worlds/strombom-field.yaml in paper and contact mode (with and without
``gentle``), and lead_herd on worlds/strombom-mixed.yaml with followers p = 0, 0.5 and 1, in
both modes.
Each row reports how many seeds reached the goal (the herd centre inside the goal disc) and
the median time to it.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from herdphys.io.loading import load_world
from herdphys.run import run_world

WORLDS = Path(__file__).resolve().parents[2] / "worlds"

ROWS: list[tuple[str, str, list[str]]] = [
    ("collect_drive, paper", "strombom-field.yaml", []),
    ("collect_drive, contact", "strombom-field.yaml", ["physics.collisions=true"]),
    ("collect_drive + gentle, contact", "strombom-field.yaml",
     ["physics.collisions=true", "controller.collision_aware=[gentle]"]),
    ("lead_herd p=0, paper", "strombom-mixed.yaml", ["herd.robots_as.mixed.followers=0.0"]),
    ("lead_herd p=0.5, paper", "strombom-mixed.yaml", ["herd.robots_as.mixed.followers=0.5"]),
    ("lead_herd p=1, paper", "strombom-mixed.yaml", ["herd.robots_as.mixed.followers=1.0"]),
    ("lead_herd p=0, contact", "strombom-mixed.yaml",
     ["herd.robots_as.mixed.followers=0.0", "physics.collisions=true"]),
    ("lead_herd p=0.5, contact", "strombom-mixed.yaml",
     ["herd.robots_as.mixed.followers=0.5", "physics.collisions=true"]),
    ("lead_herd p=1, contact", "strombom-mixed.yaml",
     ["herd.robots_as.mixed.followers=1.0", "physics.collisions=true"]),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--set", action="append", default=[], dest="sets")
    parser.add_argument("--only", help="run only rows whose label contains this")
    args = parser.parse_args()
    print("| run | reached goal | median time (s) | wall (s) |\n|---|---|---|---|")
    for label, name, sets in ROWS:
        if args.only and args.only not in label:
            continue
        start = time.perf_counter()
        times: list[float] = []
        reached = 0
        for seed in range(args.seeds):
            world = load_world(WORLDS / name, [f"seed={seed}", *sets, *args.sets])
            metrics = run_world(world).metrics
            if metrics.get("reached_goal"):
                reached += 1
                times.append(float(metrics["time_to_goal"]))
        median = f"{statistics.median(times):.0f}" if times else "-"
        print(f"| {label} | {reached}/{args.seeds} | {median} | "
              f"{time.perf_counter() - start:.0f} |", flush=True)


if __name__ == "__main__":
    main()
