"""The three methods side by side on the paper's map, in both modes, averaged over seeds.

    python tools/studies/methods_table.py [--seeds 10] [--workers N] [--tables methods sweep field]
                                  [--out FILE.md]

``methods``: every method's world (Method 1 at its default gain and at k_L = 10, Method 2 at
alpha = 10, Method 3 from both starts) in paper and contact mode. ``sweep``: Method 1's k_L
against Method 2's alpha (paper mode): how the adaptive gain trades scouting distance for
safety. ``field``: Method 3's closest approach to each danger region from both starts.

Run ``k`` of every row uses the seed ``derive_seed(world seed, k)``, as ``herdphys sweep``
does, so the rows are compared on the same starts and noise. Each cell is the mean over the
seeds (``min`` columns: the smallest over the seeds). The tables are printed as Markdown (the
ones in docs/methods.md come from this script).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from herdphys.experiments.paper.methods import METHODS, Setup, sweep_setups, with_mode

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "worlds"
Row = Setup
"""A row of a table: a labelled world file with overrides (shared with ``herdphys paper``)."""


def sweep_rows() -> list[Row]:
    return sweep_setups()


def run_one(task: tuple[Row, int]) -> dict[str, Any]:
    """One run's numbers (a worker process calls this)."""
    from herdphys.experiments.batch.plan import derive_seed
    from herdphys.experiments.paper.trajectory_metrics import mean_separation
    from herdphys.io.loading import load_world
    from herdphys.run import run_world

    row, k = task
    base = load_world(WORLDS / row.world, list(row.overrides))
    world = base.model_copy(update={"seed": derive_seed(base.seed, k)})
    result = run_world(world, record=True)
    m = result.metrics
    arrays = result.recorder.arrays() if result.recorder is not None else {}
    separation = mean_separation(arrays)
    closest = {name: d["closest_approach"] for name, d in m["danger"].items()}
    return {
        "reached": float(m["reached_goal"]),
        "time_to_goal": m["time_to_goal"],
        "lead": m["mean_lead_distance"],
        "separation": separation,
        "max_dev": m["max_path_deviation"],
        "outside": m["fraction_outside_bounds"],
        "entries": m["danger_entries"],
        "cow_s": m["danger_cow_seconds"],
        "closest": min(closest.values()) if closest else None,
        "closest_each": closest,
        "gain": m.get("mean_gain"),
        "s_min": m.get("mean_s_min"),
        "wall": m["wall_time_s"],
    }


def run_all(rows: Sequence[Row], seeds: int, workers: int | None) -> dict[str, list[dict]]:
    from herdphys.experiments.batch.runner import run_tasks

    tasks = [(row, k) for row in rows for k in range(seeds)]
    finished = 0

    def each(_task: object, _value: object) -> None:
        nonlocal finished
        finished += 1
        print(f"\r{finished}/{len(tasks)} runs", end="", file=sys.stderr, flush=True)

    values = run_tasks(run_one, tasks, executor="processes", workers=workers, each=each)
    print(file=sys.stderr)
    out = {(row.label, k): value for (row, k), value in zip(tasks, values, strict=True)}
    return {row.label: [out[(row.label, k)] for k in range(seeds)] for row in rows}


def mean(values: Sequence[Any]) -> float | None:
    got = [v for v in values if v is not None]
    return float(np.mean(got)) if got else None


def cell(value: float | None, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return f"{value:.{digits}f}"


def methods_table(results: dict[str, list[dict]]) -> str:
    head = ("| run | reached B | time to B (s) | lead along path (m) | leader-herd distance (m) "
            "| max path deviation (m) | time outside bounds | cow entries into danger "
            "| cow-seconds in danger | closest approach, min (m) | mean gain | mean s_min (m) |")
    lines = [head, "|" + "---|" * 12]
    for label, runs in results.items():
        lines.append("| " + " | ".join([
            label,
            f"{mean([r['reached'] for r in runs]):.0%}",
            cell(mean([r["time_to_goal"] for r in runs]), 0),
            cell(mean([r["lead"] for r in runs])),
            cell(mean([r["separation"] for r in runs])),
            cell(mean([r["max_dev"] for r in runs])),
            cell(_percent(mean([r["outside"] for r in runs])), 2) + ("%" if runs[0]["outside"]
                                                                     is not None else ""),
            cell(mean([r["entries"] for r in runs])),
            cell(mean([r["cow_s"] for r in runs]), 0),
            cell(min(r["closest"] for r in runs)),
            cell(mean([r["gain"] for r in runs]), 2),
            cell(mean([r["s_min"] for r in runs])),
        ]) + " |")
    return "\n".join(lines)


def _percent(value: float | None) -> float | None:
    return None if value is None else 100.0 * value


def sweep_table(results: dict[str, list[dict]]) -> str:
    lines = ["| run | lead along path (m) | max path deviation (m) | time outside bounds "
             "| cow entries into danger | time to B (s) | mean gain |", "|" + "---|" * 7]
    for label, runs in results.items():
        lines.append("| " + " | ".join([
            label,
            cell(mean([r["lead"] for r in runs])),
            cell(mean([r["max_dev"] for r in runs])),
            cell(_percent(mean([r["outside"] for r in runs])), 2) + "%",
            cell(mean([r["entries"] for r in runs])),
            cell(mean([r["time_to_goal"] for r in runs]), 0),
            cell(mean([r["gain"] for r in runs]), 2),
        ]) + " |")
    return "\n".join(lines)


def field_table(results: dict[str, list[dict]]) -> str:
    names = list(next(iter(results.values()))[0]["closest_each"])
    lines = ["| run | reached B | time to B (s) | "
             + " | ".join(f"{n}: mean / min (m)" for n in names) + " | cow entries |",
             "|" + "---|" * (len(names) + 4)]
    for label, runs in results.items():
        per = [f"{mean([r['closest_each'][n] for r in runs]):.1f} / "
               f"{min(r['closest_each'][n] for r in runs):.1f}" for n in names]
        lines.append("| " + " | ".join([
            label, f"{mean([r['reached'] for r in runs]):.0%}",
            cell(mean([r["time_to_goal"] for r in runs]), 0), *per,
            cell(mean([r["entries"] for r in runs])),
        ]) + " |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="runs per row (default 10)")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes (default all cores)")
    parser.add_argument("--tables", nargs="+", choices=("methods", "sweep", "field"),
                        default=["methods", "sweep", "field"])
    parser.add_argument("--out", type=Path, default=None, help="also write the tables here")
    args = parser.parse_args(argv)

    sections = []
    command = f"python tools/studies/methods_table.py --seeds {args.seeds}"
    if "methods" in args.tables or "field" in args.tables:
        rows = [with_mode(row, mode) for row in METHODS for mode in ("paper", "contact")]
        results = run_all(rows, args.seeds, args.workers)
        if "methods" in args.tables:
            sections.append(f"Methods on the paper map ({args.seeds} seeds per row):\n\n"
                            + methods_table(results))
        if "field" in args.tables:
            field = {k: v for k, v in results.items() if k.startswith("Method 3")}
            sections.append(f"Method 3, closest approach of the herd centre to each region "
                            f"({args.seeds} seeds per row):\n\n" + field_table(field))
    if "sweep" in args.tables:
        rows = [with_mode(row, "paper") for row in sweep_rows()]
        sections.append(f"Method 1's k_L against Method 2's alpha, paper mode ({args.seeds} "
                        "seeds per row):\n\n" + sweep_table(run_all(rows, args.seeds,
                                                                     args.workers)))
    text = f"<!-- {command} --tables {' '.join(args.tables)} -->\n\n" + "\n\n".join(sections)
    print(text)
    if args.out is not None:
        args.out.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
