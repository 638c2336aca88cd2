"""Whose strikes they are in a crowd: the leader's and the followers', per variant of a study.

    python tools/studies/crowd_strikes.py examples/compare-crowd-parts.yaml \
        --world paper-followers-m1 --variant "all three" --variant "all three, gentle on followers"

Runs the named world of a compare file (the same worlds, variants and seeds ``compare`` runs,
in this process, one after another) and prints a row per variant: runs that reached the goal,
the mean time to it, the mean robot-cow strikes, and how many of them the leader (robot 0) and
the followers struck, with the strikes per second of run. ``robot_cow_strikes`` counts strikes
over every robot; this splits them by the contact log every run keeps (events.npz's rows),
so the two always add up. docs/collision-aware.md ("Crowds") quotes it.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from herdphys.engine.contacts import ContactLog
from herdphys.engine.sim import Simulation
from herdphys.experiments.compare.plan import plan_compare
from herdphys.experiments.compare.variants import load_variants
from herdphys.run import run_world

HEADER = ("| variant | reached | time to goal (s) | strikes | by the leader | by the followers | "
          "strikes per second |")


def _number(x: float) -> str:
    """Thousands apart by a space, as the docs' tables write them."""
    return f"{x:,.0f}".replace(",", " ")


def split(compare_file: Path, world_name: str, variants: list[str], seeds: int | None
          ) -> list[str]:
    plan = plan_compare(load_variants(compare_file), seeds=seeds)
    world = next((w for w in plan.worlds if w.name == world_name), None)
    if world is None:
        raise SystemExit(f"{compare_file}: no world named {world_name!r}")
    lines = [HEADER, "|---|" + "---:|" * HEADER.count(" | ")]
    wanted = variants or list(plan.variants)
    for variant in wanted:
        if variant not in plan.variants:
            raise SystemExit(f"{compare_file}: no variant named {variant!r}")
        runs = [r for r in world.plan.runs() if r.values == (variant,)]
        times, strikes, leader, seconds = [], [], [], []
        for run in runs:
            sim = Simulation(run.world, run.source)
            log = ContactLog()
            assert sim.sensor is not None, "the crowd worlds run in contact mode"
            sim.sensor.log = log
            metrics = run_world(run.world, run.source, record=False, simulation=sim).metrics
            rows = log.arrays()
            struck = rows["strike"]
            strikes.append(int(struck.sum()))
            leader.append(int((struck & (rows["robot"] == 0)).sum()))
            seconds.append(float(metrics["sim_time"]))
            if metrics["reached_goal"]:
                times.append(float(metrics["time_to_goal"]))
        mean = float(np.mean(strikes))
        lead = float(np.mean(leader))
        time = _number(float(np.mean(times))) if times else "–"
        lines.append(f"| {variant} | {len(times)}/{len(runs)} | {time} | {_number(mean)} | "
                     f"{_number(lead)} | {_number(mean - lead)} | "
                     f"{sum(strikes) / sum(seconds):.2f} |")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("compare_file", type=Path)
    parser.add_argument("--world", required=True, help="the world's name in the file")
    parser.add_argument("--variant", action="append", default=[],
                        help="a variant's name (repeatable; default every variant)")
    parser.add_argument("--seeds", type=int, default=None, help="default the file's")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    print("\n".join(split(args.compare_file, args.world, args.variant, args.seeds)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
