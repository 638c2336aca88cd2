"""How far generated maps' herds and robots go beyond the map's edge, before and after a change.

    python tools/studies/edge_study.py [--maps 30] [--first-seed 8000] [--methods potential_field]
                               [--modes paper contact] [--duration 15000]
                               [--before REF] [--edge-fence] [--across no yes]
                               [--set KEY=VALUE] [--workers 1]

Every map is ``herdphys map random --seed K`` (and the same seed with ``--fences``, one or two
fences across the map with a gate; ``--across no`` leaves these out), for ``K`` from
``--first-seed``, with its controller
replaced by each of ``--methods``, in each of ``--modes``, cut at ``--duration`` simulated
seconds (or the map's own, if shorter). Each run is stepped here, and after every step it
counts, as the run's metrics of the same names do: the cow-seconds with a cow's centre
outside the map's rectangle, the farthest one got, and the robot-seconds outside.

``--before REF`` runs the same worlds, to the bit, with herdphys as it was at the git commit
``REF`` too (exported with ``git archive`` into a temporary folder and put first on the
workers' ``PYTHONPATH``; a folder holding such an export may be given instead, to keep its
compiled kernels), so the table shows what a change did; the worlds are written by this
checkout (an open map's world file is the same in both). ``--edge-fence`` adds the runs of
every contact-mode map with ``map.edge: fence`` (this checkout only). Printed: one row per
method, fences, mode, edge and code, then every run where a cow went outside.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from herdphys.controllers.base import method_label

ROOT = Path(__file__).resolve().parents[2]
METHODS = ("potential_field", "fixed_gain", "adaptive_gain", "collect_drive", "lead_herd")
"""The methods the study may run (each named by its spec's label in the table)."""


def world_text(seed: int, fences: bool, contact: bool, method: str, duration: float,
               edge: str, sets: Sequence[str] = ()) -> str:
    """The world file of one run: the generated map, its controller, mode, edge and cut."""
    import yaml

    from herdphys.io.loading import dump_world, parse_world
    from herdphys.io.maps import MapOptions, random_map
    from herdphys.io.overrides import apply_override

    made = random_map(MapOptions(seed=seed, fences=fences))
    raw = yaml_ready(dump_world(made.world))
    raw["physics"] = {**raw.get("physics", {}), "collisions": contact}
    raw["controller"] = {"method": method}
    raw["time"] = {**raw["time"], "duration": min(float(raw["time"]["duration"]), duration)}
    if edge != "open":
        raw["map"] = {**raw["map"], "edge": edge}
    for assignment in sets:
        apply_override(raw, assignment)
    parse_world(raw, f"map-{seed}")     # it loads; the file keeps only the keys given, so that
    return yaml.safe_dump(raw, sort_keys=False)   # herdphys at another commit reads it too


def yaml_ready(text: str) -> dict[str, Any]:
    import yaml

    loaded: dict[str, Any] = yaml.safe_load(text)
    return loaded


def run_text(text: str) -> dict[str, Any]:
    """Run one world file, counting what is outside the map after every step: the run's own
    metrics where herdphys has them (they are summed every step, as below), else counted
    here."""
    import numpy as np

    from herdphys.engine.sim import Simulation
    from herdphys.io.loading import parse_world
    from herdphys.run import run_world

    world = parse_world(yaml_ready(text), "run")
    result = run_world(world, record=False)
    m = result.metrics
    if "cows_outside_map_seconds" in m:
        error = result.error
        return {"reached": bool(m["reached_goal"]), "t": float(m["sim_time"]),
                "cow_s": float(m["cows_outside_map_seconds"]),
                "far": float(m["max_outside_map_distance"]),
                "robot_s": float(m["robot_outside_map_seconds"]),
                "fault": None if error is None else str(error).splitlines()[0]}
    # An older herdphys without these metrics: run again, counting here.
    width, height, dt = world.map.width, world.map.height, world.time.dt
    sim = Simulation(world)
    cow_seconds = robot_seconds = farthest = 0.0
    fault = None
    try:
        while sim.step_count < world.max_steps and not sim.goal_reached:
            sim.step()
            cows, robots = sim.state.cows, sim.state.robots
            beyond = np.maximum.reduce([-cows[:, 0], cows[:, 0] - width,
                                        -cows[:, 1], cows[:, 1] - height])
            out = beyond > 0.0
            if out.any():
                cow_seconds += float(np.count_nonzero(out)) * dt
                ox = np.maximum(np.maximum(-cows[out, 0], cows[out, 0] - width), 0.0)
                oy = np.maximum(np.maximum(-cows[out, 1], cows[out, 1] - height), 0.0)
                farthest = max(farthest, float(np.hypot(ox, oy).max()))
            r_out = ((robots[:, 0] < 0.0) | (robots[:, 0] > width) | (robots[:, 1] < 0.0)
                     | (robots[:, 1] > height))
            robot_seconds += float(np.count_nonzero(r_out)) * dt
    except Exception as exc:            # a fault ends the run; it is reported, not hidden
        fault = str(exc).splitlines()[0]
    return {"reached": bool(sim.goal_reached), "t": float(sim.t), "cow_s": cow_seconds,
            "far": farthest, "robot_s": robot_seconds, "fault": fault}


def worker(tasks: str) -> int:
    """Run the tasks of a file (JSON lines with ``key`` and ``text``), answering each on
    stdout."""
    for line in Path(tasks).read_text().splitlines():
        task = json.loads(line)
        print(json.dumps({"key": task["key"], **run_text(task["text"])}), flush=True)
    return 0


def start(tasks: list[dict[str, Any]], workers: int, pythonpath: str | None, folder: Path,
          label: str) -> list[tuple[str, subprocess.Popen[str]]]:
    """Worker processes for ``tasks``, each with its share in a file of ``folder``."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    procs = []
    for w in range(workers):
        path = folder / f"{label}-{w}.jsonl"
        path.write_text("".join(json.dumps(t) + "\n" for t in tasks[w::workers]))
        procs.append((label, subprocess.Popen(
            [sys.executable, __file__, "--worker", str(path)], env=env,
            stdout=subprocess.PIPE, text=True,
            cwd=str(ROOT) if pythonpath is None else str(folder))))
    return procs


def collect(procs: list[tuple[str, subprocess.Popen[str]]]) -> list[dict[str, Any]]:
    rows = []
    for label, proc in procs:
        assert proc.stdout is not None
        for line in proc.stdout:
            rows.append({**json.loads(line), "code": label})
        proc.wait()
    return rows


def exported(ref: str, into: Path) -> Path:
    """herdphys as it was at ``ref``, exported into ``into``."""
    into.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", ref, "herdphys"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into


def table(rows: list[dict[str, Any]], codes: list[str]) -> str:
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        method, fences, mode, edge, _ = row["key"].split("|")
        groups[(method, fences, mode, edge, row["code"])].append(row)
    lines = ["| method | fences | mode | edge | code | runs | reached goal | runs with a cow "
             "outside | cow-seconds outside (mean) | farthest outside (m) | runs with a robot "
             "outside | robot-seconds outside (mean) | faults |",
             "|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    order = {c: i for i, c in enumerate(codes)}
    for key in sorted(groups, key=lambda k: (k[0], k[1], k[2], k[3], order[k[4]])):
        g = groups[key]
        n = len(g)
        lines.append(
            f"| {method_label(key[0])} | {key[1]} | {key[2]} | {key[3]} | {key[4]} | {n} | "
            f"{sum(r['reached'] for r in g)} | {sum(r['cow_s'] > 0 for r in g)} | "
            f"{sum(r['cow_s'] for r in g) / n:.1f} | {max(r['far'] for r in g):.1f} | "
            f"{sum(r['robot_s'] > 0 for r in g)} | {sum(r['robot_s'] for r in g) / n:.1f} | "
            f"{sum(r['fault'] is not None for r in g)} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--maps", type=int, default=30)
    parser.add_argument("--first-seed", type=int, default=8000)
    parser.add_argument("--methods", nargs="+", default=["potential_field"],
                        choices=METHODS)
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--duration", type=float, default=15000.0,
                        help="cut every run at this many simulated seconds (default 15000)")
    parser.add_argument("--before", default=None, metavar="REF",
                        help="also run the worlds with herdphys as at this git commit")
    parser.add_argument("--edge-fence", action="store_true",
                        help="add every contact-mode map with map.edge: fence")
    parser.add_argument("--across", nargs="+", default=["no", "yes"], choices=["no", "yes"],
                        help="maps without (no) and with (yes) fences across them")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="change every world as --set does (after the controller)")
    parser.add_argument("--workers", type=int, default=1, help="processes per code")
    args = parser.parse_args(argv)
    if args.worker is not None:
        return worker(args.worker)

    began = time.perf_counter()
    tasks: list[dict[str, Any]] = []
    fenced: list[dict[str, Any]] = []
    for k in range(args.maps):
        seed = args.first_seed + k
        for fences in (answer == "yes" for answer in args.across):
            for mode in args.modes:
                contact = mode == "contact"
                for method in args.methods:
                    key = f"{method}|{'yes' if fences else 'no'}|{mode}|open|{seed}"
                    tasks.append({"key": key, "text": world_text(
                        seed, fences, contact, method, args.duration, "open", args.set)})
                    if args.edge_fence and contact:
                        fenced.append({"key": key.replace("|open|", "|fence|"),
                                       "text": world_text(seed, fences, contact, method,
                                                          args.duration, "fence", args.set)})
    print(f"{len(tasks) + len(fenced)} worlds written in {time.perf_counter() - began:.0f} s",
          file=sys.stderr, flush=True)
    codes = ["this"]
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        procs = start(tasks + fenced, args.workers, None, folder, "this")
        if args.before is not None:
            old = (Path(args.before) if Path(args.before).is_dir()
                   else exported(args.before, folder / "before"))
            procs += start(tasks, args.workers, str(old), folder, args.before)
            codes.insert(0, args.before)
        rows = collect(procs)
    command = " ".join(["python tools/studies/edge_study.py", *(argv if argv is not None
                                                         else sys.argv[1:])])
    print(f"`{command}`: {len(rows)} runs in {time.perf_counter() - began:.0f} s\n")
    print(table(rows, codes))
    print("\nRuns with a cow outside the map (seed: cow-seconds, farthest m, robot-seconds):\n")
    for row in sorted(rows, key=lambda r: (r["key"], r["code"])):
        if row["cow_s"] > 0 or row["robot_s"] > 0 or row["fault"]:
            print(f"- {row['key']} [{row['code']}]: {row['cow_s']:.0f} cow s, "
                  f"{row['far']:.1f} m, {row['robot_s']:.0f} robot s"
                  + ("" if row["reached"] else ", goal not reached")
                  + (f", fault: {row['fault']}" if row["fault"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
