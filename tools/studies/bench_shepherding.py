"""Seed statistics of the shepherding controllers (docs/shepherding.md).

    python tools/studies/bench_shepherding.py                  # the done-when table, 5 seeds each
    python tools/studies/bench_shepherding.py --seeds 10
    # both of the docs' columns at once
    python tools/studies/bench_shepherding.py --seeds 10 --first 5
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
    parser.add_argument("--first", type=int,
                        help="also report the first this many seeds (the same runs)")
    args = parser.parse_args()
    first = f" first {args.first} seeds | median |" if args.first else ""
    print(f"| run | reached goal | median time (s) |{first} wall (s) |\n|---|---|---|"
          + ("---|---|" if args.first else "") + "---|")
    for label, name, sets in ROWS:
        if args.only and args.only not in label:
            continue
        start = time.perf_counter()
        times: list[float | None] = []
        for seed in range(args.seeds):
            world = load_world(WORLDS / name, [f"seed={seed}", *sets, *args.sets])
            metrics = run_world(world).metrics
            times.append(float(metrics["time_to_goal"]) if metrics.get("reached_goal")
                         else None)
        part = f" {summary(times[:args.first])} |" if args.first else ""
        print(f"| {label} | {summary(times)} |{part} {time.perf_counter() - start:.0f} |",
              flush=True)


def summary(times: list[float | None]) -> str:
    """``reached/seeds | median time`` of the seeds that reached the goal."""
    done = [t for t in times if t is not None]
    median = f"{statistics.median(done):.0f}" if done else "-"
    return f"{len(done)}/{len(times)} | {median}"


if __name__ == "__main__":
    main()
