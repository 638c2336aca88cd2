"""This tree's full step against another revision's, on the same machine, interleaved.

    python tools/benchmarks/bench_compare.py --baseline b692d97 [--cows 30 300]
                                  [--modes paper contact] [--repeats 5] [--seconds 2]

The baseline revision is checked out into a temporary git worktree; each measurement runs
``tools/benchmarks/bench.py``'s scaled paper world in a fresh interpreter with one tree or the
other on ``PYTHONPATH`` (the same installed dependencies), the two alternating so that a neighbour's
load falls on both alike; best of ``--repeats`` each. Prints steps/s of both and their ratio
(this tree / baseline): 1.00 is "as fast as the baseline".
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

MEASURE = """
import json, math, sys, warnings
warnings.filterwarnings("ignore")
from herdphys.io.loading import load_world
from herdphys.run import run_world
cows, mode, steps = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
radius = 25.0 * math.sqrt(cows / 30.0)
world = load_world(sys.argv[4], [
    f"herd.count={cows}", f"herd.start.radius={radius}",
    f"physics.collisions={'true' if mode == 'contact' else 'false'}",
    f"time.duration={steps}", "time.dt=1.0", "map.width=100000", "map.height=100000"])
world = world.model_copy(update={"goal": None})
run_world(world.model_copy(update={"time": world.time.model_copy(update={"duration": 50.0})}),
          record=True)
print(json.dumps(run_world(world, record=True).metrics["steps_per_second"]))
"""


def measure(tree: Path, cows: int, mode: str, steps: int) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree), "HERDPHYS_JIT": "always"}
    done = subprocess.run([sys.executable, "-c", MEASURE, str(cows), mode, str(steps),
                           str(tree / "worlds" / "paper-fixed-gain.yaml")],
                          cwd=tree, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"measuring in {tree} failed: {done.stderr}")
    return float(done.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, metavar="REV")
    parser.add_argument("--cows", type=int, nargs="+", default=[30, 300])
    parser.add_argument("--modes", nargs="+", default=["paper", "contact"],
                        choices=["paper", "contact"])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "baseline"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(base), args.baseline],
                       cwd=ROOT, check=True)
        try:
            print(f"{'mode':<8} {'cows':>5} {'this tree':>10} {'baseline':>10} {'ratio':>6}")
            for mode in args.modes:
                for cows in args.cows:
                    per_step = 12e-6 + 3e-9 * cows * cows
                    steps = max(200, int(args.seconds / per_step)) // (
                        4 if mode == "contact" else 1)
                    ours, theirs = 0.0, 0.0
                    for _ in range(args.repeats):
                        ours = max(ours, measure(ROOT, cows, mode, steps))
                        theirs = max(theirs, measure(base, cows, mode, steps))
                    print(f"{mode:<8} {cows:>5} {ours:>10.0f} {theirs:>10.0f} "
                          f"{ours / theirs:>6.2f}", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
