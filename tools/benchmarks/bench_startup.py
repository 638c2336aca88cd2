"""How fast herdphys starts: commands against a bare import of its heaviest dependencies.

    python tools/benchmarks/bench_startup.py [--repeats 7] [--only check run]

Each command runs in a fresh interpreter, best of ``--repeats``, interleaved with the bare
``python -c "import numpy, pymunk, yaml"`` so that a neighbour's load falls on both alike. The
targets: ``check`` within 2x the bare import, a short run within 3x, and ``import herdphys``
(its public names, each imported when first used) next to nothing. ``--only`` times the cases
whose names contain one of the words given (and the bare import), for a quicker look. Each
command runs once untimed first, so that the timings are of starts with the bytecode cached.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENV = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}
"""The commands' environment: with their bytecode cached, as an installed herdphys has it (an
environment that forbids writing it would time the compiling of every module at every start)."""


def timed(args: list[str]) -> float:
    start = time.perf_counter()
    done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, env=ENV)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed: {done.stderr}")
    return elapsed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--only", nargs="+", default=None, metavar="WORD",
                        help="only the cases whose names contain one of these words")
    args = parser.parse_args()
    py = sys.executable
    out = Path(tempfile.mkdtemp()) / "run"
    cases = {
        "bare import numpy, pymunk, yaml": [py, "-c", "import numpy, pymunk, yaml"],
        "import herdphys": [py, "-c", "import herdphys"],
        "herdphys --version": [py, "-m", "herdphys", "--version"],
        "herdphys --help (every command)": [py, "-m", "herdphys", "--help"],
        "check paper world": [py, "-m", "herdphys", "check", "worlds/paper-fixed-gain.yaml"],
        "run paper world, 10 steps": [py, "-m", "herdphys", "worlds/paper-fixed-gain.yaml",
                                      "--headless", "--quiet", "--force", "--out", str(out),
                                      "--set", "time.duration=10"],
        "run paper world, 100 s": [py, "-m", "herdphys", "worlds/paper-fixed-gain.yaml",
                                   "--headless", "--quiet", "--force", "--out", str(out),
                                   "--set", "time.duration=100"],
        "run paper world to B": [py, "-m", "herdphys", "worlds/paper-fixed-gain.yaml",
                                 "--headless", "--quiet", "--force", "--out", str(out)],
    }
    bare_name = next(iter(cases))
    if args.only:
        cases = {name: command for name, command in cases.items()
                 if name == bare_name or any(word in name for word in args.only)}
    best = {name: float("inf") for name in cases}
    for command in cases.values():    # once untimed: every module's bytecode is written
        timed(command)
    for _ in range(args.repeats):
        for name, command in cases.items():
            best[name] = min(best[name], timed(command))
    bare = best[bare_name]
    print(f"{'command':<34} {'best (s)':>9} {'x bare':>7}")
    for name, seconds in best.items():
        print(f"{name:<34} {seconds:>9.3f} {seconds / bare:>7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
