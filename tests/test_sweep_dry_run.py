"""A sweep's ``--dry-run`` prints a first run that works as printed, plugins included; the
docs' way of reading ``results.csv`` needs nothing herdphys does not install."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys

from tests.conftest import ROOT, WORLDS, run_cli


def test_the_dry_run_s_first_run_names_the_plugin_it_needs_and_runs_as_printed(tmp_path):
    plugin = ROOT / "tests" / "plugins" / "drive.py"
    done = run_cli("sweep", WORLDS / "crossing.yaml", "--plugin", plugin, "--grid",
                   "controller={method: drive, velocity: [0.5, 0]},{method: drive}",
                   "--set", "time.duration=20", "--out", tmp_path / "sweep", "--dry-run",
                   cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (line,) = [x for x in done.stdout.splitlines() if x.startswith("first run alone: ")]
    args = shlex.split(line.removeprefix("first run alone: "))
    assert args[:3] == ["python", "-m", "herdphys"]
    assert args[args.index("--plugin") + 1] == str(plugin)
    ran = subprocess.run([sys.executable, *args[1:], "--quiet", "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert ran.returncode == 0, ran.stderr
    assert not (tmp_path / "sweep").exists()


def test_the_sweep_docs_read_results_csv_without_pandas(tmp_path):
    done = run_cli("sweep", WORLDS / "paper-fixed-gain.yaml", "--grid", "controller.k_L=2,3",
                   "--grid", "physics.collisions=false", "--set", "time.duration=30",
                   "--seeds", "2", "--out", tmp_path / "sweeps" / "gain", "--workers", "1",
                   "--quiet")
    assert done.returncode == 0, done.stderr
    text = (ROOT / "docs" / "sweeps.md").read_text()
    start = text.index("Read it with Python's own `csv` module")
    (block,) = re.findall(r"```python\n(.*?)```", text[start:start + 1500], re.S)[:1]
    assert "pandas" not in block
    ran = subprocess.run([sys.executable, "-c", "import sys; sys.modules['pandas'] = None\n"
                          + block], capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.splitlines()[0].startswith("2 Estimate(n=2, mean=")
