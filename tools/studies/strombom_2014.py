"""Strömbom et al. 2014 (J. R. Soc. Interface 11: 20140719): success and time against the herd
size N and the attraction's neighbour count n, for one dog running collect-and-drive.

    nice python tools/studies/strombom_2014.py                 # the docs' counts (docs/strombom.md)
    nice python tools/studies/strombom_2014.py --trials 50     # more trials per cell
    nice python tools/studies/strombom_2014.py --contact       # the same sheep as bodies
    # 2014's text
    nice python tools/studies/strombom_2014.py --set controller.stop_near_center=false

worlds/strombom-field.yaml (the paper's model and table 1, a 150 m x 150 m field, one dog)
with N sheep in a start disc that grows with N (20 m for 50 sheep, the same density for the
others) and n = N - 1 (every other sheep: global attraction) or a few nearest (local). A
trial succeeds when every sheep has been in the 15 m goal disc within the limit (the 2026 code's
criterion, tools/studies/strombom_trials.py); the table also gives how often the herd centre
entered it (herdphys's ``reached_goal``). docs/strombom.md says which of the paper's numbers
could be found.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.studies.strombom_trials

from herdphys import World, load_world
from tools.studies.strombom_trials import Outcome, trial

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "strombom-field.yaml"


def world(count: int, n: int, seed: int, contact: bool, limit: float,
          sets: Sequence[str] = ()) -> World:
    radius = 20.0 * math.sqrt(count / 50.0)
    return load_world(WORLD, [f"seed={seed}", f"herd.count={count}", f"herd.model.n={n}",
                              f"herd.start.radius={radius:.3f}", f"time.duration={limit:g}",
                              f"physics.collisions={'true' if contact else 'false'}", *sets])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5, help="trials per (N, n)")
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 25, 50, 100, 200])
    parser.add_argument("--local", type=int, nargs="*", default=[10, 3],
                        help="the local neighbour counts n tried beside n = N - 1")
    parser.add_argument("--limit", type=float, default=6000.0, help="time limit (s)")
    parser.add_argument("--contact", action="store_true")
    parser.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE",
                        help="a world key for every trial (repeatable)")
    args = parser.parse_args()
    start = time.perf_counter()
    print(f"{args.trials} trials per row, {args.limit:g} s limit, "
          f"{'contact' if args.contact else 'paper'} mode"
          + "".join(f", {s}" for s in args.sets) + "\n")
    print("| N | n | all delivered | median time (s) | herd centre in goal | "
          "delivered (mean) | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    for count in args.sizes:
        for n in sorted({count - 1, *(k for k in args.local if k < count - 1)}, reverse=True):
            t0 = time.perf_counter()
            out: list[Outcome] = [trial(world(count, n, 100 + k, args.contact, args.limit,
                                              args.sets), args.limit)
                                  for k in range(args.trials)]
            done = [o.completion for o in out if o.complete]
            median = f"{statistics.median(done):.0f}" if done else "-"
            centre = sum(o.centre_time is not None for o in out)
            label = f"{n} (N - 1)" if n == count - 1 else str(n)
            print(f"| {count} | {label} | {len(done)}/{len(out)} | {median} | {centre}/{len(out)}"
                  f" | {statistics.fmean(o.delivered for o in out):.2f} | "
                  f"{time.perf_counter() - t0:.0f} |", flush=True)
    print(f"\n{time.perf_counter() - start:.0f} s wall")


if __name__ == "__main__":
    main()
