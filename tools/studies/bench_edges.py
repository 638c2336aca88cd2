"""How many cows a planned path leads off the map: shipped worlds over seeds, generated maps.

    python tools/studies/bench_edges.py [--worlds FILE.yaml ...] [--seeds 10] [--maps 30]
                                [--first-seed 0] [--modes paper contact]
                                [--methods fixed_gain adaptive_gain] [--workers N]

The map's edge is drawn, not a wall: nothing stops a cow at it, so a path that runs beside it
walks part of the herd off the map. This counts **cow samples off the map**: every cow at every
recorded row (every ``output.record_every`` s, 10 s in these worlds) whose centre is outside
``[0, width] x [0, height]``, as a fraction of all cow samples of a run, and how far beyond the
edge the farthest one was.

Two sets of runs, each with Methods 1 and 2 (the methods that follow the planned path; Method 3
leads by its field and plans nothing):

- **worlds**: each world file given (default: every shipped world with a ``path.plan``) with
  seeds 0 to ``--seeds - 1``, in its own mode, its own controller replaced by each method;
- **generated maps**: ``herdphys map random --seed K`` for ``K`` from ``--first-seed``, in each
  of ``--modes``.

The path is planned when each world is loaded, as a run plans it; a world with no path under
its clearance is counted as such (it leads no cow anywhere). Printed per set, method and mode:
runs, runs with a cow off the map, the fraction of cow samples off it (all runs pooled, and the
worst run), and the farthest a cow got beyond the edge.
"""

from __future__ import annotations

import argparse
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

METHODS = ("fixed_gain", "adaptive_gain")
"""The methods measured, in the table's order (each named by its spec's label)."""


@dataclass(frozen=True)
class Task:
    label: str
    """The world file's name, or "generated"."""
    world: str | None
    """A world file, or None for a generated map of ``seed``."""
    seed: int
    mode: str | None
    """The mode to run in; None keeps the world file's."""
    method: str


def run_one(task: Task) -> dict[str, Any]:
    """One world, seed and method: plan, run, count the cow samples off the map."""
    import numpy as np

    from herdphys.io.loading import load_world, parse_world
    from herdphys.io.maps import MapOptions, random_map
    from herdphys.run import run_world
    from herdphys.schema.errors import WorldError

    sets = [f"controller={{method: {task.method}}}"]
    if task.mode is not None:
        sets.append(f"physics.collisions={'true' if task.mode == 'contact' else 'false'}")
    try:
        if task.world is not None:
            world = load_world(Path(task.world), sets, task.seed)
        else:
            raw = dict(random_map(MapOptions(seed=task.seed)).raw)
            world = parse_world(raw, f"map-{task.seed}", sets)
    except WorldError as exc:
        return {**_keys(task), "mode": task.mode, "no_path": str(exc)}
    result = run_world(world, record=True)
    assert result.recorder is not None
    cows = np.asarray(result.recorder.arrays()["cows"], dtype=float)
    x, y = cows[..., 0], cows[..., 1]
    beyond = np.maximum.reduce([-x, x - world.map.width, -y, y - world.map.height])
    off = beyond > 0.0
    return {**_keys(task), "mode": world.mode, "no_path": None,
            "samples": int(off.size), "off": int(off.sum()),
            "beyond": float(max(beyond.max(), 0.0)),
            "reached_goal": bool(result.metrics["reached_goal"])}


def _keys(task: Task) -> dict[str, Any]:
    return {"label": task.label, "seed": task.seed, "method": task.method}


def report(rows: list[dict[str, Any]]) -> str:
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        groups[(row["label"], row["method"], row["mode"] or "-")].append(row)
    lines = ["| world | method | mode | runs | no path | runs with a cow off the map | "
             "cow samples off the map | worst run | farthest beyond the edge (m) | "
             "reached the goal |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for (label, method, mode), group in sorted(groups.items(), key=lambda kv: (
            kv[0][0] == "generated", kv[0][0], list(METHODS).index(kv[0][1]), kv[0][2])):
        ran = [r for r in group if r["no_path"] is None]
        samples = sum(r["samples"] for r in ran)
        off = sum(r["off"] for r in ran)
        worst = max((r["off"] / r["samples"] for r in ran), default=0.0)
        lines.append(
            f"| {label} | {method_label(method)} | {mode} | {len(group)} | "
            f"{len(group) - len(ran)} | {sum(r['off'] > 0 for r in ran)} | "
            f"{_pct(off / samples if samples else 0.0)} | {_pct(worst)} | "
            f"{max((r['beyond'] for r in ran), default=0.0):.1f} | "
            f"{sum(r['reached_goal'] for r in ran)} |")
    refused = sorted({r["no_path"] for r in rows if r["no_path"] is not None})
    return "\n".join([*lines, *(["", "No path:"] if refused else []),
                      *(f"- {text}" for text in refused)])


def _pct(fraction: float) -> str:
    return f"{100.0 * fraction:.2f} %"


def planned_worlds(folder: Path) -> list[Path]:
    """The world files in ``folder`` whose path is planned."""
    import yaml

    out = []
    for path in sorted(folder.glob("*.yaml")):
        raw = yaml.safe_load(path.read_text()) or {}
        if isinstance(raw.get("path"), dict) and raw["path"].get("plan") is not None:
            out.append(path)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    from herdphys.experiments.batch.executors import available_cores
    from herdphys.experiments.batch.runner import run_tasks

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", nargs="*", type=Path, default=None,
                        help="world files (default: the shipped worlds with a path.plan)")
    parser.add_argument("--seeds", type=int, default=10, help="seeds per world file")
    parser.add_argument("--maps", type=int, default=30, help="generated maps")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"], help="modes of the generated maps")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)

    worlds = (args.worlds if args.worlds is not None
              else planned_worlds(Path(__file__).resolve().parents[2] / "worlds"))
    tasks = [Task(path.name, str(path), seed, None, method)
             for path in worlds for seed in range(args.seeds) for method in args.methods]
    tasks += [Task("generated", None, args.first_seed + k, mode, method)
              for k in range(args.maps) for mode in args.modes for method in args.methods]
    workers = args.workers or available_cores()
    began = time.perf_counter()
    each = every_runs(len(tasks))

    def failed(task: Task, error: BaseException) -> None:
        print(f"{task}: {error!r}", file=sys.stderr)

    values = run_tasks(run_one, tasks, executor="processes", workers=workers, each=each,
                       failed=failed)
    rows = [value for value in values if value is not None]
    command = " ".join(["python tools/studies/bench_edges.py", *(argv if argv is not None
                                                           else sys.argv[1:])])
    print(f"`{command}`: {len(rows)} runs in {time.perf_counter() - began:.0f} s on "
          f"{workers} worker{'s' if workers > 1 else ''}\n")
    print(report(rows))
    return 0 if len(rows) == len(tasks) else 1


if __name__ == "__main__":
    sys.exit(main())
