"""docs/collision-aware.md's yard table, from a `compare examples/compare-yards.yaml` folder.

    python -m herdphys compare examples/compare-yards.yaml --out runs/yards --workers 2
    python tools/studies/yard_table.py runs/yards > table.md

One row per world and variant, in runs.csv's order: the mean ``cows_in_goal`` over every
seed and each seed's, how many runs filled the pen (``goal.until`` met), the mean time to it
over those that did, the mean robot-cow strikes and the most strikes per cow in any run, and
whether the yard target holds (a mean ``cows_in_goal`` of at least 0.9 and no run above one
strike per cow). Failed runs are counted in a column of their own, never in a mean.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.shared.runs_table

from tools.shared.runs_table import groups, heading, number

TARGET_COWS = 0.9
"""The mean share of the cows in the pen the target asks for."""
TARGET_STRIKES_PER_COW = 1.0
"""The most robot-cow strikes per cow any run may have."""
HEADER = ("| world | variant | cows in goal (each seed) | filled | "
          + heading("time to fill", "time_to_goal")
          + " | strikes | most strikes per cow | target |")



def table(runs: Path) -> list[str]:
    lines = [HEADER, "|" + "---|" * (HEADER.count(" | ") + 1)]
    for (world, variant), rows in groups(runs).items():
        done = [r for r in rows if r["status"] == "ok"]
        shares = [float(r["cows_in_goal"]) for r in done]
        filled = [r for r in done if r["reached_goal"] == "true"]
        times = [float(r["time_to_goal"]) for r in filled]
        strikes = [float(r["robot_cow_strikes"]) for r in done]
        per_cow = [s / float(r["cows"]) for s, r in zip(strikes, done, strict=True)]
        mean = sum(shares) / len(shares) if shares else 0.0
        met = (bool(done) and len(done) == len(rows) and mean >= TARGET_COWS - 1e-9
               and max(per_cow) <= TARGET_STRIKES_PER_COW)
        cells = [world, variant,
                 f"{mean:.3f} ({', '.join(f'{s:.2f}' for s in shares)})" if shares else "–",
                 f"{len(filled)}/{len(done)}",
                 number(sum(times) / len(times), 0) if times else "–",
                 number(sum(strikes) / len(strikes), 1) if strikes else "–",
                 f"{max(per_cow):.2f}" if per_cow else "–",
                 "yes" if met else "no"]
        if len(done) < len(rows):
            cells[3] += f" ({len(rows) - len(done)} failed)"
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a compare folder (holds runs.csv)")
    args = parser.parse_args()
    print("\n".join(table(args.folder / "runs.csv")))


if __name__ == "__main__":
    main()
