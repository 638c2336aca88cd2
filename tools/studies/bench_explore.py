"""Method 3 that explores against plain Method 3, on the same generated maps and seeds.

    python tools/studies/bench_explore.py [--maps 50] [--first-seed 0] [--modes paper contact]
                                  [--size 600x400] [--regions 4] [--explore '{}']
                                  [--workers N]

Each map (``herdphys map random --seed K``) runs with ``controller: {method: potential_field}``
and with ``explore`` added (default ``{}``: alpha 10, ramp auto), in each mode, with the same
seed. Printed per variant and mode: successes (goal reached, no cow in danger, no cow left
behind, as tools/studies/bench_maps.py counts them), the leader-herd distance (straight, m: over the
whole run, and split by where the herd centre was, inside some region's influence radius or
outside every one), the time to goal (median), the change in time to goal per map against
plain Method 3 (median, maps where both reached it), danger entries (total, and maps with
one) and the herd centre's closest approach to a region (smallest over the maps).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Task:
    seed: int
    mode: str
    explore: str | None
    size: tuple[float, float] = (600.0, 400.0)
    regions: int = 4


def run_one(task: Task) -> dict[str, Any]:
    import numpy as np

    from herdphys.io.loading import parse_world
    from herdphys.io.maps import MapOptions, random_map
    from herdphys.model.fields import Field
    from herdphys.model.split import split_of_rows
    from herdphys.run import run_world

    raw = dict(random_map(MapOptions(seed=task.seed, width=task.size[0], height=task.size[1],
                                     regions=task.regions)).raw)
    raw["physics"] = {"collisions": task.mode == "contact"}
    raw["controller"] = {"method": "potential_field"}
    overrides = [] if task.explore is None else [f"controller.explore={task.explore}"]
    world = parse_world(raw, f"map-{task.seed}", overrides)
    result = run_world(world, record=True)
    m = result.metrics
    assert result.recorder is not None
    rows = result.recorder.arrays()
    centre = np.asarray(rows["herd_center"], dtype=float)
    leader = np.asarray(rows["robots"], dtype=float)[:, 0]
    separation = np.hypot(*(leader - centre).T)
    field = Field.from_world(world)
    gap = (np.hypot(centre[:, None, 0] - field.centers[None, :, 0],
                    centre[:, None, 1] - field.centers[None, :, 1])
           - field.influence[None, :]).min(axis=1) if len(field.influence) else \
        np.full(len(centre), np.inf)
    near, far = gap < 0.0, gap >= 0.0
    split = split_of_rows(world, np.asarray(rows["cows"], dtype=float),
                          world.output.record_every * world.time.dt)
    closest = [d["closest_approach"] for d in m["danger"].values()]
    return {
        "seed": task.seed, "mode": task.mode, "explore": task.explore is not None,
        "success": bool(m["reached_goal"] and m["danger_entries"] == 0
                        and split["cows_left_behind"] == 0),
        "reached_goal": bool(m["reached_goal"]), "time_to_goal": m["time_to_goal"],
        "danger_entries": int(m["danger_entries"]),
        "closest_approach": min(closest) if closest else None,
        "separation": float(separation.mean()),
        "separation_near": float(separation[near].mean()) if near.any() else None,
        "separation_far": float(separation[far].mean()) if far.any() else None,
    }


def _mean(values: list[float]) -> str:
    return f"{statistics.mean(values):.1f}" if values else "-"


def report(rows: list[dict[str, Any]]) -> str:
    groups: dict[tuple[str, bool], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        groups[(row["mode"], row["explore"])].append(row)
    lines = ["| Method 3 | mode | succeeded | leader-herd distance (m) | ... inside a region's "
             "influence | ... outside every one | time to goal, median (s) | change against "
             "plain, median (s) | danger entries (maps) | closest approach, min (m) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for (mode, explore), group in sorted(groups.items()):
        plain = {r["seed"]: r for r in groups.get((mode, False), [])}
        times = [r["time_to_goal"] for r in group if r["time_to_goal"] is not None]
        change = [r["time_to_goal"] - plain[r["seed"]]["time_to_goal"] for r in group
                  if r["time_to_goal"] is not None and r["seed"] in plain
                  and plain[r["seed"]]["time_to_goal"] is not None]
        closest = [r["closest_approach"] for r in group if r["closest_approach"] is not None]
        lines.append(
            f"| {'explores' if explore else 'plain'} | {mode} | "
            f"{sum(r['success'] for r in group)} of {len(group)} | "
            f"{_mean([r['separation'] for r in group])} | "
            f"{_mean([r['separation_near'] for r in group if r['separation_near']])} | "
            f"{_mean([r['separation_far'] for r in group if r['separation_far']])} | "
            f"{statistics.median(times):.0f} | "
            f"{statistics.median(change):+.0f} | "
            f"{sum(r['danger_entries'] for r in group)} "
            f"({sum(r['danger_entries'] > 0 for r in group)}) | "
            f"{min(closest):.1f} |" if times and closest else f"| {mode} | no runs |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    from herdphys.experiments.batch.executors import available_cores
    from herdphys.experiments.batch.runner import run_tasks

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=50)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--size", default="600x400", metavar="WxH")
    parser.add_argument("--regions", type=int, default=4)
    parser.add_argument("--explore", default="{}", help="the explore option, as YAML")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    from herdphys.io.maps import parse_size

    size = parse_size(args.size)
    tasks = [Task(args.first_seed + k, mode, variant, size, args.regions)
             for k in range(args.maps) for mode in args.modes for variant in (None, args.explore)]
    workers = args.workers or available_cores()
    began = time.perf_counter()

    def failed(task: Task, error: BaseException) -> None:
        print(f"seed {task.seed} {task.mode}: {error!r}", file=sys.stderr)

    values = run_tasks(run_one, tasks, executor="processes", workers=workers, failed=failed)
    rows = [value for value in values if value is not None]
    command = " ".join(["python tools/studies/bench_explore.py", *(argv if argv is not None
                                                            else sys.argv[1:])])
    print(f"`{command}`: {len(rows)} runs in {time.perf_counter() - began:.0f} s on {workers} "
          f"worker{'s' if workers > 1 else ''}\n")
    print(report(rows))
    return 0 if len(rows) == len(tasks) else 1


if __name__ == "__main__":
    sys.exit(main())
