"""docs/leading-vs-driving.md's table of every mean, from a `compare leading-vs-driving` folder.

    python -m herdphys compare leading-vs-driving --out runs/lvd --workers 2
    python tools/studies/leading_vs_driving_table.py runs/lvd > table.md

One row per world and variant, in runs.csv's order: how many seeds reached the goal, the
mean time to it over those that did, and the means over every seed of the most cows left
behind, robot-cow strikes, flight and running cow-seconds, the fastest cow and the mean
pressure. Failed runs are counted in a column of their own, never in a mean.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.shared.runs_table

from tools.shared.runs_table import groups, heading, number

MEANS = (("cows_left_behind", "left behind", 1), ("robot_cow_strikes", "strikes", 1),
         ("cow_flight_seconds", "flight", 0), ("cow_running_seconds", "running", 0),
         ("max_cow_speed", "max speed", 2), ("herd_pressure_mean", "pressure", 3))
"""The columns averaged over every seed: the metric, its heading (with the unit its reporter
declares) and its decimals."""
HEADER = ("| world | variant | reached | " + heading("time", "time_to_goal") + " | "
          + " | ".join(heading(short, name) for name, short, _ in MEANS) + " |")



def table(runs: Path) -> list[str]:
    lines = [HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    for (world, variant), rows in groups(runs).items():
        done = [r for r in rows if r["status"] == "ok"]
        reached = [r for r in done if r["reached_goal"] == "true"]
        times = [float(r["time_to_goal"]) for r in reached]
        cells = [world, variant, f"{len(reached)}/{len(done)}",
                 number(sum(times) / len(times), 0) if times else "–"]
        for name, _, decimals in MEANS:
            values = [float(r[name]) for r in done if r[name] not in ("", "nan")]
            mean = sum(values) / len(values) if values else math.nan
            cells.append(number(mean, decimals) if values else "–")
        if len(done) < len(rows):
            cells[2] += f" ({len(rows) - len(done)} failed)"
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a compare leading-vs-driving output folder")
    args = parser.parse_args()
    print("\n".join(table(args.folder / "runs.csv")))


if __name__ == "__main__":
    main()
