"""Compare a saved policy with the world's own controller (Method 1) on held-out seeds.

    python examples/evaluate.py --world worlds/rl-bend.yaml --policy runs/ppo/policy.npz \\
        --seeds 100 119

Both run through ``run_world`` (the learned one as ``controller: {method: policy, ...}``), so
the numbers are ``metrics.json``'s, the same as for any method. Prints a Markdown table of
means over the seeds and writes ``--json`` with every run's metrics.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from herdphys import load_world, parse_world, run_world
from herdphys.io.loading import read_world_file

COLUMNS = [("reached_goal", "reached goal"), ("time_to_goal", "time to goal (s)"),
           ("max_path_deviation", "max deviation (m)"),
           ("fraction_outside_bounds", "outside bounds"),
           ("danger_cow_seconds", "danger cow-s"), ("min_cow_distance", "min cow distance (m)")]


def mean(values: list[Any]) -> str:
    numbers = [float(v) for v in values if v is not None]
    if not numbers:
        return "–"
    m = sum(numbers) / len(numbers)
    return f"{m:.3g}" if math.isfinite(m) else "–"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="worlds/rl-bend.yaml")
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--seeds", type=int, nargs=2, default=(100, 119))
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    raw = read_world_file(args.world)
    learned_raw = {**raw, "controller": {"method": "policy",
                                         "file": str(args.policy.resolve())}}
    results: dict[str, list[dict[str, Any]]] = {"method 1": [], "learned": []}
    for seed in range(args.seeds[0], args.seeds[1] + 1):
        baseline = load_world(args.world, seed=seed)
        learned = parse_world(learned_raw, args.world, seed=seed)
        results["method 1"].append(run_world(baseline, record=False).metrics)
        results["learned"].append(run_world(learned, record=False).metrics)
    seeds = args.seeds[1] - args.seeds[0] + 1
    print(f"{Path(args.world).stem}, seeds {args.seeds[0]}-{args.seeds[1]} ({seeds} runs each),"
          " means (time to goal over the runs that reached it):\n")
    print("| controller | " + " | ".join(label for _, label in COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 1) + "|")
    for name, runs in results.items():
        cells = [mean([r[key] for r in runs]) for key, _ in COLUMNS]
        print(f"| {name} | " + " | ".join(cells) + " |")
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
