"""No orphans: a sweep's workers end when the sweep's process dies, however it dies."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import psutil
import pytest

from tests.conftest import PAPER_WORLD, ROOT, as_at_a_terminal

POLL = 0.1
POLLS = 3000          # a bound on polls, not a deadline: 300 s even if every poll were slow


def alive(process: psutil.Process) -> bool:
    try:
        return process.is_running() and process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def workers_of(parent: psutil.Process) -> list[psutil.Process]:
    """The parent's worker processes (spawned interpreters; not the resource tracker)."""
    found = []
    for child in parent.children(recursive=True):
        try:
            line = " ".join(child.cmdline())
        except psutil.Error:
            continue
        if "spawn_main" in line or "forkserver" in line:
            found.append(child)
    return found


def results_rows(out) -> int:
    path = out / "results.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.is_file() else 0


def start_sweep(out, executor: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "herdphys", "sweep", str(PAPER_WORLD), "--out", str(out),
         "--grid", "controller.k_L=2,4", "--seeds", "100", "--set", "time.duration=2000",
         "--workers", "2", "--executor", executor, "--quiet"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        preexec_fn=as_at_a_terminal)


@pytest.mark.parametrize(("executor", "how"), [
    ("processes", signal.SIGKILL),
    ("processes", signal.SIGTERM),
    ("processes", signal.SIGINT),
    ("dask-local", signal.SIGKILL),
], ids=["pool, SIGKILL", "pool, SIGTERM", "pool, Ctrl-C", "dask, SIGKILL"])
def test_no_worker_outlives_a_killed_sweep(tmp_path, executor, how):
    out = tmp_path / "sweep"
    proc = start_sweep(out, executor)
    parent = psutil.Process(proc.pid)
    family: list[psutil.Process] = []
    try:
        workers: list[psutil.Process] = []
        for _ in range(POLLS):
            workers = workers_of(parent)
            if len(workers) >= 2 and results_rows(out) >= 1:
                break
            assert proc.poll() is None, "the sweep ended before it could be killed"
            time.sleep(POLL)
        assert len(workers) >= 2 and results_rows(out) >= 1, "the sweep never got going"
        family = parent.children(recursive=True)    # workers, and helpers such as a tracker
        proc.send_signal(how)
        proc.wait()
        left = family
        for _ in range(POLLS):
            left = [p for p in family if alive(p)]
            if not left:
                break
            time.sleep(POLL)
        assert not left, f"still running after the parent died: {left}"
        assert results_rows(out) < 200          # it was killed mid-sweep
    finally:   # a failed test leaves nothing behind either
        if proc.poll() is None:
            proc.kill()
        for process in family:
            if alive(process):
                process.kill()
