"""docs/collision-aware.md's tables of every combination, from a `compare layers` folder.

    python -m herdphys compare layers --out runs/layers --seeds 20 --workers 2
    python tools/studies/layers_table.py runs/layers > tables.md

A table per map (the part of a world's name before its method, ``crossing`` of
``crossing-m1``), a row per method and variant, in runs.csv's order: the share of runs that
reached the goal, and the means of strikes, time to the goal (over the runs that reached it),
formation error, cow-fence contact and leader blocked. A variant's cell also gives, in
brackets, the mean of its per-seed differences from the same world's baseline variant and
their 95% t interval (time: over the seeds where both reached the goal). Failed runs are left
out of every mean, and counted in the reached column.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.shared.runs_table

from herdphys.experiments.batch.stats import t_quantile_975
from tools.shared.runs_table import groups, heading, number

COLUMNS = (("strikes", "robot_cow_strikes", 1), ("time to goal", "time_to_goal", 0),
           ("formation error", "formation_error_mean", 1),
           ("cow-fence", "cow_fence_seconds", 0), ("leader blocked", "leader_blocked_seconds", 0))
"""(heading, runs.csv column, decimals) of each mean after ``reached``."""
METHODS = {"m1": "Method 1", "m2": "Method 2", "m3": "Method 3"}


def split_name(world: str) -> tuple[str, str]:
    """``crossing-m1`` -> (``crossing``, ``Method 1``); a name without a method suffix is its
    map and the method after its last ``-`` part (``yard-race-collect-drive``)."""
    head, _, tail = world.rpartition("-")
    if tail in METHODS:
        return head, METHODS[tail]
    for known in ("collect-drive", "lead-herd"):
        if world.endswith("-" + known):
            return world[: -len(known) - 1], known.replace("-", "_")
    return world, ""


def value(row: dict[str, str], column: str) -> float | None:
    text = row.get(column, "")
    return float(text) if text not in ("", "None", "nan") else None


def paired(rows: list[dict[str, str]], base: list[dict[str, str]], column: str
           ) -> tuple[float, float] | None:
    """Mean per-seed difference and half its 95% t interval, over seeds both have."""
    by_seed = {r["seed"]: value(r, column) for r in base if r["status"] == "ok"}
    diffs = [v - b for r in rows if r["status"] == "ok"
             for v, b in [(value(r, column), by_seed.get(r["seed"]))]
             if v is not None and b is not None]
    if len(diffs) < 2:
        return None
    mean = sum(diffs) / len(diffs)
    var = sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1)
    return mean, t_quantile_975(len(diffs) - 1) * math.sqrt(var / len(diffs))


def cell(rows: list[dict[str, str]], base: list[dict[str, str]] | None, column: str,
         decimals: int) -> str:
    values = [v for r in rows if r["status"] == "ok" for v in [value(r, column)] if v is not None]
    if not values:
        return "–"
    text = number(sum(values) / len(values), decimals)
    if base is None:
        return text
    found = paired(rows, base, column)
    if found is None:
        return text
    mean, half = found
    return (f"{text} ({signed(mean, decimals)} [{signed(mean - half, decimals)}, "
            f"{signed(mean + half, decimals)}])")


def signed(x: float, decimals: int) -> str:
    return ("+" if x >= 0 else "-") + number(abs(x), decimals)


def tables(runs: Path, baseline: str) -> list[str]:
    found = groups(runs)
    maps: dict[str, list[tuple[str, str, str]]] = {}
    for world, variant in found:
        place, method = split_name(world)
        maps.setdefault(place, []).append((world, method, variant))
    header = ("| method | layers | reached | "
              + " | ".join(heading(short, metric) for short, metric, _ in COLUMNS) + " |")
    lines: list[str] = []
    for place, entries in maps.items():
        lines += [f"#### {place}", "", header, "|---|---|" + "---:|" * (len(COLUMNS) + 1)]
        for world, method, variant in entries:
            rows = found[(world, variant)]
            base = None if variant == baseline else found.get((world, baseline))
            done = sum(1 for r in rows if r["status"] == "ok" and r["reached_goal"] == "true")
            failed = sum(1 for r in rows if r["status"] != "ok")
            reached = f"{round(100 * done / len(rows))}%"
            if failed:
                reached += f" ({failed} failed)"
            cells = [cell(rows, base, column, decimals) for _, column, decimals in COLUMNS]
            lines.append(f"| {method} | {variant} | {reached} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=Path, help="a compare layers --out folder")
    parser.add_argument("--baseline", default="none", help="the variant others pair with")
    args = parser.parse_args(argv)
    runs = args.folder / "runs.csv"
    if not runs.is_file():
        print(f"error: {runs}: no runs.csv (run compare layers --out {args.folder} first)",
              file=sys.stderr)
        return 2
    print("\n".join(tables(runs, args.baseline)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
