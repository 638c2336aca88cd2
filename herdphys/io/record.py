"""The run folder: ``world.yaml`` (resolved), ``trajectory.npz`` and ``metrics.json``.

Every file is written to a temporary name and renamed into place, so a reader never sees half a
file. ``world.yaml`` is written first and ``metrics.json`` last: a folder whose ``metrics.json``
says ``"complete": true`` holds a finished run; a failed or interrupted run still writes what it
recorded, with ``"complete": false``.

``trajectory.npz`` holds, per recorded step (every ``output.record_every`` steps, the first and
the last), one array per column of :class:`herdphys.schema.rows.Row` (``step``, ``t``, ``cows``
(T, m, 2), ``robots`` (T, n, 2), ``robot_headings`` (T, n), ``herd_center`` (T, 2),
``path_deviation``, ``danger_counts``
(T, k), ``contacts``, ``last_strike`` (T, m), ...), one (T,) array per controller telemetry
value (``gain``, ...), ``danger_names`` (k,), ``telemetry_names`` and ``telemetry_fields``
(each value's unit and labels as declared, :class:`~herdphys.schema.rows.Telemetry`). With
``output.record_cows`` set to a subset, the per-cow arrays hold only those cows, ``m`` is their
number, and ``cow_ids`` (m,) says which they are; the herd centre and the counts are still the
whole herd's.
``cow_roles`` (T, m) (uint8: 0 a follower, 1 an evader that fears the robots) and
``cow_flight_seconds`` (T,) are written only when some cow may fear the robots
(``herd.robots_as`` not ``member``); reading a trajectory without them gives every cow 0 and
NaN.

``events.npz`` (contact mode) holds every robot-cow contact begun, one row each as it happened,
whatever ``record_every`` is: ``t`` (s), ``robot``, ``cow``, ``speed`` (the robot's speed toward
the cow, m/s), ``impulse`` (the impact impulse, N s), ``strike`` (bool) and where the two
were (``robot_x``, ``robot_y``, ``cow_x``, ``cow_y``, m), sorted by time, robot and cow
(:class:`herdphys.engine.contacts.ContactLog`). A folder written before it, or a paper-mode
run, has none: :func:`load_events` then gives empty columns.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from herdphys.engine.contacts import ContactLog
from herdphys.schema.errors import UsageError
from herdphys.schema.rows import (
    COLUMNS,
    COW_IDS_KEY,
    LEFT_OUT_WITHOUT,
    NAMES_KEY,
    TELEMETRY_FIELDS_KEY,
    TELEMETRY_KEY,
    Needs,
    Row,
    declared,
    empty_column,
)

if TYPE_CHECKING:
    from herdphys.engine.sim import Simulation
    from herdphys.schema.world import World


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
    from herdphys.io.out_folder import check_out_folder, make_out_folder

    check_out_folder(path, force)
    make_out_folder(path)
    if force:
        for name in ("metrics.json", "trajectory.npz", "events.npz", "world.yaml"):
            (path / name).unlink(missing_ok=True)


class Recorder:
    """Keeps a :class:`~herdphys.schema.rows.Row` of the state every ``record_every`` steps (and on
    request), and writes them as ``trajectory.npz``, one array per column."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.every = sim.world.output.record_every
        self.telemetry_names = sim.controller.telemetry_names
        self.rows: list[Row] = []
        self.last_step = -1
        self.last_row: Row | None = None
        ids = sim.world.output.recorded_cows(sim.m)
        self.cow_ids: np.ndarray | None = (
            None if sim.world.output.record_cows == "all" else np.array(ids, dtype=np.int64))
        """The recorded cows' ids; None: every cow."""
        self._cows = slice(ids.start, ids.stop, ids.step)
        """The recorded cows as a slice of the herd's arrays (a range of ids is one)."""
        self._no_strikes = np.full(len(ids), np.nan)
        self._roles = not sim.perception.members
        """Whether some cow may fear the robots (then each row holds the cows' roles)."""
        self._no_roles = np.zeros(len(ids), np.uint8)
        self.log = None if sim.sensor is None else ContactLog()
        """Every robot-cow contact begun (contact mode), saved as ``events.npz``."""
        if sim.sensor is not None:
            sim.sensor.log = self.log
        self.left_out = frozenset(
            c.name for c in COLUMNS if c.needs in LEFT_OUT_WITHOUT and not self._has(c.needs))
        """The columns this run does not write (:data:`~herdphys.schema.rows.LEFT_OUT_WITHOUT`)."""

    def _has(self, needs: Needs) -> bool:
        """Whether this run has what a left-out-without column needs."""
        return {"roles": self._roles}.get(needs, True)

    def due(self) -> bool:
        return self.sim.state.step % self.every == 0

    def record(self) -> Row:
        """Copy the current state in; returns the row (what a live renderer draws)."""
        sim = self.sim
        state = sim.state
        if state.step == self.last_step and self.last_row is not None:
            return self.last_row
        metrics = sim.metrics
        sensor = sim.sensor
        has_path = sim.geometry.path is not None
        cows = self._cows
        row = Row(
            step=state.step,
            t=state.t,
            cows=state.cows[cows].copy(),
            cow_velocities=state.cow_velocities[cows].copy(),
            robots=state.robots.copy(),
            robot_velocities=state.robot_velocities.copy(),
            robot_commands=state.commands.copy(),
            robot_headings=state.robot_headings.copy(),
            herd_center=state.herd_center.copy(),
            path_deviation=metrics.deviation_now if has_path else np.nan,
            lead_distance=metrics.lead_now if has_path and sim.n else np.nan,
            formation_error=(metrics.formation_error_now
                             if sim.formation.rigid and sim.n > 1 else np.nan),
            danger_counts=metrics.counts.copy(),
            contacts=len(state.contacts),
            robot_cow_strikes=metrics.strikes_so_far,
            leader_blocked_seconds=metrics.leader_blocked_so_far,
            last_strike=(sensor.last_strike[cows].copy() if sensor is not None
                         else self._no_strikes),
            cow_roles=(sim.perception.evader[cows].astype(np.uint8) if self._roles
                       else self._no_roles),
            cow_flight_seconds=metrics.flight_so_far if self._roles else np.nan,
            telemetry={name: float(sim.controller.telemetry[k])
                       for k, name in enumerate(self.telemetry_names)},
        )
        self.rows.append(row)
        self.last_step = state.step
        self.last_row = row
        return row

    def arrays(self) -> dict[str, np.ndarray]:
        """The rows as ``trajectory.npz`` holds them: one array per column and telemetry value,
        with ``danger_names`` and ``telemetry_names``."""
        sim, rows = self.sim, self.rows
        out: dict[str, np.ndarray] = {}
        for column in COLUMNS:
            if column.name in self.left_out:
                continue
            if rows:
                out[column.name] = np.array([getattr(r, column.name) for r in rows],
                                            dtype=column.dtype)
            else:
                out[column.name] = empty_column(column, 0, len(self._no_strikes), sim.n,
                                                len(sim.geometry.regions))
        for name in self.telemetry_names:
            out[name] = np.array([r.telemetry[name] for r in rows], dtype=np.float64)
        out[NAMES_KEY] = np.array(sim.geometry.regions.names, dtype=str)
        out[TELEMETRY_KEY] = np.array(self.telemetry_names, dtype=str)
        out[TELEMETRY_FIELDS_KEY] = np.array(
            [json.dumps(t.fields()) for t in declared(self.telemetry_names)], dtype=str)
        if self.cow_ids is not None:
            out[COW_IDS_KEY] = self.cow_ids.copy()
        return out

    def save(self, path: Path) -> None:
        atomic_savez(path, self.arrays())

    def save_events(self, path: Path) -> None:
        """Write ``events.npz`` (contact mode only; a paper-mode run writes none)."""
        if self.log is not None:
            atomic_savez(path, self.log.arrays())


def load_events(run_dir: Path) -> dict[str, np.ndarray]:
    """A run folder's ``events.npz``; empty columns where it has none (paper mode, or written
    before the events were)."""
    path = Path(run_dir) / "events.npz"
    if not path.is_file():
        return {name: np.zeros(0, dtype=dtype) for name, dtype in ContactLog.COLUMNS}
    with np.load(path, allow_pickle=False) as data:
        return {key: data[key] for key in data.files}


def read_run_folder(run_dir: Path) -> tuple[World, dict[str, np.ndarray]]:
    """A saved run's resolved world and trajectory, for drawing it again without simulating;
    a folder that is not a run, or recorded nothing, is one line (:class:`UsageError`)."""
    from herdphys.io.loading import load_world

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise UsageError(f"{run_dir}: no such run folder")
    for name in ("world.yaml", "trajectory.npz"):
        if not (run_dir / name).is_file():
            raise UsageError(f"{run_dir}: not a run folder (no {name})")
    world = load_world(run_dir / "world.yaml")
    try:
        trajectory = load_trajectory(run_dir)
    except (OSError, ValueError) as exc:
        raise UsageError(f"{run_dir / 'trajectory.npz'}: cannot read: {exc}") from None
    if len(trajectory.get("t", ())) == 0:
        raise UsageError(f"{run_dir}: the run recorded nothing")
    return world, trajectory


def load_trajectory(path: Path) -> dict[str, np.ndarray]:
    """Read ``trajectory.npz`` (a run folder or the file itself) into plain arrays."""
    path = Path(path)
    if path.is_dir():
        path = path / "trajectory.npz"
    with np.load(path, allow_pickle=False) as data:
        return {key: data[key] for key in data.files}
