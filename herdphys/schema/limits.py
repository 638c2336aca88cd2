"""What a world may ask of the machine: room for its herd in the start disc, and memory.

Both are checked when a world is validated, from counts alone (nothing is placed or
allocated), so ``check`` answers at once even for ``herd.count=1000000000``.

**Room.** Cows are placed by dart throwing (:func:`herdphys.model.placement.scatter_in_disc`): a
dart
closer than the spacing ``s`` to a placed cow is thrown away. Such random sequential
placement jams when the discs of diameter ``s`` about the cows cover about 55 % of the area
(54.7 % in the open plane), far below the 90.7 % of a hexagonal packing, and the number of
darts it needs grows without bound as it nears that: a herd that could be packed by hand
cannot be placed at random. Measured with coverage counted against the start disc itself
(``count * (s/2)^2 / R^2``; ``tools/benchmarks/bench_placement.py``), over 100 seeds for
every herd of 2 to 39 cows and at 50, 80, 120, 200 and 500 (10 seeds at 3 000): no
placement failed up to 54 %, and at 56 % 41 of 4 310 did (27 of the 100 at 500 cows, all 10
at 3 000). The limit, :data:`PLACEABLE_COVERAGE` = 50 %, keeps a tenth below where failures
begin. Near it, large herds take a while (docs/scale.md has the times and the failures,
from the same tool). Counting against the disc itself, not the disc grown by ``s/2``,
matters for small herds: two cows in a disc hardly wider than their spacing fail whenever the
first lands near the centre.

**Memory.** A simulation keeps about :data:`SIMULATION_BYTES_PER_COW` per cow (measured at
100 000 cows: 1.9 KB in paper mode, 3.4 KB in contact mode with the far-field kernel, with
room for the contacts of a packed herd). The recorder keeps two position and two velocity
numbers per recorded cow (every cow, or the ``output.record_cows`` subset) and robot per
recorded row (32 bytes a cow: 320 KB a row at 10 000 cows), for up to
``duration / (dt * record_every) + 2`` rows, and saving stacks the rows into one array, so a
full recording needs about twice that. Both are compared with the memory the system says is
available (``MemAvailable`` in ``/proc/meminfo``, else the free physical pages).
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass

from herdphys.schema.world import FAR_OUTSIDE, World

PLACEABLE_COVERAGE = 0.5
"""Largest share of the start disc the cows' spacing discs may cover for random placement."""

SIMULATION_BYTES_PER_COW = 4096
SIMULATION_BYTES_BASE = 64 << 20
"""The interpreter, numpy, pymunk and the kernels, before any cow."""

RECORDED_BYTES_PER_AGENT = 32
"""Position and velocity, two float64 each, per cow or robot per recorded row."""

EVENT_BYTES = 320
"""One robot-cow contact begun, kept while the run goes (a Python tuple of ten numbers, about
260 bytes) and saved (65 bytes in ``events.npz``: time, robot, cow, speed, impulse, strike,
and the two bodies' positions)."""

EVENTS_PER_ROBOT_STEP = 1
"""The contacts begun the memory check allows for: one per robot per step (a crowd of
followers pressing on a leader begins about one every few steps; the paper's herd, none)."""

RECORDER_COPIES = 2
"""Rows kept while running, and the stacked arrays made from them when the run is saved."""


@dataclass(frozen=True)
class BrokenLimit:
    """A limit a world breaks: the key to name and the one-line message."""

    key: tuple[str, ...]
    message: str


def placeable_count(radius: float, spacing: float) -> int | None:
    """The most cows random placement puts in a disc of ``radius`` at ``spacing`` (None: any).

    A disc more than :data:`ANY_HERD` spacings wide holds more cows than any count a world may
    give, so it holds any (and the square, which could overflow a double, is never taken)."""
    half = 0.5 * spacing
    if half <= 0.0:   # no spacing (or one so small that half of it is none)
        return None
    ratio = radius / half
    if ratio > ANY_HERD:
        return None
    return max(1, math.floor(PLACEABLE_COVERAGE * ratio * ratio))


ANY_HERD = 1e10
"""Disc radii, in half spacings, beyond which every count fits: 50 % of 1e20 is more than
:data:`~herdphys.schema.world.MAX_COUNT`."""


def radius_for(count: int, spacing: float) -> float:
    """The smallest start disc radius that :func:`placeable_count` allows ``count`` cows."""
    return 0.5 * spacing * math.sqrt(_as_float(count) / PLACEABLE_COVERAGE)


def _as_float(n: float) -> float:
    """``n`` as a double; a whole number beyond the largest double is the largest."""
    return float(min(n, sys.float_info.max))


def simulation_bytes(bodies: int) -> int:
    """Memory a simulation of this many cows and robots needs (a robot costs what a cow does)."""
    return SIMULATION_BYTES_BASE + SIMULATION_BYTES_PER_COW * bodies


def recorded_rows(world: World) -> int:
    return world.max_steps // world.output.record_every + 2


def recorded_agents(world: World) -> int:
    """The cows (``output.record_cows``) and robots each recorded row holds."""
    return len(world.output.recorded_cows(world.herd.size)) + world.robots.size


def event_bytes(world: World) -> int:
    """Memory a recorded run in contact mode keeps for its contact events."""
    if not world.has_contacts:
        return 0
    return EVENTS_PER_ROBOT_STEP * world.max_steps * world.robots.size * EVENT_BYTES


def recorder_bytes(world: World) -> int:
    """Memory a recorded run of the whole duration needs for its trajectory and events."""
    return (RECORDER_COPIES * recorded_rows(world) * RECORDED_BYTES_PER_AGENT
            * recorded_agents(world)) + event_bytes(world)


def _subset_hint(world: World, room: int) -> str:
    """The ``output.record_cows`` that lets every row of the run fit in ``room`` bytes."""
    m, robots = world.herd.size, world.robots.size
    fit = room // (RECORDER_COPIES * recorded_rows(world) * RECORDED_BYTES_PER_AGENT) - robots
    if fit < 1:
        return "output.record_cows"
    k = math.ceil(m / fit)
    return f"output.record_cows: {{every: {k}}} keeps {len(range(0, m, k))} of {m}"


def available_memory() -> int | None:
    """Bytes the system can give this process now, or None where it does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return None


def size_text(n: float) -> str:
    """Bytes as a short human number: 320 KB, 4.1 GB (any size: 1.8e+293 PB)."""
    n = _as_float(n)
    for unit in ("bytes", "KB", "MB", "GB", "TB", "PB"):
        if n < 1000.0 or unit == "PB":
            if unit in ("bytes", "KB"):
                return f"{n:.0f} {unit}"
            return f"{n:.1f} {unit}" if n < 1e6 else f"{n:.2g} {unit}"
        n /= 1000.0
    raise AssertionError("unreachable")


def world_limits(world: World, count_was_set: bool = False) -> BrokenLimit | None:
    """The first limit ``world`` breaks, if any.

    A herd without room is reported at ``herd.start.radius``, or at ``herd.count`` when the
    count (and not the radius) is what the user just changed; either way the message says
    what would fit.
    """
    herd = world.herd
    if herd.positions is None and herd.start is not None and herd.count is not None:
        spacing = 2.0 * herd.radius if herd.spacing is None else herd.spacing
        radius = herd.start.radius
        fits = placeable_count(radius, spacing)
        if fits is not None and herd.count > fits:
            key = ("herd", "count") if count_was_set else ("herd", "start", "radius")
            needed = radius_for(herd.count, spacing)
            far = FAR_OUTSIDE * max(world.map.width, world.map.height)
            enlarge = (f" or enlarge herd.start.radius to {math.ceil(needed * 10) / 10:g} m"
                       if needed <= far else
                       f" (a disc that holds them reaches more than {FAR_OUTSIDE:g} map sizes "
                       "outside the map)")
            return BrokenLimit(key, (
                f"cannot place {herd.count} cows at least {spacing:g} m apart in a disc of "
                f"radius {radius:g} m: at most {fits} {'fits' if fits == 1 else 'fit'} (random "
                f"placement fills at most "
                f"{PLACEABLE_COVERAGE:.0%} of the disc); lower herd.count to {fits}{enlarge}"))
    available = available_memory()
    if available is None:
        return None
    robots = world.robots.size
    need = simulation_bytes(herd.size + robots)
    if need > available:
        most = max(0, (available - SIMULATION_BYTES_BASE) // SIMULATION_BYTES_PER_COW)
        if robots > herd.size:
            return BrokenLimit(("robots", "count"), (
                f"{robots} robots need about {size_text(need)} of memory to simulate "
                f"({size_text(SIMULATION_BYTES_PER_COW)} a body); {size_text(available)} is "
                f"available, enough for about {most} bodies"))
        return BrokenLimit(("herd", "count"), (
            f"{herd.size} cows need about {size_text(need)} of memory to simulate "
            f"({size_text(SIMULATION_BYTES_PER_COW)} a cow); {size_text(available)} is "
            f"available, enough for about {most} cows"))
    recording = recorder_bytes(world)
    if need + recording > available:
        rows = recorded_rows(world)
        cows = len(world.output.recorded_cows(herd.size))
        per_row = RECORDED_BYTES_PER_AGENT * (cows + robots)
        room = (available - need) // (RECORDER_COPIES * per_row)
        every = math.ceil(world.max_steps / max(1, room - 2)) if room > 2 else None
        hints = [f"record every {every} steps or more"] if every is not None else []
        if cows > 1:
            hints.append(f"record some of the cows ({_subset_hint(world, available - need)})")
        hints.append("shorten time.duration")
        whose = f" ({cows} of {herd.size} cows)" if cows < herd.size else ""
        return BrokenLimit(("output", "record_every"), (
            f"recording {rows} rows of {size_text(per_row)}{whose} needs about "
            f"{size_text(recording)} of memory besides the simulation's "
            f"{size_text(need)}; {size_text(available)} is available: {', or '.join(hints)}"))
    return None
