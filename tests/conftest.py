"""Shared helpers: worlds written on the fly, the repository's paths, running the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
WORLDS = ROOT / "worlds"
PAPER_WORLD = WORLDS / "paper-fixed-gain.yaml"

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


def minimal_world(**sections: Any) -> dict[str, Any]:
    """A small valid world (a herd, no robots) with sections replaced or added."""
    world: dict[str, Any] = {
        "name": "test",
        "seed": 1,
        "map": {"width": 200, "height": 200},
        "time": {"dt": 1.0, "duration": 100},
        "physics": {"collisions": False},
        "herd": {"count": 10, "start": {"center": [100, 100], "radius": 10}},
        "robots": {"count": 0},
        "controller": {"method": "hold"},
        "output": {"record_every": 1},
    }
    world.update(sections)
    return world


@pytest.fixture
def write_world(tmp_path: Path) -> Callable[..., Path]:
    """Write a world mapping (or raw text) to a YAML file and return its path."""
    counter = iter(range(10_000))

    def write(world: dict[str, Any] | str, name: str | None = None) -> Path:
        path = tmp_path / (name or f"world{next(counter)}.yaml")
        text = world if isinstance(world, str) else yaml.safe_dump(world, sort_keys=False)
        path.write_text(text)
        return path

    return write


def run_cli(*args: str | Path, cwd: Path | None = None, display: bool = True
            ) -> subprocess.CompletedProcess[str]:
    """Run ``python -m herdphys ARGS`` in a fresh process.

    ``display=True`` gives it SDL's dummy video driver (a window that draws nowhere);
    ``display=False`` a machine with no display at all.
    """
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    if not display:
        env.pop("SDL_VIDEODRIVER")
    return subprocess.run(
        [sys.executable, "-m", "herdphys", *map(str, args)],
        capture_output=True, text=True, cwd=cwd or ROOT, env=env,
    )


def cpu_seconds(pid: int) -> float:
    """CPU time a process has used (Linux /proc): progress that a busy machine cannot fake."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def as_at_a_terminal() -> None:
    """``preexec_fn`` of a child that a test stops with Ctrl-C: SIGINT as a terminal's
    foreground process has it, even when the tests themselves run in the background (where
    the shell starts them with SIGINT ignored, and a child would inherit that)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def wait_for(condition: Callable[[], bool], proc: subprocess.Popen[str]) -> None:
    """Poll until ``condition`` holds or the process ends (no wall-clock deadline)."""
    import time

    while not condition() and proc.poll() is None:
        time.sleep(0.05)


def let_it_work(proc: subprocess.Popen[str], cpu: float) -> None:
    """Wait until the process has done ``cpu`` more seconds of work (or ended)."""
    start = cpu_seconds(proc.pid)
    wait_for(lambda: cpu_seconds(proc.pid) - start >= cpu, proc)

