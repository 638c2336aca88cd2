"""Generated worlds, valid and corrupted, and the one rule every outcome must keep.

Shared by ``tests/test_fuzz.py`` (a few examples, derandomized, in the suite) and
``tools/dev/fuzz.py`` (thousands). Every world goes through loading, building (placing the bodies)
and a few simulation steps, and ends in one of four ways:

* ``ran``: it loaded and stepped;
* ``bad input``: a :class:`~herdphys.schema.errors.WorldError` of one to five one-line problems,
  each naming the file (or ``--set``), in a user's words;
* ``fault``: a :class:`~herdphys.schema.errors.SimulationError` (exit 1) in a step;
* ``known finding``: a world that would run into one of the simulation's ``FINDINGS`` (see
  :func:`known_finding`), left out of the stepping and counted.

Anything else is a failure: any other exception (a traceback a user would see), or a world that
loads but is refused or faults when it is built, before its first step (then ``check``, which
builds nothing, would have passed bad input).

Corrupted worlds put the extremes (:data:`HUGE`) in every numeric key, counts included. Where
a valid world's range stops short of an extreme, a comment names the reason; those are findings
inside the simulation step, left to it (``FINDINGS`` lists them).

The simulation runs its kernels as plain Python here (``jit=False``), as short runs do:
compiling them would cost seconds and change nothing that is checked.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import io
import math
import string
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from hypothesis import strategies as st

from herdphys.engine.substeps import substeps
from herdphys.io.loading import load_world, parse_world
from herdphys.schema.errors import MAX_LINES, SimulationError, WorldError

SOURCE = "fuzz.yaml"
STEPS = 3
PYDANTIC_WORDS = ("function-after", "literal[", "Input should", "Field required", "Interval",
                  "validation error", "pydantic", "Traceback")
FINDINGS = {
    "damping-near-one": "contact mode with herd.model.damping within a few ulp below 1 "
                        "(0.9999999999999999): physics.substep_force_scale rounds to 0, and "
                        "robots.drive_forces divides by it (ZeroDivisionError, or NaN)",
    "method3-jump": "potential_field in paper mode: the leader is put on the field's line in "
                    "one step, (d n - p_fL) / dt, which the fault check can call a speed no "
                    "body reaches (small maps, short dt)",
    "auto-substeps-no-damping": "contact mode, substeps auto, herd.model.damping: 1: "
                                "herd.stationary_speed_spread divides by 1 - a^2 = 0 "
                                "(ZeroDivisionError from the substeps, even in check)",
    "auto-substeps-unbounded": "contact mode, substeps auto: world.safe_substeps has no upper "
                               "bound (damping near 1, a huge noise_var, max_speed or dt, or a "
                               "tiny body radius ask for millions of substeps a step)",
}
"""Findings inside the simulation step (not loading): excluded below where named."""

BIG_WORLD = 5000
"""Cows and robots a world may have here to be placed and stepped: a bigger herd the limits
let through is a long run, not a hang of loading (counts get huge values like any key)."""

MEMORY = 8 << 30
"""Bytes the limits check is told are available here (:func:`same_machine`)."""

Raw = dict[str, Any]


# -- valid worlds ---------------------------------------------------------------------------

def _num(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def _point(draw: Any, width: float, height: float) -> list[float]:
    return [draw(_num(0, width)), draw(_num(0, height))]


@st.composite
def valid_worlds(draw: Any) -> Raw:
    """A world that loads: every section in its allowed range, small enough to step quickly."""
    width, height = draw(_num(20, 1000)), draw(_num(20, 1000))
    point = _point(width, height)
    dt = draw(_num(0.05, 2.0))
    method = draw(st.sampled_from(["hold", "fixed_gain", "adaptive_gain", "potential_field"]))
    world: Raw = {
        "name": draw(st.text(string.ascii_letters + string.digits + "-_ ", min_size=1,
                             max_size=12)),
        "seed": draw(st.integers(0, 2**32)),
        "map": {"width": width, "height": height},
        "time": {"dt": dt, "duration": dt * draw(st.integers(1, 5)),
                 "substeps": draw(st.one_of(st.just("auto"), st.integers(1, 12)))},
        "physics": {"collisions": draw(st.booleans()), "friction": draw(_num(0, 2)),
                    "elasticity": draw(_num(0, 1)), "collision_slop": draw(_num(0, 0.2)),
                    "iterations": draw(st.integers(1, 30))},
        "herd": draw(_herd(width, height)),
        "output": {"record_every": draw(st.integers(1, 20))},
    }
    needs_robots = method != "hold"
    robots = draw(_robots(width, height, needs_robots))
    if robots is not None:
        world["robots"] = robots
    if method in ("fixed_gain", "adaptive_gain") or draw(st.booleans()):
        world["path"] = draw(_path(width, height))
    if method == "potential_field" or draw(st.booleans()):
        world["goal"] = {"center": draw(point), "radius": draw(_num(0.5, 60))}
    world["danger"] = [draw(_danger(width, height, i)) for i in range(draw(st.integers(0, 3)))]
    world["fences"] = [draw(_fence(width, height)) for _ in range(draw(st.integers(0, 2)))]
    world["controller"] = draw(_controller(method))
    return world


@st.composite
def _herd(draw: Any, width: float, height: float) -> Raw:
    count = draw(st.integers(1, 30))
    radius = draw(_num(0.1, 1.5))
    herd: Raw = {"radius": radius, "mass": draw(_num(0.1, 10)),
                 # not near 1: FINDINGS["damping-near-one"], ["auto-substeps-unbounded"]
                 "model": {"damping": draw(_num(0.01, 0.99)),
                           "theta1": draw(st.one_of(st.just(0.0), _num(1e-9, 0.1),
                                                    st.sampled_from([1e-300, 5e-324]))),
                           "theta2": draw(_num(0, 0.3)), "noise_var": draw(_num(0, 0.1))}}
    if draw(st.booleans()):
        step = 2.5 * radius   # a grid that fits: no overlap, no crowding
        columns = max(1, int(width / step) - 1)
        count = min(count, columns * max(1, int(height / step) - 1))
        herd["positions"] = [[step * (1 + i % columns), step * (1 + i // columns)]
                             for i in range(count)]
    else:
        disc = 2.0 * radius * math.sqrt(count) * 1.5 + 1.0   # roomy enough to place them
        herd["count"] = count
        herd["start"] = {"center": draw(_point(width, height)), "radius": disc}
    return herd


@st.composite
def _robots(draw: Any, width: float, height: float, needed: bool) -> Raw | None:
    count = draw(st.integers(1 if needed else 0, 5))
    if count == 0 and draw(st.booleans()):
        return None
    size = draw(_num(0.1, 1.5))
    robots: Raw = {"count": count, "radius": size, "mass": draw(_num(0.1, 10)),
                   "formation": draw(st.sampled_from(["paper", "rigid"])),
                   "drive": {"max_speed": draw(_num(0.1, 5)), "max_accel": draw(_num(0.1, 5))}}
    if count:
        apart = 2.0 * size / min(1.0, 2.0 * math.sin(math.pi / max(count - 1, 2)))  # no overlap
        robots["start"] = {"center": draw(_point(width, height)),
                           "radius": apart * 1.001 + draw(_num(0, 8))}
    return robots


@st.composite
def _path(draw: Any, width: float, height: float) -> Raw:
    points = draw(st.lists(_point(width, height), min_size=2, max_size=5))
    distinct = [p for i, p in enumerate(points) if i == 0 or math.dist(p, points[i - 1]) > 1e-3]
    if len(distinct) < 2:
        distinct = [[0.0, 0.0], [width, height]]
    return {"waypoints": distinct, "bound": draw(_num(0.5, 100))}


@st.composite
def _danger(draw: Any, width: float, height: float, index: int) -> Raw:
    center = draw(_point(width, height))
    size = draw(_num(0.5, 60))
    region: Raw = {"name": f"D{index + 1}"}
    if draw(st.booleans()):
        region["circle"] = {"center": center, "radius": size}
    else:   # a regular polygon: never crosses itself
        sides = draw(st.integers(3, 7))
        region["polygon"] = [[center[0] + size * math.cos(2 * math.pi * k / sides),
                              center[1] + size * math.sin(2 * math.pi * k / sides)]
                             for k in range(sides)]
    if draw(st.booleans()):
        region["influence"] = draw(_num(0.5, 200))
    if draw(st.booleans()):
        region["k_obst"] = draw(_num(0.01, 1000))
    return region


@st.composite
def _fence(draw: Any, width: float, height: float) -> Raw:
    fence: Raw = {"thickness": draw(_num(0.01, 2))}
    if draw(st.booleans()):
        fence["polyline"] = draw(st.lists(_point(width, height), min_size=2, max_size=4))
    else:
        x, y = draw(_point(width, height))
        w, h = draw(_num(1, 100)), draw(_num(1, 100))
        fence["polygon"] = [[x, y], [x + w, y], [x + w, y + h], [x, y + h]]
    return fence


@st.composite
def _controller(draw: Any, method: str) -> Raw:
    spec: Raw = {"method": method}
    if method in ("fixed_gain", "potential_field"):
        spec["k_L"] = draw(_num(0.01, 50))
    if method == "adaptive_gain":
        spec["alpha"] = draw(_num(0.01, 50))
        spec["horizon"] = draw(st.one_of(st.just("auto"), _num(1, 5000)))
        spec["prediction"] = {"slope": draw(_num(0.001, 0.1)),
                              "intercept": draw(_num(-0.0009, 0.05))}
    if method == "potential_field":
        spec["attraction"] = draw(st.sampled_from(["conical", "quadratic"]))
        spec["repulsion"] = draw(st.sampled_from(["cutoff", "as_written"]))
    if method != "hold" and draw(st.booleans()):
        spec["min_distance"] = draw(_num(0.01, 20))
    return spec


# -- corrupted worlds -----------------------------------------------------------------------

EXTREME_FLOATS = [1e300, -1e300, 1e-300, -1e-300, 1.7976931348623157e308, 5e-324, 1e11, -1e11,
                  1.0000001e7]
"""Floats at the edges: near the largest and smallest doubles, 10^11 m (a herd started that far
off the map), and just past the largest coordinate a world allows."""
EXTREME_INTS = [2**31, 2**63, -(2**63), 10**40, 10**400]
"""Whole numbers beyond any count: past 32 and 64 bits, and past the largest double."""
HUGE = [*EXTREME_FLOATS, *EXTREME_INTS]
OFFSET = 1e11
"""What the ``offset`` corruption adds to a number: a point or a radius 10^11 m further out."""
JUNK = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(string.ascii_lowercase, max_size=5), st.integers(), max_size=2),
    st.sampled_from(HUGE), st.sampled_from(["auto", "", "1.0", "yes", "null", "[1, 2]"]),
)


def _places(value: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path in a raw world (mappings' keys and lists' indices)."""
    found = [at]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _places(item, (*at, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            found += _places(item, (*at, i))
    return found


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _parent(world: Raw, at: tuple[Any, ...]) -> Any:
    node: Any = world
    for token in at[:-1]:
        node = node[token]
    return node


@st.composite
def corrupted_worlds(draw: Any) -> Raw:
    """A valid world with one to three things broken: a key dropped, renamed or added, a value
    of the wrong kind, out of range, zero, huge or tiny (the extremes of floats and of whole
    numbers, in any numeric key, counts included), moved 10^11 m, a list entry repeated (a
    point twice), or a whole section replaced. Half the time the thing broken is a number."""
    world = draw(valid_worlds())
    for _ in range(draw(st.integers(1, 3))):
        places = [p for p in _places(world) if p]
        numbers = [p for p in places if _is_number(_parent(world, p)[p[-1]])]
        at = draw(st.sampled_from(numbers if numbers and draw(st.booleans()) else places))
        parent = _parent(world, at)
        key = at[-1]
        kind = draw(st.sampled_from(["drop", "rename", "add", "junk", "huge", "huge", "offset",
                                     "negate", "scale", "zero", "repeat"]))
        if kind == "repeat" and isinstance(parent, list):   # a point twice, a region twice
            parent.insert(key, copy.deepcopy(parent[key]))
        elif kind == "zero" and isinstance(parent[key], int | float):
            parent[key] = 0
        elif kind == "drop":
            del parent[key]
        elif kind == "rename" and isinstance(key, str) and key:
            i = draw(st.integers(0, len(key) - 1))
            parent[key[:i] + key[i + 1:] + draw(st.sampled_from(["", "s", "_"]))] = (
                parent.pop(key))
        elif kind == "add" and isinstance(parent, dict):
            parent[draw(st.text(string.ascii_lowercase + "_", min_size=1, max_size=8))] = (
                draw(JUNK))
        elif kind == "huge":
            parent[key] = draw(st.sampled_from(HUGE))
        elif kind == "offset" and _is_number(parent[key]):
            parent[key] = parent[key] + draw(st.sampled_from([OFFSET, -OFFSET]))
        elif kind == "negate" and isinstance(parent[key], int | float):
            parent[key] = -parent[key]
        elif kind == "scale" and isinstance(parent[key], float):
            parent[key] = parent[key] * draw(st.sampled_from([0.0, 1e-9, 1e9, 1e-300, 1e300]))
        else:
            parent[key] = draw(JUNK)
        if not isinstance(world, dict):   # pragma: no cover - the top is never replaced
            break
    return world


# -- every numeric key at every extreme --------------------------------------------------

FULL_BASE = Path(__file__).resolve().parents[2] / "worlds" / "paper-unicycle-mud.yaml"
FULL_SECTIONS: Raw = {
    "time": {"substeps": 8},                 # a number: the check warns from it
    "physics": {"collisions": True, "broadphase": "hash", "hash_cell": 2.0},
    "herd": {"spacing": 1.6, "interaction": "approximate"},
    "fences": [{"polyline": [[300, 20], [300, 60]], "thickness": 0.3}],
    "output": {"record_cows": {"every": 2}},
}
FULL_CONTROLLERS: list[Raw] = [
    {"method": "fixed_gain"},
    {"method": "adaptive_gain"},
    {"method": "potential_field", "explore": {"alpha": 10.0, "ramp": 50.0}},
]
LAYERS = [{"name": "gentle", "braking": 0.2}, {"name": "unblock"}, {"name": "slide"}]


@functools.cache
def full_worlds() -> tuple[Raw, ...]:
    """Resolved worlds (every default written out) that give every numeric key of the schema
    a value: the paper's map with box-shaped unicycle robots, mud, danger circles and a polygon
    and a fence in contact mode, every optional number set, each method under every layer."""
    from herdphys.io.loading import dump_world

    base = yaml.safe_load(FULL_BASE.read_text())
    worlds = []
    for controller in FULL_CONTROLLERS:
        raw = copy.deepcopy(base)
        for section, values in FULL_SECTIONS.items():
            if isinstance(values, dict):
                raw.setdefault(section, {}).update(copy.deepcopy(values))
            else:
                raw[section] = copy.deepcopy(values)
        raw["danger"].append({"name": "P", "polygon": [[100, 300], [140, 300], [120, 340]],
                              "influence": 40.0, "k_obst": 100.0})
        raw["controller"] = {**controller, "collision_aware": LAYERS}
        worlds.append(yaml.safe_load(dump_world(parse_world(raw, SOURCE))))
    return tuple(worlds)


Extreme = tuple[int, tuple[Any, ...], Any]
"""One of :func:`full_worlds` (its index), a numeric key's place in it, and a value for it."""


@functools.cache
def extremes() -> tuple[Extreme, ...]:
    """Every numeric key of every :func:`full_worlds` world at every value of :data:`HUGE`,
    and moved by :data:`OFFSET`."""
    found = []
    for i, world in enumerate(full_worlds()):
        for at in _places(world):
            if at and _is_number(value := _parent(world, at)[at[-1]]):
                found += [(i, at, extreme) for extreme in [*HUGE, value + OFFSET]]
    return tuple(found)


def extreme_world(case: Extreme) -> tuple[str, Raw]:
    """The world of one of :func:`extremes`, and a label: ``method: key.path = value``."""
    i, at, value = case
    world = copy.deepcopy(full_worlds()[i])
    _parent(world, at)[at[-1]] = value
    label = ".".join(map(str, at))
    return f"{world['controller']['method']}: {label} = {str(value)[:24]}", world


def extreme_cases() -> st.SearchStrategy[Extreme]:
    """One of :func:`extremes` (listed when first drawn from, not when imported)."""
    return st.deferred(lambda: st.sampled_from(extremes()))


def outcome_of_extreme(case: Extreme) -> str:
    """``herdphys check`` of one of :func:`extremes` (see :func:`outcome_of_command`)."""
    _, world = extreme_world(case)
    return outcome_of_command(yaml.safe_dump(world).encode(), run=False)


# -- odd YAML text --------------------------------------------------------------------------

SPECIALS = [".nan", ".inf", "-.inf", "~", "yes", "no", "0x1F", "0o17", "1_000", "2001-12-14",
            "!!binary aGVsbG8=", "!!set {a, b}", "!!python/object:os.system", "*nowhere",
            "&a 3", "!!str 3", "!!float 1", "? x", "'unterminated", "\"\\x\"", "{a: 1", "[1,",
            "|\n  text", ">-\n  folded", "@reserved", "`tick", "%TAG"]


@st.composite
def yaml_texts(draw: Any) -> bytes:
    """World files as bytes: a valid or corrupted world's YAML, then its text bent: characters
    inserted or cut, lines duplicated, YAML's special values and tags, bad encodings."""
    world = draw(st.one_of(valid_worlds(), corrupted_worlds()))
    text = yaml.safe_dump(world, sort_keys=False,
                          default_flow_style=draw(st.sampled_from([None, True, False])))
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["insert", "cut", "duplicate", "special", "indent",
                                     "anchor"]))
        at = draw(st.integers(0, len(text)))
        if kind == "insert":
            text = text[:at] + draw(st.text(":-[]{},#&*!|>'\"%@` \t\n?", min_size=1,
                                            max_size=3)) + text[at:]
        elif kind == "cut":
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        elif kind == "duplicate":
            lines = text.splitlines(keepends=True)
            i = draw(st.integers(0, max(0, len(lines) - 1)))
            text = "".join([*lines[: i + 1], *lines[i:]])
        elif kind == "special":
            lines = text.splitlines(keepends=True)
            i = draw(st.integers(0, max(0, len(lines) - 1)))
            head, sep, _ = lines[i].partition(": ") if lines else ("", "", "")
            if sep:
                lines[i] = f"{head}: {draw(st.sampled_from(SPECIALS))}\n"
            text = "".join(lines)
        elif kind == "indent":
            text = text.replace("\n  ", "\n\t", 1)
        else:
            text = "base: &base {radius: 1}\n" + text.replace("map:", "map:\n  <<: *base", 1)
    data = text.encode("utf-8")
    encoding = draw(st.sampled_from(["plain"] * 8 + ["bom", "latin1", "nul", "empty"]))
    if encoding == "bom":
        data = b"\xef\xbb\xbf" + data
    elif encoding == "latin1":
        data = data[:10] + b"\xe9\xff" + data[10:]
    elif encoding == "nul":
        data = data[:10] + b"\x00" + data[10:]
    elif encoding == "empty":
        data = draw(st.sampled_from([b"", b"# only a comment\n", b"---\n", b"...\n"]))
    return data


# -- the rule -------------------------------------------------------------------------------

def check_bad_input(error: WorldError, source: str = SOURCE) -> None:
    """A WorldError as a user sees it: one to five lines, each a named problem in words."""
    lines = error.lines()
    assert 1 <= len(lines) <= MAX_LINES, lines
    for line in lines:
        assert line.startswith(f"{source}: ") and "\n" not in line, lines
        assert not any(word in line for word in PYDANTIC_WORDS), line


MAX_SUBSTEPS = 1000
"""Substeps a step may take here: beyond it a world is a long run (FINDINGS names why)."""


def known_finding(world: Any) -> str | None:
    """Which of ``FINDINGS`` a loaded world would run into, if any (or ``long run``: a world
    too big or too finely stepped to step here, as asked)."""
    if world.herd.size + world.robots.size > BIG_WORLD:
        return "long run"
    if world.physics.collisions and world.time.substeps == "auto":
        if world.herd.model.damping >= 1.0:
            return "auto-substeps-no-damping"
        if substeps(world) > MAX_SUBSTEPS:
            return "auto-substeps-unbounded"
    elif substeps(world) > MAX_SUBSTEPS:
        return "long run"   # an explicit number, as asked: only slow
    return None


def expected_of_valid(world: Raw) -> set[str]:
    """What a generated valid world may end in: a run; for Method 3 in paper mode also a
    fault (FINDINGS["method3-jump"])."""
    if world["controller"]["method"] == "potential_field" and not world["physics"]["collisions"]:
        return {"ran", "fault"}
    return {"ran"}


def same_machine(outcome: Callable[..., str]) -> Callable[..., str]:
    """``outcome`` on a machine with :data:`MEMORY` available, whatever else runs on this one:
    a world near the memory limit is then refused every time or never, so a failure found is
    a failure reproduced."""
    from herdphys.schema import limits

    @functools.wraps(outcome)
    def fixed(*args: Any, **kwargs: Any) -> str:
        measured = limits.available_memory
        limits.available_memory = lambda: MEMORY
        try:
            return outcome(*args, **kwargs)
        finally:
            limits.available_memory = measured

    return fixed


def built(world: Any, source: str) -> Any:
    """The simulation of a world that loaded. Whatever loads must build: a start the
    simulation refuses (a body already far off the map, a herd that cannot be placed) is bad
    input that validation, and so ``check``, which builds nothing, must have refused."""
    from herdphys.engine.sim import Simulation

    try:
        return Simulation(world, source, jit=False)
    except (WorldError, SimulationError) as error:
        raise AssertionError(f"a world that loads is refused when built: {error}") from error


def _stepped(world: Any, source: str, steps: int) -> str:
    if known_finding(world) is not None:
        return "known finding"
    simulation = built(world, source)
    try:
        with np.errstate(all="ignore"):   # as herdphys.run steps
            for _ in range(steps):
                simulation.step()
    except SimulationError:
        return "fault"
    return "ran"


@same_machine
def outcome_of_world(world: Any, steps: int = STEPS) -> str:
    """Load a raw world, build it and step it: ``ran``, ``bad input`` or ``fault`` (else it
    raises)."""
    if not isinstance(world, dict):
        raise AssertionError("a generated world is always a mapping")
    try:
        loaded = parse_world(world, SOURCE)
    except WorldError as error:
        check_bad_input(error)
        return "bad input"
    return _stepped(loaded, SOURCE, steps)


@same_machine
def outcome_of_file(data: bytes, steps: int = STEPS) -> str:
    """Write ``data`` as a world file, load it and step it (as :func:`outcome_of_world`)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / SOURCE
        path.write_bytes(data)
        try:
            loaded = load_world(path)
        except WorldError as error:
            check_bad_input(error, str(path))
            return "bad input"
        return _stepped(loaded, str(path), steps)


@same_machine
def outcome_of_command(data: bytes, run: bool,
                       main: Callable[[list[str]], int] | None = None) -> str:
    """``herdphys check FILE`` in this process, then, with ``run``, the world built and (if it
    is short) ``herdphys FILE --headless``: exit 0, 1 or 2, every stderr line an ``error:`` or
    ``warning:`` line. ``check`` builds and steps nothing, so it answers every file, worlds
    with findings inside the simulation included."""
    if main is None:
        from herdphys.cli import main
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / SOURCE
        path.write_bytes(data)
        code, err = _call(main, ["check", str(path)])
        _check_stderr(code, err)
        if code == 2:
            return "bad input"
        if not run:
            return "ran"
        world = load_world(path)
        if known_finding(world) is not None:
            return "known finding"
        built(world, str(path))
        if world.max_steps > 10 * STEPS:   # a long run is not the point here
            return "ran"
        out = Path(folder) / "run"
        code, err = _call(main, [str(path), "--headless", "--quiet", "--out", str(out)])
        _check_stderr(code, err)
        assert code in (0, 1), (code, err)
        if code == 0:
            assert (out / "metrics.json").is_file()
        return "ran" if code == 0 else "fault"


def _call(main: Callable[[list[str]], int], args: list[str]) -> tuple[int, str]:
    """Exit code and stderr of ``main(args)``. Python's warnings (numpy's ``RuntimeWarning``,
    say) are shown every time, not once per place as a fresh process would: a stray line on
    stderr then fails the example every time it is tried, not only the first."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()), \
            warnings.catch_warnings():
        warnings.simplefilter("always")
        code = main(args)
    return code, err.getvalue()


def _check_stderr(code: int, err: str) -> None:
    assert code in (0, 1, 2), (code, err)
    lines = err.splitlines()
    for line in lines:
        assert line.startswith(("error: ", "warning: ")), err
        assert not any(word in line for word in PYDANTIC_WORDS), line
    errors = [line for line in lines if line.startswith("error: ")]
    if code == 2:
        assert 1 <= len(errors) <= MAX_LINES, err
    if code == 0:
        assert not errors, err


# -- findings inside the simulation (reported by tools/dev/fuzz.py --findings, not failures) ------

FAR = 100.0
"""A body further than this many map diagonals from the map is far beyond anything physical."""
FAST = 1000.0
"""m/s: no cow or farm robot comes near it."""


@same_machine
def simulation_findings(world: Raw, steps: int = 50) -> list[str]:
    """What a world that loads shows within ``steps`` steps that the rule above lets through:
    a body flung far beyond the map or faster than anything physical, or a metric that is not
    a number, without a fault. (Judging those is the simulation's job; this only finds them.)"""

    from herdphys.engine.sim import Simulation

    try:
        loaded = parse_world(world, SOURCE)
        if known_finding(loaded) is not None:
            return []
        simulation = Simulation(loaded, SOURCE, jit=False)
    except WorldError:
        return []
    found: list[str] = []
    width, height = loaded.map.width, loaded.map.height
    far = FAR * math.hypot(width, height)
    try:
        for _ in range(steps):
            simulation.step()
            state = simulation.state
            offset = np.abs(state.positions - [width / 2, height / 2]).max()
            speed = np.hypot(*state.velocities.T).max() if len(state.velocities) else 0.0
            if offset > far or speed > FAST:
                found.append(f"step {state.step}: a body {offset:.3g} m from the map's centre, "
                             f"top speed {speed:.3g} m/s, and no fault")
                break
    except SimulationError:
        return found
    summary = simulation.metrics.summary(simulation.state.step, simulation.state.t, 1.0, True)
    for key, value in _numbers(summary):
        if not math.isfinite(value):
            found.append(f"metric {key} is {value} after {simulation.state.step} steps")
    return found


def _numbers(value: Any, at: str = "") -> list[tuple[str, float]]:
    if isinstance(value, dict):
        return [item for key, v in value.items()
                for item in _numbers(v, f"{at}.{key}" if at else str(key))]
    if isinstance(value, float):
        return [(at, value)]
    return []
