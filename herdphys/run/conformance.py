"""Does a controller (or layer) conform to the interface? A checker in the spirit of
Gymnasium's ``check_env``, behind ``python -m herdphys check-controller NAME``.

The controller runs for ``steps`` steps in both modes on a small world that has everything a
controller may need (a path, a goal, a danger region, a fence, a few robots), or on a world the
user gives, and these are checked, in order:

1. ``builds``: its spec validates with its defaults (or the world's values), and it builds and
   resets;
2. ``commands``: every step it fills the (n, 2) command array with finite numbers, its
   telemetry has one finite value per name, and its way on (``way_on``), if it gives one, is
   a unit vector of two numbers;
3. ``state untouched``: it does not write into the state it is given (the state's arrays are
   made read-only while it runs, and compared before and after);
4. ``deterministic``: two runs with one seed give the same bits (the first differing step is
   named);
5. ``cost``: its median time per call, with compiled kernels (reported, never a failure).

:func:`check_controller` returns a :class:`Report`; the command prints it and exits 0 when
every check passes, 1 naming the first that failed.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from herdphys.controllers.base import CONTROLLERS, LAYERS, Controller
from herdphys.io.loading import parse_world, read_world_file
from herdphys.model.state import SimState
from herdphys.schema.errors import HerdphysError, SimulationError, UsageError

CHECKS = ("builds", "commands", "state untouched", "deterministic")


def check_world(steps: int) -> dict[str, Any]:
    """The small world every check runs on unless another is given."""
    return {
        "name": "check-controller",
        "seed": 3,
        "map": {"width": 160, "height": 100},
        "time": {"dt": 1.0, "duration": float(steps)},
        "herd": {"count": 16, "start": {"center": [40, 50], "radius": 8}},
        "robots": {"count": 3, "start": {"center": [55, 50], "radius": 3}},
        "path": {"waypoints": [[40, 50], [100, 50], [140, 80]], "bound": 20},
        "danger": [{"name": "pond", "circle": {"center": [95, 20], "radius": 10}}],
        "fences": [{"polyline": [[20, 65], [120, 65]]}],
        "goal": {"center": [140, 80], "radius": 10},
        "controller": {"method": "fixed_gain"},   # what a layer is stacked on (the docs')
        "output": {"record_every": 1},
    }


@dataclass
class Outcome:
    """One mode's checks: which passed, which failed and why, and the cost per call."""

    mode: str
    passed: list[str] = field(default_factory=list)
    failed: tuple[str, str] | None = None
    """(check, what went wrong)."""
    us_per_call: float | None = None
    """Median time of one call (compiled kernels)."""


@dataclass
class Report:
    name: str
    world: str
    outcomes: list[Outcome]

    @property
    def conforms(self) -> bool:
        return all(o.failed is None for o in self.outcomes)

    def lines(self) -> list[str]:
        out = [f"check-controller {self.name} on {self.world}"]
        for o in self.outcomes:
            text = f"  {o.mode + ' mode:':<14} " + " · ".join(f"{c} ok" for c in o.passed)
            if o.us_per_call is not None:
                text += f" · cost {o.us_per_call:.1f} us per call"
            out.append(text)
            if o.failed is not None:
                out.append(f"  FAIL {o.mode} mode: {o.failed[0]}: {o.failed[1]}")
        out.append("conforms" if self.conforms else "does not conform")
        return out


class _Failed(Exception):
    def __init__(self, check: str, message: str) -> None:
        super().__init__(message)
        self.check = check
        self.message = message


def _state_arrays(state: SimState) -> dict[str, np.ndarray]:
    """Every array a controller can reach through the state, by the name a user reads."""
    arrays = {
        "state.positions": state.positions, "state.velocities": state.velocities,
        "state.herd_center": state.herd_center, "state.commands": state.commands,
        "state.blocked": state.blocked, "state.blocked_seconds": state.blocked_seconds,
        "state.speed_limited": state.speed_limited, "state.turn_limited": state.turn_limited,
        "state.robot_headings": state.robot_headings,
        "state.robot_fence.points": state.robot_fence.points,
        "state.robot_fence.gaps": state.robot_fence.gaps,
        "state.robot_fence.normals": state.robot_fence.normals,
        "state.contacts": state.contacts._ints, "state.contacts (normal, impulse)":
            state.contacts._floats,
    }
    geometry = state.geometry
    if geometry.path is not None:
        arrays["state.geometry.path.points"] = geometry.path.points
        arrays["state.geometry.path.cum"] = geometry.path.cum
    regions = geometry.regions
    arrays["state.geometry.regions.circles"] = regions.circles
    arrays["state.geometry.regions.verts"] = regions.verts
    arrays["state.geometry.fences.segments"] = geometry.fences.segments
    return arrays


@contextmanager
def _read_only(arrays: dict[str, np.ndarray]) -> Iterator[None]:
    flags = {name: a.flags.writeable for name, a in arrays.items()}
    try:
        for a in arrays.values():
            a.flags.writeable = False
        yield
    finally:
        for name, a in arrays.items():
            a.flags.writeable = flags[name]


class _Watched(Controller):
    """Wraps the controller under test: checks each call, times it."""

    def __init__(self, inner: Controller, n: int) -> None:   # the inner one is built already
        self.inner = inner
        self.n = n
        self.telemetry_names = inner.telemetry_names
        self.telemetry = inner.telemetry
        self.calls: list[float] = []

    def reset(self, state: SimState) -> None:
        self.inner.reset(state)

    def command(self, state: SimState, out: np.ndarray) -> None:
        arrays = _state_arrays(state)
        before = {name: a.copy() for name, a in arrays.items()}
        out[:] = np.nan
        try:
            with _read_only(arrays):
                start = time.perf_counter()
                self.inner.command(state, out)
                self.calls.append(time.perf_counter() - start)
                way = self.inner.way_on(state)
        except ValueError as exc:
            if "read-only" in str(exc):
                raise _Failed("state untouched", f"it writes into the state at step "
                                                 f"{state.step} ({exc})") from exc
            raise
        for name, a in arrays.items():
            if not np.array_equal(a, before[name], equal_nan=a.dtype.kind == "f"):
                raise _Failed("state untouched", f"{name} changed at step {state.step}")
        if out.shape != (self.n, 2):
            raise _Failed("commands", f"the command array has shape {out.shape}, not "
                                      f"({self.n}, 2)")
        bad = ~np.isfinite(out).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise _Failed("commands", f"robot {i} got ({out[i, 0]}, {out[i, 1]}) at step "
                                      f"{state.step} (not filled, or not finite)")
        if way is not None and not _is_unit(way):
            raise _Failed("commands", f"way_on() gave {way!r} at step {state.step} (a unit "
                                      "vector of two numbers, or None)")
        tele = self.inner.telemetry
        if len(tele) != len(self.inner.telemetry_names):
            raise _Failed("commands", f"telemetry has {len(tele)} values for "
                                      f"{len(self.inner.telemetry_names)} names")
        if not np.isfinite(tele).all():
            values = dict(zip(self.inner.telemetry_names, tele.tolist(), strict=True))
            raise _Failed("commands", f"telemetry {values} at step {state.step} is not finite")


def _is_unit(way: object) -> bool:
    try:
        vector = np.asarray(way, dtype=float)
    except (TypeError, ValueError):
        return False
    return (vector.shape == (2,) and bool(np.isfinite(vector).all())
            and abs(float(np.hypot(vector[0], vector[1])) - 1.0) < 1e-6)


def _controller_section(name: str, world_raw: dict[str, Any], layers: Sequence[str]
                        ) -> dict[str, Any]:
    current = world_raw.get("controller") or {}
    if name in CONTROLLERS:
        section = dict(current) if current.get("method") == name else {"method": name}
        extra = list(layers)
    else:
        section = dict(current) or {"method": "fixed_gain"}
        extra = [name, *layers]
    if extra:
        section["collision_aware"] = [*section.get("collision_aware", []), *extra]
    return section


def _run(world_raw: dict[str, Any], source: str, steps: int, collisions: bool
         ) -> tuple[dict[str, np.ndarray], _Watched]:
    from herdphys.engine.sim import Simulation
    from herdphys.run import run_world

    raw = {**world_raw, "physics": {**(world_raw.get("physics") or {}),
                                    "collisions": collisions}}
    raw["time"] = {**(raw.get("time") or {}), "duration": steps * float(
        (raw.get("time") or {}).get("dt", 1.0))}
    raw["output"] = {**(raw.get("output") or {}), "record_every": 1}
    try:
        world = parse_world(raw, source)
    except HerdphysError as exc:
        raise _Failed("builds", str(exc)) from exc
    try:
        sim = Simulation(world, source, jit=True)   # the cost is the compiled one
    except SimulationError as exc:
        raise _Failed("builds", str(exc)) from exc
    checker = _Watched(sim.controller, sim.n)
    sim.controller = checker
    result = run_world(world, source, record=True, simulation=sim)
    if result.error is not None:
        cause = result.error.__cause__
        if isinstance(cause, _Failed):
            raise cause
        raise _Failed("commands", str(result.error))
    assert result.recorder is not None
    return result.recorder.arrays(), checker


def _first_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> str | None:
    for key in ("cows", "cow_velocities", "robots", "robot_velocities", "robot_commands"):
        rows = np.flatnonzero((a[key] != b[key]).reshape(len(a[key]), -1).any(axis=1))
        if rows.size:
            return f"{key} first differs at step {int(a['step'][rows[0]])}"
    return None


def check_controller(name: str, world: str | None = None, steps: int = 200,
                     layers: Sequence[str] = ()) -> Report:
    """Run the checks (module docs) on the controller or layer ``name``."""
    from herdphys.io import plugins

    if name not in CONTROLLERS and name not in LAYERS:
        plugins.load_entry_points()
    if world is not None:
        raw, source = read_world_file(world), world
    else:
        raw, source = check_world(steps), "the check world"
    if name not in CONTROLLERS and name not in LAYERS:
        known = ", ".join(sorted([*CONTROLLERS.names(), *LAYERS.names()]))
        raise UsageError(f"check-controller {name}: no controller or layer of that name "
                         f"(known: {known}; a plugin adds more: --plugin FILE)")
    outcomes = []
    for collisions in (False, True):
        outcome = Outcome("contact" if collisions else "paper")
        outcomes.append(outcome)
        raw_run = {**raw, "controller": _controller_section(name, raw, layers)}
        try:
            first, checker = _run(raw_run, source, steps, collisions)
            outcome.passed += ["builds", "commands", "state untouched"]
            second, _ = _run(raw_run, source, steps, collisions)
            differs = _first_difference(first, second)
            if differs is not None:
                raise _Failed("deterministic", f"two runs with seed {raw.get('seed', 0)}: "
                                               f"{differs}")
            outcome.passed.append("deterministic")
        except _Failed as failed:
            outcome.passed = list(CHECKS[:CHECKS.index(failed.check)])
            outcome.failed = (failed.check, failed.message)
            continue
        if checker.calls:
            outcome.us_per_call = float(np.median(checker.calls)) * 1e6
    return Report(_stack_label(_controller_section(name, raw, layers)), source, outcomes)


def _stack_label(section: dict[str, Any]) -> str:
    """``fixed_gain + ease``: the method and the layers on it, as the check ran them."""
    layers = [item.get("name", "?") if isinstance(item, dict) else str(item)
              for item in section.get("collision_aware", [])]
    return " + ".join([str(section.get("method", "?")), *layers])
