"""The run folder: ``world.yaml`` (resolved), ``trajectory.npz`` and ``metrics.json``.

Every file is written to a temporary name and renamed into place, so a reader never sees half a
file. ``world.yaml`` is written first and ``metrics.json`` last: a folder whose ``metrics.json``
says ``"complete": true`` holds a finished run; a failed or interrupted run still writes what it
recorded, with ``"complete": false``.

``trajectory.npz`` holds, per recorded step (every ``output.record_every`` steps, the first and
the last): ``step`` (T,), ``t`` (T,), ``cows`` (T, m, 2), ``cow_velocities`` (T, m, 2),
``robots`` (T, n, 2), ``robot_velocities`` (T, n, 2), ``herd_center`` (T, 2),
``path_deviation`` (T,), ``lead_distance`` (T,), ``danger_counts`` (T, k) cows inside each
region, ``contacts`` (T,) touching shape pairs (contact mode), one (T,) array per controller
telemetry value (``gain``, ...), and ``danger_names`` (k,).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from herdphys.errors import UsageError

if TYPE_CHECKING:
    from herdphys.sim import Simulation


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()
"""What ``open()`` would give a new file; mkstemp alone makes it owner-only (0600)."""


def _temporary_beside(path: Path) -> tuple[int, str]:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.fchmod(fd, _FILE_MODE)
    return fd, tmp


def atomic_write_bytes(path: Path, data: bytes) -> None:
    fd, tmp = _temporary_beside(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def atomic_savez(path: Path, arrays: dict[str, np.ndarray]) -> None:
    fd, tmp = _temporary_beside(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def prepare_run_folder(path: Path, force: bool) -> None:
    """Create the folder, refusing a non-empty one unless ``force``."""
    if path.exists() and not path.is_dir():
        raise UsageError(f"--out {path}: exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise UsageError(f"--out {path}: folder is not empty (use --force to overwrite)")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {path}: cannot create folder: {exc.strerror}") from None
    if force:
        for name in ("metrics.json", "trajectory.npz", "world.yaml"):
            (path / name).unlink(missing_ok=True)


class Recorder:
    """Keeps copies of the state every ``record_every`` steps (and on request)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.every = sim.world.output.record_every
        self.telemetry_names = sim.controller.telemetry_names
        self._rows: dict[str, list[Any]] = {key: [] for key in (
            "step", "t", "cows", "cow_velocities", "robots", "robot_velocities", "herd_center",
            "path_deviation", "lead_distance", "danger_counts", "contacts",
            *self.telemetry_names)}
        self.last_step = -1
        self.last_row: dict[str, Any] = {}

    def due(self) -> bool:
        return self.sim.state.step % self.every == 0

    def record(self) -> dict[str, Any]:
        """Copy the current state in; returns the row (what a live renderer draws)."""
        sim = self.sim
        state = sim.state
        if state.step == self.last_step:
            return self.last_row
        row: dict[str, Any] = {
            "step": state.step,
            "t": state.t,
            "cows": state.cows.copy(),
            "cow_velocities": state.cow_velocities.copy(),
            "robots": state.robots.copy(),
            "robot_velocities": state.robot_velocities.copy(),
            "herd_center": state.herd_center.copy(),
            "path_deviation": sim.metrics.deviation_now if sim.path else np.nan,
            "lead_distance": sim.metrics.lead_now if sim.path and sim.n else np.nan,
            "danger_counts": sim.metrics.counts.copy(),
            "contacts": sim.contact_count(),
        }
        for k, name in enumerate(self.telemetry_names):
            row[name] = float(sim.controller.telemetry[k])
        for key, value in row.items():
            self._rows[key].append(value)
        self.last_step = state.step
        self.last_row = row
        return row

    def arrays(self) -> dict[str, np.ndarray]:
        sim = self.sim
        m, n, k = sim.m, sim.n, len(sim.regions)
        shapes = {"cows": (0, m, 2), "cow_velocities": (0, m, 2), "robots": (0, n, 2),
                  "robot_velocities": (0, n, 2), "herd_center": (0, 2), "danger_counts": (0, k)}
        out: dict[str, np.ndarray] = {}
        for key, rows in self._rows.items():
            if rows:
                out[key] = np.asarray(rows) if key not in shapes else np.stack(rows)
            else:
                out[key] = np.zeros(shapes.get(key, (0,)))
        out["step"] = out["step"].astype(np.int64)
        out["contacts"] = out["contacts"].astype(np.int64)
        out["danger_counts"] = out["danger_counts"].astype(np.int64).reshape(len(out["t"]), k)
        out["danger_names"] = np.array(sim.regions.names, dtype=str)
        return out

    def save(self, path: Path) -> None:
        atomic_savez(path, self.arrays())


def load_trajectory(path: Path) -> dict[str, np.ndarray]:
    """Read ``trajectory.npz`` (a run folder or the file itself) into plain arrays."""
    path = Path(path)
    if path.is_dir():
        path = path / "trajectory.npz"
    with np.load(path, allow_pickle=False) as data:
        return {key: data[key] for key in data.files}
