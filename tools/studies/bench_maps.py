"""How often each method gets the herd to the goal safely on generated maps, with its defaults.

    python tools/studies/bench_maps.py [--maps 100] [--first-seed 0] [--modes paper contact]
                               [--methods fixed_gain adaptive_gain potential_field]
                               [--regions 4] [--fences] [--size 600x400] [--cows 30]
                               [--set [METHOD:]KEY=VALUE ...] [--workers N]
                               [--rows FILE.jsonl]

Map ``k`` is ``herdphys map random --seed K`` (``K = first seed + k``) with the given options;
every map runs in each mode (``physics.collisions`` false and true) with each method: Methods
1 and 2 on the path planned for that mode (``path: {plan: {}}``, planned when the world is
loaded), Method 3 by its field (the path is then only measured against). Nothing is tuned per
map: the world is the generated one with ``controller: {method: M}``, plus ``--set`` (``--set
potential_field:controller.explore={}`` sets a key for one method only).

A run **succeeds** when the herd centre reaches the goal, no cow's centre enters a danger region
(``danger_entries`` 0), and no cow is left behind (``cows_left_behind`` 0: no cow apart from
the herd's main group, by single linkage at the herd's radius with fences parting cows in
contact mode, for as long as the herd takes to walk its radius; :mod:`herdphys.model.split`),
counted on the rows recorded every ``output.record_every`` (10) s.

Printed per method and mode: successes, what failed (goal not reached, maps with a danger entry,
maps with a split), time to goal (median over the runs that reached it), the mean leader-herd
distance (straight, m), the planning time (median and largest, per map and mode), the farthest
any cow strayed from the herd centre, and the longest any cow was apart from the herd. The
seeds of failed runs are listed. Runs go to a pool of ``--workers`` processes (default: every
core); each run's numbers can be kept with ``--rows``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.shared.progress

from herdphys.controllers.base import method_label
from tools.shared.progress import every_runs

METHODS = ("fixed_gain", "adaptive_gain", "potential_field")
"""The methods benchmarked, in the table's order (each named by its spec's label)."""


@dataclass(frozen=True)
class Task:
    seed: int
    mode: str
    method: str
    regions: int
    fences: bool
    size: tuple[float, float]
    cows: int
    overrides: tuple[str, ...]


def run_one(task: Task) -> dict[str, Any]:
    """One map, mode and method: plan, run, and measure (a worker process calls this)."""
    import numpy as np

    from herdphys.experiments.paper.trajectory_metrics import mean_separation
    from herdphys.io.loading import parse_world
    from herdphys.io.maps import MapOptions, random_map
    from herdphys.model.split import holding_fences, largest_gap, split_of_rows
    from herdphys.planning import plan_path, planned_world
    from herdphys.run import run_world

    options = MapOptions(seed=task.seed, regions=task.regions, fences=task.fences,
                         width=task.size[0], height=task.size[1], cows=task.cows)
    raw = dict(random_map(options).raw)
    raw["physics"] = {"collisions": task.mode == "contact"}
    raw["controller"] = {"method": task.method}
    overrides = []
    for text in task.overrides:
        method, sep, rest = text.partition(":")
        if sep and method in METHODS:
            if method == task.method:
                overrides.append(rest)
        else:
            overrides.append(text)
    unplanned = parse_world(raw, f"map-{task.seed}", overrides, plan=False)
    plan = plan_path(unplanned)
    world = planned_world(unplanned, plan)
    result = run_world(world, record=True)
    m = result.metrics
    assert result.recorder is not None
    arrays = result.recorder.arrays()
    cows = np.asarray(arrays["cows"], dtype=float)
    split = split_of_rows(world, cows, world.output.record_every * world.time.dt)
    fences = holding_fences(world)
    gap = max((largest_gap(np.ascontiguousarray(row), fences) for row in cows), default=0.0)
    centre = cows.mean(axis=1, keepdims=True)
    stray = float(np.hypot(*(cows - centre).transpose(2, 0, 1)).max())
    closest = [d["closest_approach"] for d in m["danger"].values()]
    success = bool(m["reached_goal"] and m["danger_entries"] == 0
                   and split["cows_left_behind"] == 0)
    return {
        "seed": task.seed, "mode": task.mode, "method": task.method,
        "success": success, "reached_goal": bool(m["reached_goal"]),
        "time_to_goal": m["time_to_goal"], "danger_entries": int(m["danger_entries"]),
        **split, "end_reason": m["end_reason"],
        "separation": mean_separation(arrays), "lead": m["mean_lead_distance"],
        "closest_approach": min(closest) if closest else None, "max_stray": stray,
        "largest_gap": gap,
        "planning_s": plan.seconds, "path_length": plan.length,
        "steps_per_second": m["steps_per_second"],
    }


def _median(values: Sequence[float]) -> float | None:
    return statistics.median(values) if values else None


def _fmt(value: float | None, digits: int = 0) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def report(rows: list[dict[str, Any]], maps: int) -> str:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        groups[(row["method"], row["mode"])].append(row)
    lines = ["| method | mode | succeeded | goal not reached | maps with a danger entry | "
             "maps with a split | time to goal, median (s) | leader-herd distance (m) | "
             "planning, median / max (s) | farthest cow, max (m) | longest apart, max (s) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    failures = []
    for (method, mode), group in sorted(groups.items(), key=lambda kv: (
            list(METHODS).index(kv[0][0]), kv[0][1])):
        ok = sum(r["success"] for r in group)
        missed = sum(not r["reached_goal"] for r in group)
        danger = sum(r["danger_entries"] > 0 for r in group)
        split = sum((r["cows_left_behind"] or 0) > 0 for r in group)
        times = [r["time_to_goal"] for r in group if r["time_to_goal"] is not None]
        sep = [r["separation"] for r in group if r["separation"] is not None]
        plans = [r["planning_s"] for r in group]
        lines.append(
            f"| {method_label(method)} | {mode} | {ok} of {len(group)} | {missed} "
            f"| {danger} | {split} | {_fmt(_median(times))} | "
            f"{_fmt(statistics.mean(sep) if sep else None, 1)} | "
            f"{_fmt(_median(plans), 3)} / {_fmt(max(plans) if plans else None, 3)} | "
            f"{max(r['max_stray'] for r in group):.0f} | "
            f"{max(r['longest_apart'] or 0.0 for r in group):.0f} |")
        for r in sorted(group, key=lambda r: r["seed"]):
            if not r["success"]:
                why = []
                if not r["reached_goal"]:
                    why.append(f"no goal ({r['end_reason']})")
                if r["danger_entries"]:
                    why.append(f"{r['danger_entries']} danger entries (centre "
                               f"{_fmt(r['closest_approach'], 1)} m from a region, "
                               f"farthest cow {r['max_stray']:.1f} m from it)")
                if r["cows_left_behind"]:
                    why.append(f"{r['cows_left_behind']} cows left behind (apart up to "
                               f"{r['longest_apart']:.0f} s; {r['cows_apart_at_end']} at the "
                               "end)")
                failures.append(f"- {method_label(method)}, {mode}, seed "
                                f"{r['seed']}: {'; '.join(why)}")
    return "\n".join([*lines, "", f"Failed runs ({len(failures)}):", *failures])


def main(argv: Sequence[str] | None = None) -> int:
    from herdphys.experiments.batch.executors import available_cores
    from herdphys.experiments.batch.runner import run_tasks
    from herdphys.io.maps import parse_size

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--regions", type=int, default=4)
    parser.add_argument("--fences", action="store_true")
    parser.add_argument("--size", default="600x400", metavar="WxH")
    parser.add_argument("--cows", type=int, default=30)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="[METHOD:]KEY=VALUE",
                        help="applied to every world, or to one method's")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--rows", default=None, metavar="FILE.jsonl",
                        help="write each run's numbers, one JSON object a line")
    args = parser.parse_args(argv)

    size = parse_size(args.size)
    tasks = [Task(args.first_seed + k, mode, method, args.regions, args.fences, size,
                  args.cows, tuple(args.overrides))
             for k in range(args.maps) for mode in args.modes for method in args.methods]
    workers = args.workers or available_cores()
    began = time.perf_counter()
    each = every_runs(len(tasks))

    def failed(task: Task, error: BaseException) -> None:
        print(f"seed {task.seed} {task.mode} {task.method}: {error!r}", file=sys.stderr)

    values = run_tasks(run_one, tasks, executor="processes", workers=workers, each=each,
                       failed=failed)
    rows = [value for value in values if value is not None]
    if args.rows:
        with open(args.rows, "w", encoding="utf-8") as fh:
            for row in sorted(rows, key=lambda r: (r["method"], r["mode"], r["seed"])):
                fh.write(json.dumps(row) + "\n")
    command = " ".join(["python tools/studies/bench_maps.py", *(argv if argv is not None
                                                          else sys.argv[1:])])
    print(f"`{command}`: {len(rows)} runs in {time.perf_counter() - began:.0f} s on "
          f"{workers} worker{'s' if workers > 1 else ''}\n")
    print(report(rows, args.maps))
    return 0 if len(rows) == len(tasks) else 1


if __name__ == "__main__":
    sys.exit(main())
