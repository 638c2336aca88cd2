"""How far the approximate herd force is from the exact one, and what that does to a run.

    python tools/studies/farfield_study.py forces [--cows 300 1000 3000 10000 30000]
                                          [--thetas 0.3 0.5 0.6 0.7 0.9] [--settle 400]
                                          [--settled 1000]
    python tools/studies/farfield_study.py runs [--cows 1000] [--seeds 3] [--steps 4000]
    python tools/studies/farfield_study.py compare SWEEP_DIR [SWEEP_DIR ...]

``forces``: the relative error of the herd force, ``|F_approx - F_exact|`` over the RMS of
``|F_exact|`` (RMS over the cows, and the worst cow), on three layouts per herd size: the
placed start of the paper world at the paper's density; the same herd after ``--settle``
steps of an approximate run (contracting); and *settled*, the herd started in a 25 m disc
without spacing and run ``--settled`` steps, by when the paper-mode herd has its equilibrium
size (an RMS radius of about 15 m whatever its count: at 30 000 cows, some 40 cows a square
metre). Noise and robots are left out (the robots are exact in both).

``runs``: the paper world (Method 1) with ``--cows`` cows, the robot share of the paper's 5 per
30 cows and a 40 m start disc, run exact and approximate from the same seed for ``--steps``
steps; the largest distance between the two herd centres and between the two herd radii (RMS
distance of the cows from the centre) over the run, next to the same two numbers between two
exact runs of different seeds (how much the herd's own noise moves them).

``compare``: a sweep run with ``--grid herd.interaction=exact,approximate``: per Method 1
metric, the mean and 95% interval of each arm, and the mean of the per-seed difference
(approximate minus exact) with its 95% interval (paired by seed: the seeds are the same).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.experiments.batch.results import parse_cell, read_csv
from herdphys.experiments.batch.stats import summarize, summarize_proportion
from herdphys.io.loading import load_world
from herdphys.model.farfield import FarFieldForces
from herdphys.model.herd import herd_forces
from herdphys.schema.world import World

ROOT = Path(__file__).resolve().parents[2]
WORLD = ROOT / "worlds" / "paper-fixed-gain.yaml"
METRICS = ("reached_goal", "time_to_goal", "max_path_deviation", "fraction_outside_bounds",
           "mean_lead_distance", "danger_entries", "danger_cow_seconds", "min_cow_distance")


def paper_density_world(cows: int, interaction: str, steps: int) -> World:
    radius = 25.0 * math.sqrt(cows / 30.0)
    return load_world(WORLD, [f"herd.count={cows}", f"herd.start.radius={radius}",
                              f"herd.interaction={interaction}", f"time.duration={steps}",
                              "map.width=100000", "map.height=100000"])


def relative_error(cows: np.ndarray, theta: float, exact: np.ndarray) -> tuple[float, float]:
    approx = np.zeros_like(cows)
    FarFieldForces(len(cows), theta)(cows, np.zeros((0, 2)), 0.0225, 0.0732,
                                     np.zeros_like(cows), 0.0, 1.0, approx)
    error = np.hypot(*(approx - exact).T)
    scale = math.sqrt(float(np.mean(np.sum(exact * exact, axis=1))))
    return math.sqrt(float(np.mean(error * error))) / scale, float(error.max()) / scale


def forces(args: argparse.Namespace) -> None:
    print(f"{'cows':>6} {'layout':<14} " + " ".join(
        f"{'theta ' + format(t, 'g'):>20}" for t in args.thetas))
    print(f"{'':>6} {'':<14} " + " ".join(f"{'rms':>9} {'worst':>10}" for _ in args.thetas))
    for m in args.cows:
        sim = Simulation(paper_density_world(m, "approximate", args.settle + 1))
        layouts = {"start": sim.state.cows.copy()}
        for _ in range(args.settle):
            sim.step()
        layouts[f"after {args.settle}"] = sim.state.cows.copy()
        dense = paper_density_world(m, "approximate", args.settled + 1)
        assert dense.herd.start is not None
        herd = dense.herd.model_copy(update={
            "spacing": 0.0, "start": dense.herd.start.model_copy(update={"radius": 25.0})})
        sim = Simulation(dense.model_copy(update={"herd": herd}))
        for _ in range(args.settled):
            sim.step()
        layouts["settled"] = sim.state.cows.copy()
        for name, cows in layouts.items():
            exact = np.zeros_like(cows)
            herd_forces(cows, np.zeros((0, 2)), 0.0225, 0.0732, np.zeros_like(cows), 0.0, 1.0,
                        exact)
            cells = []
            for theta in args.thetas:
                rms, worst = relative_error(cows, theta, exact)
                cells.append(f"{rms:9.1e} {worst:10.1e}")
            print(f"{m:>6} {name:<14} " + " ".join(cells), flush=True)


def scaled_run_world(cows: int, interaction: str, steps: int, seed: int) -> World:
    robots = max(1, round(5 * cows / 30))
    return load_world(WORLD, [f"herd.count={cows}", "herd.start.radius=40",
                              f"robots.count={robots}", f"herd.interaction={interaction}",
                              f"time.duration={steps}", f"seed={seed}"])


def centre_and_radius(world: World, steps: int) -> tuple[np.ndarray, np.ndarray]:
    sim = Simulation(world)
    centres, radii = [], []
    for _ in range(steps):
        sim.step()
        if sim.goal_reached:
            break
        cows = sim.state.cows
        c = cows.mean(axis=0)
        centres.append(c)
        radii.append(math.sqrt(float(np.mean(np.sum((cows - c) ** 2, axis=1)))))
    return np.array(centres), np.array(radii)


def runs(args: argparse.Namespace) -> None:
    print(f"{args.cows} cows, {max(1, round(5 * args.cows / 30))} robots, {args.steps} steps: "
          "largest difference over the run")
    print(f"{'seed':>5} {'centre, approx-exact':>21} {'radius, approx-exact':>21} "
          f"{'centre, seed+1 (exact)':>23} {'radius, seed+1 (exact)':>23}")
    for seed in range(args.seeds):
        exact_c, exact_r = centre_and_radius(
            scaled_run_world(args.cows, "exact", args.steps, seed), args.steps)
        approx_c, approx_r = centre_and_radius(
            scaled_run_world(args.cows, "approximate", args.steps, seed), args.steps)
        other_c, other_r = centre_and_radius(
            scaled_run_world(args.cows, "exact", args.steps, seed + 1000), args.steps)
        n = min(len(exact_c), len(approx_c), len(other_c))
        dc = np.hypot(*(approx_c[:n] - exact_c[:n]).T).max()
        dr = np.abs(approx_r[:n] - exact_r[:n]).max()
        oc = np.hypot(*(other_c[:n] - exact_c[:n]).T).max()
        orr = np.abs(other_r[:n] - exact_r[:n]).max()
        print(f"{seed:>5} {dc:19.3f} m {dr:19.3f} m {oc:21.3f} m {orr:21.3f} m", flush=True)


def compare(args: argparse.Namespace) -> None:
    for folder in args.sweeps:
        rows = [r for r in read_csv(Path(folder) / "results.csv") if r["status"] == "ok"]
        arms: dict[str, dict[int, dict[str, str]]] = {}
        for row in rows:
            arms.setdefault(row["herd.interaction"], {})[int(row["seed_index"])] = row
        exact, approx = arms["exact"], arms["approximate"]
        seeds = sorted(set(exact) & set(approx))
        cows = exact[seeds[0]]["cows"]
        print(f"{folder}: {cows} cows, {len(seeds)} seeds paired")
        print(f"  {'metric':<24} {'exact (95% interval)':>30} {'approximate (95% interval)':>30}"
              f" {'approx - exact, paired':>32}")
        for name in METRICS:
            cells = []
            values = {}
            for label, arm in (("exact", exact), ("approximate", approx)):
                xs = [parse_cell(arm[s][name]) for s in seeds]
                values[label] = xs
                present = [x for x in xs if x is not None]
                if name == "reached_goal":
                    est = summarize_proportion([bool(x) for x in present])
                else:
                    est = summarize([float(x) for x in present])
                cells.append(_interval(est.mean, est.low, est.high))
            pairs = [(a, e) for a, e in zip(values["approximate"], values["exact"], strict=True)
                     if a is not None and e is not None]
            diff = summarize([float(a) - float(e) for a, e in pairs])
            cells.append(_interval(diff.mean, diff.low, diff.high))
            print(f"  {name:<24} {cells[0]:>30} {cells[1]:>30} {cells[2]:>32}")


def _interval(mean: float | None, low: float | None, high: float | None) -> str:
    if mean is None:
        return "-"
    if low is None or high is None:
        return f"{mean:.4g}"
    return f"{mean:.4g} [{low:.4g}, {high:.4g}]"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    f = sub.add_parser("forces")
    f.add_argument("--cows", type=int, nargs="+", default=[300, 1000, 3000, 10_000, 30_000])
    f.add_argument("--thetas", type=float, nargs="+", default=[0.3, 0.5, 0.6, 0.7, 0.9])
    f.add_argument("--settle", type=int, default=400)
    f.add_argument("--settled", type=int, default=1000)
    r = sub.add_parser("runs")
    r.add_argument("--cows", type=int, default=1000)
    r.add_argument("--seeds", type=int, default=3)
    r.add_argument("--steps", type=int, default=4000)
    c = sub.add_parser("compare")
    c.add_argument("sweeps", nargs="+")
    args = parser.parse_args()
    {"forces": forces, "runs": runs, "compare": compare}[args.command](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
