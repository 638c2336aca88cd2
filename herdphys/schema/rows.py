"""The one schema of a recorded row, shared by the recorder, ``trajectory.npz``, the renderer
and the plots.

A :class:`Row` is the state of a run at one recorded step. Its fields are declared once below,
each with what it is (:class:`Column`: the array it becomes in ``trajectory.npz``, its label and
unit in the frame's panel, and when it means something), so that the recorder writes, and the
renderer, the timeline and the plots read, the same names. A controller's telemetry (``gain``,
...) travels in :attr:`Row.telemetry` and is saved as one (T,) array per name; each value is
declared once as a :class:`Telemetry` (its name, unit and labels), which the recorder saves
beside the names (``telemetry_fields``) for the renderer and the plots to read.

The per-cow columns (``cows``, ``cow_velocities``, ``last_strike``, ``cow_roles``) hold the
recorded cows only: every cow by default, or the subset ``output.record_cows`` names, whose ids
a saved trajectory keeps in ``cow_ids`` (:func:`cow_ids`). The other columns (the herd centre, the
danger counts, ...) are the simulation's, over the whole herd.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np


class Telemetry(str):
    """One per-step value a controller or layer exposes, declared once: its name (this string
    itself, so a declaration stands wherever a name does: ``telemetry_names``, a row's keys),
    its ``unit`` (``m``; empty for a gain, a count or a flag), its ``label`` in the frame's panel
    (``k_L(s_min)``; empty: the name with spaces), its ``tex`` label on the plots' axes
    (matplotlib's mathtext, ``gain $k_L$``; empty: the label), the ``digits`` the panel
    shows (None: three figures, or one decimal with a unit), ``stands_for``, the controller's
    field it is the running value of (``k_L``: the panel shows it instead of the field's
    constant), and ``bound``, whether the plots draw the path's bound ``d`` beside it (a
    distance the method compares with ``d``)."""

    unit: str
    label: str
    tex: str
    digits: int | None
    stands_for: str
    bound: bool

    def __new__(cls, name: str, unit: str = "", label: str = "", tex: str = "",
                digits: int | None = None, stands_for: str = "", bound: bool = False
                ) -> Telemetry:
        self = super().__new__(cls, name)
        self.unit, self.label, self.tex, self.digits = unit, label, tex, digits
        self.stands_for, self.bound = stands_for, bound
        return self

    def __reduce__(self) -> tuple[Any, ...]:
        return (Telemetry, (str(self), *self._declared()))

    def _declared(self) -> tuple[Any, ...]:
        return (self.unit, self.label, self.tex, self.digits, self.stands_for, self.bound)

    @classmethod
    def of(cls, name: str) -> Telemetry:
        """``name``'s declaration: itself if it is one, else a value with no unit."""
        return name if isinstance(name, Telemetry) else cls(name)

    def renamed(self, name: str) -> Telemetry:
        """The same value under another name (a layer's, prefixed with the layer's name)."""
        return Telemetry(name, *self._declared())

    @property
    def panel_label(self) -> str:
        """Its name in the frame's panel."""
        return self.label or self.replace("_", " ")

    @property
    def axis_label(self) -> str:
        """Its label on a plot's axis, with the unit in brackets."""
        text = self.tex or self.panel_label
        return f"{text} ({self.unit})" if self.unit else text

    def fields(self) -> dict[str, Any]:
        """What ``trajectory.npz`` keeps of it (:data:`TELEMETRY_FIELDS_KEY`)."""
        return {"name": str(self), "unit": self.unit, "label": self.label, "tex": self.tex,
                "digits": self.digits, "stands_for": self.stands_for, "bound": self.bound}


def declared(names: Iterable[str]) -> tuple[Telemetry, ...]:
    """Each telemetry name as its declaration (a plain name: no unit)."""
    return tuple(Telemetry.of(name) for name in names)


Per = Literal["step", "cow", "robot", "region", "cow_scalar", "robot_scalar"]
"""What one row holds of a column: a number, (m, 2) per cow, (n, 2) per robot, (k,) per
danger region, (m,) one number per cow, or (n,) one number per robot."""
Needs = Literal["", "path", "leader", "formation", "danger", "contact", "roles"]
"""When a column means something: always, with a path, with a leader on a path, with a rigid
formation of several robots, with danger regions, in contact mode, with cows that may fear the
robots (``herd.robots_as`` not ``member``)."""
LEFT_OUT_WITHOUT: frozenset[Needs] = frozenset({"roles"})
"""Needs whose columns a run without them leaves out of ``trajectory.npz`` (reading fills them
back with their empty value, :func:`complete_trajectory`): a herd of members records no roles,
so its files, and those written before the roles were, stay as they were."""


@dataclass(frozen=True)
class Column:
    """One field of a row and of ``trajectory.npz``."""

    name: str
    per: Per
    dtype: type
    meaning: str
    label: str = ""
    """The frame panel's label; empty: not shown in the panel."""
    unit: str = ""
    needs: Needs = ""


def _col(per: Per, dtype: type, meaning: str, label: str = "", unit: str = "",
         needs: Needs = "") -> dict[str, Any]:
    """A row field's metadata: what :class:`Column` it is."""
    return {"column": (per, dtype, meaning, label, unit, needs)}


@dataclass(frozen=True)
class Row:
    """The state of a run at one recorded step (arrays are copies: a row may be kept)."""

    step: int = field(metadata=_col("step", np.int64, "simulation step"))
    t: float = field(metadata=_col("step", np.float64, "simulation time (s)"))
    cows: np.ndarray = field(metadata=_col("cow", np.float64, "cow positions (m)"))
    cow_velocities: np.ndarray = field(
        metadata=_col("cow", np.float64, "cow velocities (m/s)"))
    robots: np.ndarray = field(
        metadata=_col("robot", np.float64, "robot positions (m); robot 0 leads"))
    robot_velocities: np.ndarray = field(
        metadata=_col("robot", np.float64, "robot velocities (m/s)"))
    robot_commands: np.ndarray = field(
        metadata=_col("robot", np.float64, "robot velocity commands of the last step (m/s)"))
    robot_headings: np.ndarray = field(metadata=_col(
        "robot_scalar", np.float64,
        "robot headings (rad, counter-clockwise from +x, not wrapped; NaN: holonomic)"))
    herd_center: np.ndarray = field(metadata=_col("step", np.float64, "herd centre (m)"))
    path_deviation: float = field(metadata=_col(
        "step", np.float64, "herd centre's distance from the path (m)", "deviation", " m",
        "path"))
    lead_distance: float = field(metadata=_col(
        "step", np.float64, "s(leader) - s(herd centre) (m)", "lead", " m", "leader"))
    formation_error: float = field(metadata=_col(
        "step", np.float64, "followers' mean distance from their slots (m)",
        "formation error", " m", "formation"))
    danger_counts: np.ndarray = field(metadata=_col(
        "region", np.int64, "cows inside each danger region", "in danger", "", "danger"))
    contacts: int = field(metadata=_col(
        "step", np.int64, "touching pairs of bodies", "contacts", "", "contact"))
    robot_cow_strikes: int = field(metadata=_col(
        "step", np.int64, "robot-cow strikes so far", "strikes", "", "contact"))
    leader_blocked_seconds: float = field(metadata=_col(
        "step", np.float64, "time the leader was blocked so far (s)", "leader blocked", " s",
        "contact"))
    last_strike: np.ndarray = field(metadata=_col(
        "cow_scalar", np.float64, "time of each cow's latest strike (s; NaN: never)"))
    cow_roles: np.ndarray = field(metadata=_col(
        "cow_scalar", np.uint8,
        "each cow's role, from this step on: 0 a follower (the robots are herd members to it), "
        "1 an evader (it fears them); absent from a run whose robots are members to every cow",
        needs="roles"))
    cow_flight_seconds: float = field(metadata=_col(
        "step", np.float64,
        "cow-seconds inside the flight zone of a robot the cow fears, so far; absent from a run "
        "whose robots are members to every cow", needs="roles"))
    telemetry: Mapping[str, float] = field(default_factory=dict)
    """The controller's per-step values (``gain``, ...), by name."""

    @classmethod
    def of(cls, **values: Any) -> Row:
        """A row from some of its columns, the others empty (NaN, 0 or no entries): for
        drawing a hand-made state."""
        cows = np.asarray(values.get("cows", np.zeros((0, 2))), dtype=float).reshape(-1, 2)
        robots = np.asarray(values.get("robots", np.zeros((0, 2))), dtype=float).reshape(-1, 2)
        full: dict[str, Any] = {"cows": cows, "robots": robots}
        for column in COLUMNS:
            if column.name in values or column.name in full:
                continue
            empty = empty_column(column, 1, len(cows), len(robots), 0)[0]
            full[column.name] = empty if empty.ndim else empty.item()
        if "herd_center" not in values and len(cows):
            full["herd_center"] = cows.mean(axis=0)
        full.update({k: v for k, v in values.items() if k not in ("cows", "robots")})
        return cls(**full)

    def __getitem__(self, name: str) -> Any:
        """A column or a telemetry value by name (``row["gain"]``)."""
        if name in COLUMN_NAMES:
            return getattr(self, name)
        return self.telemetry[name]


COLUMNS: tuple[Column, ...] = tuple(
    Column(f.name, *f.metadata["column"]) for f in dataclasses.fields(Row)
    if "column" in f.metadata)
COLUMN_NAMES = frozenset(c.name for c in COLUMNS)
PANEL_COLUMNS = tuple(c for c in COLUMNS if c.label)
NAMES_KEY = "danger_names"
TELEMETRY_KEY = "telemetry_names"
TELEMETRY_FIELDS_KEY = "telemetry_fields"
"""Each telemetry value's declaration (:meth:`Telemetry.fields`) as one JSON text, in the order
of ``telemetry_names``; absent from files written before telemetry declared units."""
COW_IDS_KEY = "cow_ids"
"""The recorded cows' ids (int64, ascending), in a trajectory that holds only some of the herd
(``output.record_cows``); absent when it holds every cow."""


def cow_ids(trajectory: Mapping[str, np.ndarray]) -> np.ndarray:
    """The ids of the cows whose columns a saved trajectory holds (all of them: 0 to m - 1,
    unless it says otherwise)."""
    if COW_IDS_KEY in trajectory:
        return np.asarray(trajectory[COW_IDS_KEY], dtype=np.int64)
    cows = trajectory["cows"]
    return np.arange(cows.shape[1] if cows.ndim == 3 else 0, dtype=np.int64)


def empty_column(column: Column, steps: int, m: int, n: int, k: int) -> np.ndarray:
    """A column's array for ``steps`` rows (NaN or 0): what an old trajectory lacks."""
    shape: tuple[int, ...] = {
        "step": (steps,), "cow": (steps, m, 2), "robot": (steps, n, 2),
        "region": (steps, k), "cow_scalar": (steps, m), "robot_scalar": (steps, n)}[column.per]
    if column.name == "herd_center":
        shape = (steps, 2)
    fill = np.nan if column.dtype is np.float64 else 0
    return np.full(shape, fill, dtype=column.dtype)


def telemetry_names(trajectory: Mapping[str, np.ndarray]) -> tuple[Telemetry, ...]:
    """The telemetry arrays of a saved trajectory, as declared (older files: without units;
    older still: every other (T,) array)."""
    if TELEMETRY_FIELDS_KEY in trajectory:
        return tuple(Telemetry(**json.loads(str(x))) for x in trajectory[TELEMETRY_FIELDS_KEY])
    if TELEMETRY_KEY in trajectory:
        return declared(str(x) for x in trajectory[TELEMETRY_KEY])
    steps = len(trajectory["t"])
    return declared(key for key, value in trajectory.items()
                    if key not in COLUMN_NAMES and key not in (NAMES_KEY, COW_IDS_KEY)
                    and value.shape == (steps,))


def complete_trajectory(trajectory: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A saved trajectory with every column present (older files lack the newer ones)."""
    out = dict(trajectory)
    steps = len(out["t"])
    m = out["cows"].shape[1] if out["cows"].ndim == 3 else 0
    n = out["robots"].shape[1] if out["robots"].ndim == 3 else 0
    k = len(out.get(NAMES_KEY, ()))
    for column in COLUMNS:
        if column.name not in out:
            out[column.name] = empty_column(column, steps, m, n, k)
    return out


def rows_of(trajectory: Mapping[str, np.ndarray]) -> Iterator[Row]:
    """A saved trajectory as the rows a run handed its observers."""
    full = complete_trajectory(trajectory)
    names = telemetry_names(trajectory)
    for i in range(len(full["t"])):
        values = {c.name: full[c.name][i] for c in COLUMNS}
        values["step"] = int(values["step"])
        values["t"] = float(values["t"])
        yield Row(**values, telemetry={name: float(full[name][i]) for name in names})
