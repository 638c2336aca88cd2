"""docs/cattle.md's table and figure, from a `compare tameness` folder.

    python -m herdphys compare tameness --out runs/tameness --workers 2
    python tools/studies/tameness_table.py runs/tameness > table.md
    python tools/studies/tameness_table.py runs/tameness --figure docs/images/tameness.png

One row per world and variant, in runs.csv's order: how many seeds reached the goal, the mean
time to it over those that did, and the means over every seed of the most cows left behind,
the cows apart at the end, robot-cow strikes, and the flight, deep-flight, blind-spot and
running cow-seconds. Failed runs are counted in a column of their own, never in a mean. The
figure draws the time to the goal, cows left behind, strikes, flight and deep-flight
cow-seconds against the flight zone's size (0: the tame herd), one line per controller, one
row of panels per map.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.shared.runs_table

from tools.shared.runs_table import groups, heading, number

MEANS = (("cows_left_behind", "left behind", 1), ("cows_apart_at_end", "apart at end", 1),
         ("robot_cow_strikes", "strikes", 1), ("cow_flight_seconds", "flight", 0),
         ("cow_deep_flight_seconds", "deep flight", 0), ("blind_spot_seconds", "blind spot", 0),
         ("cow_running_seconds", "running", 0))
"""The columns averaged over every seed: the metric, its heading (with the unit its reporter
declares) and its decimals."""
HEADER = ("| world | variant | reached | " + heading("time", "time_to_goal") + " | "
          + " | ".join(heading(short, name) for name, short, _ in MEANS) + " |")
PANELS = ("time_to_goal", "cows_left_behind", "robot_cow_strikes", "cow_flight_seconds",
          "cow_deep_flight_seconds")




def mean(rows: list[dict[str, str]], name: str) -> float:
    values = [float(r[name]) for r in rows if r.get(name) not in (None, "", "nan")]
    return sum(values) / len(values) if values else math.nan


def table(runs: Path) -> list[str]:
    lines = [HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    for (world, variant), rows in groups(runs).items():
        done = [r for r in rows if r["status"] == "ok"]
        reached = [r for r in done if r["reached_goal"] == "true"]
        cells = [world, variant, f"{len(reached)}/{len(done)}",
                 number(mean(reached, "time_to_goal"), 0) if reached else "–"]
        for name, _, decimals in MEANS:
            value = mean(done, name)
            cells.append("–" if math.isnan(value) else number(value, decimals))
        if len(done) < len(rows):
            cells[2] += f" ({len(rows) - len(done)} failed)"
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def zone(world: str) -> tuple[str, float]:
    """``paper-zone-10`` -> ("paper", 10); ``tame-random-300`` -> ("random-300", 0)."""
    match = re.search(r"zone-(\d+(?:\.\d+)?)", world)
    size = float(match.group(1)) if match else 0.0
    place = re.sub(r"-?(tame|zone-\d+(?:\.\d+)?)-?", "", world) or world
    return place, size


def figure(runs: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    found = groups(runs)
    places = sorted({zone(w)[0] for w, _ in found})
    variants = list(dict.fromkeys(v for _, v in found))
    fig, axes = plt.subplots(len(places), len(PANELS), figsize=(3.2 * len(PANELS),
                                                                2.6 * len(places)),
                             squeeze=False)
    for i, place in enumerate(places):
        for j, name in enumerate(PANELS):
            ax = axes[i][j]
            for variant in variants:
                points = []
                for (world, v), rows in found.items():
                    where, size = zone(world)
                    if where != place or v != variant:
                        continue
                    done = [r for r in rows if r["status"] == "ok"]
                    if name == "time_to_goal":
                        done = [r for r in done if r["reached_goal"] == "true"]
                    points.append((size, mean(done, name)))
                points.sort()
                ax.plot([p[0] for p in points], [p[1] for p in points], marker="o",
                        label=variant)
            ax.set_title(f"{place}: {name}", fontsize=8)
            ax.set_xlabel("flight zone (m; 0 tame)", fontsize=7)
            ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a compare tameness output folder")
    parser.add_argument("--figure", type=Path, help="also draw the figure to this file")
    args = parser.parse_args()
    runs = args.folder / "runs.csv"
    print("\n".join(table(runs)))
    if args.figure is not None:
        figure(runs, args.figure)


if __name__ == "__main__":
    main()
