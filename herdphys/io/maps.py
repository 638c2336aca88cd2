"""Generated fields: random but solvable worlds, the same bytes for the same seed.

A generated world has a start and a goal at opposite ends of the map (which end is which, and
which way up, is random), each farther from every edge than the planner's clearance (a planned
path keeps it from the map's edge, so its ends must), danger regions between them of varied
shapes and sizes (circles and star-shaped polygons of 3 to 7 corners), and optionally fences
across the map, each with a gate. Its path is ``path: {plan: {}}``, so Methods 1 and 2 run on
the planned path; it has a goal, so Method 3 runs too.

Solvable means the planner finds a path with its default clearance in both modes (contact
mode adds the fences and the cows' bodies, so it is the stricter). Candidates are drawn from
one generator seeded by the seed until one is solvable, so the seed alone fixes the result.
The first region is put on the straight line from start to goal, so a path must bend; fences
keep 5 m off every region.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml
from shapely.geometry import LineString, Point

from herdphys.io.loading import parse_world
from herdphys.planning import (
    NoPath,
    herd_start_centre,
    plan_path,
    planned_world,
    resolved_path_plan,
)
from herdphys.planning import obstacles as obs
from herdphys.schema.world import World

METHODS = ("fixed_gain", "adaptive_gain", "potential_field")
EDGES = ("open", "fence")
"""What ``--edge`` may be: the world key ``map.edge``'s values."""
ATTEMPTS = 1000
"""Candidates drawn before giving up. Dense maps need many: 12 regions and fences on 1200 x 800
m took up to 589 once the path kept its clearance from the edge (docs/planning.md)."""
HERD_START_RADIUS = 20.0
GOAL_RADIUS = 20.0
END_ROOM = 1.0
"""Metres beyond the default clearance (contact mode's, the larger) that the start and the goal
keep from every edge, so that rounding their coordinates leaves them clear of it."""
ROBOT_LEAD = 30.0
"""The robots start this far ahead of the herd along the planned path, as in the paper's map
(on the path: a herd gathering round robots beside a bending path would start outside its
bounds, where Method 2's leader waits for good)."""
FENCE_THICKNESS = 0.5
HERD_SPEED = 0.025
"""m/s used to size ``time.duration``: half a herd's walking speed under Method 1 at k_L = 3
(about 0.05 m/s), so a run has twice the time it should need."""


class MapError(Exception):
    """No solvable map was found with these options."""


@dataclass(frozen=True)
class MapOptions:
    seed: int = 0
    regions: int = 4
    fences: bool = False
    width: float = 600.0
    height: float = 400.0
    method: str = "fixed_gain"
    cows: int = 30
    robots: int = 5
    bound: float = 30.0
    contact: bool | None = None
    """Contact mode in the written world; default: with fences (they only hold in contact
    mode), paper mode without."""
    edge: str = "open"
    """The map's border (``map.edge``): ``open``, or ``fence`` all round."""

    def command(self) -> str:
        """The command line that makes this map."""
        parts = [f"python -m herdphys map random --seed {self.seed}",
                 f"--regions {self.regions}"]
        if self.fences:
            parts.append("--fences")
        if self.edge != "open":
            parts.append(f"--edge {self.edge}")
        parts.append(f"--size {self.width:g}x{self.height:g}")
        defaults = MapOptions()
        for key, flag in (("method", "--method"), ("cows", "--cows"), ("robots", "--robots"),
                          ("bound", "--bound")):
            value = getattr(self, key)
            if value != getattr(defaults, key):
                parts.append(f"{flag} {value:g}" if isinstance(value, float) else
                             f"{flag} {value}")
        if self.contact is not None:
            parts.append(f"--mode {'contact' if self.contact else 'paper'}")
        return " ".join(parts)


@dataclass(frozen=True)
class GeneratedMap:
    raw: dict[str, Any]
    world: World
    """The world as loaded (planned, in its own mode)."""
    attempts: int

    def yaml(self, options: MapOptions) -> str:
        """The world file: a comment saying how it was made, then the world."""
        path = self.world.path
        assert path is not None and path.planned is not None
        planned = path.planned
        kept = (f"{planned.clearance:g} m" if planned.clearance is not None else "-")
        header = [
            f"# A generated field: {options.command()}",
            "# Solvable with the default clearance (the bound plus 1.5 times the herd's expected "
            f"radius, {planned.plan.clearance:g} m):",
            f"# the planned path is {planned.length:.0f} m long and keeps {kept} from danger"
            + (f" and {planned.edge_clearance:g} m from the map's edge."
               if planned.edge_clearance is not None else "."),
            "# Run it: python -m herdphys THIS.yaml --headless; "
            "see the plan: python -m herdphys plan THIS.yaml",
        ]
        return "\n".join([*header, *_yaml_lines(self.raw)]) + "\n"


def parse_size(text: str) -> tuple[float, float]:
    """``"600x400"`` as (600.0, 400.0)."""
    width, sep, height = text.lower().partition("x")
    try:
        size = (float(width), float(height))
    except ValueError:
        size = (math.nan, math.nan)
    if not sep or not all(math.isfinite(v) and v > 0 for v in size):
        raise MapError(f"--size {text}: must be WIDTHxHEIGHT in metres, e.g. 600x400")
    return size


def random_map(options: MapOptions) -> GeneratedMap:
    """The first solvable candidate drawn from the seed's generator (see the module)."""
    _check(options)
    rng = np.random.default_rng(options.seed)
    for attempt in range(1, ATTEMPTS + 1):
        raw = _candidate(rng, options)
        if raw is None:
            continue
        world = _solvable(raw, options)
        if world is not None:
            return GeneratedMap(raw, world, attempt)
    raise MapError(
        f"no solvable map with {options.regions} regions on {options.width:g} x "
        f"{options.height:g} m in {ATTEMPTS} tries; use fewer --regions, a larger --size or "
        "a smaller --bound")


def _check(options: MapOptions) -> None:
    if options.edge not in EDGES:
        raise MapError(f"--edge {options.edge}: must be one of {', '.join(EDGES)}")
    if options.method not in METHODS:
        raise MapError(f"--method {options.method}: must be one of {', '.join(METHODS)}")
    if options.regions < 0 or options.cows < 1 or options.robots < 1:
        raise MapError("--regions must be >= 0, --cows and --robots >= 1")
    if options.bound <= 0 or options.width < 100 or options.height < 100:
        raise MapError("--bound must be > 0 and --size at least 100x100")
    room = _end_margin(options)
    if min(options.width, options.height) <= 2.0 * room:
        raise MapError(f"--size {options.width:g}x{options.height:g}: the start and the goal "
                       f"keep {room:.1f} m from every edge (the planner's clearance), so the "
                       f"map must be wider and higher than {2.0 * room:.0f} m; use a larger "
                       "--size or a smaller --bound")


def _candidate(rng: np.random.Generator, o: MapOptions) -> dict[str, Any] | None:
    w, h = o.width, o.height
    margin = _end_margin(o)
    start = np.array([rng.uniform(margin, max(margin, 0.15 * w)),
                      rng.uniform(margin, h - margin)])
    goal = np.array([rng.uniform(min(w - margin, 0.85 * w), w - margin),
                     rng.uniform(margin, h - margin)])
    flip_x, flip_y = rng.random() < 0.5, rng.random() < 0.5

    def place(p: np.ndarray) -> np.ndarray:
        return np.array([w - p[0] if flip_x else p[0], h - p[1] if flip_y else p[1]])

    start, goal = place(start), place(goal)
    clearance = o.bound + _herd_clearance(o)
    scale = min(w, h) / 400.0
    regions: list[dict[str, Any]] = []
    circles: list[tuple[np.ndarray, float]] = []
    for k in range(o.regions):
        for _ in range(50):
            radius = float(rng.uniform(12.0, 40.0) * scale)
            if k == 0:
                centre = start + rng.uniform(0.35, 0.65) * (goal - start)
                centre = centre + rng.normal(0.0, 0.05 * min(w, h), 2)
            else:
                centre = np.array([rng.uniform(0.2 * w, 0.8 * w), rng.uniform(0.0, h)])
            near_ends = min(np.hypot(*(centre - start)), np.hypot(*(centre - goal)))
            if near_ends < radius + clearance + 5.0:
                continue
            if any(np.hypot(*(centre - c)) < radius + r + 10.0 for c, r in circles):
                continue
            circles.append((centre, radius))
            regions.append(_region(rng, f"D{k + 1}", centre, radius))
            break
        else:
            return None
    fences = _fences(rng, o, start, goal) if o.fences else []
    if fences and _fences_cross_regions(fences, circles):
        return None
    contact = o.fences if o.contact is None else o.contact
    lead = (goal - start) / np.hypot(*(goal - start))
    robots = start + ROBOT_LEAD * lead
    raw: dict[str, Any] = {
        "name": f"random-{o.seed}",
        "seed": o.seed,
        "map": {"width": _r(w), "height": _r(h), **({} if o.edge == "open" else
                                                      {"edge": o.edge})},
        "time": {"dt": 1.0, "duration": 1.0},   # set once the path is known
        "physics": {"collisions": contact},
        "herd": {"count": o.cows, "start": {"center": _xy(start), "radius": HERD_START_RADIUS}},
        "robots": {"count": o.robots, "start": {"center": _xy(robots), "radius": 3.0},
                   "formation": "rigid"},
        "path": {"plan": {"method": "visibility"}, "bound": _r(o.bound)},
        "danger": regions,
    }
    if fences:
        raw["fences"] = fences
    raw["goal"] = {"center": _xy(goal), "radius": GOAL_RADIUS}
    raw["controller"] = {"method": o.method}
    raw["output"] = {"record_every": 10}
    return raw


def _region(rng: np.random.Generator, name: str, centre: np.ndarray, radius: float
            ) -> dict[str, Any]:
    """A circle, or a star-shaped polygon about ``centre`` (simple by construction)."""
    if rng.random() < 0.5:
        return {"name": name, "circle": {"center": _xy(centre), "radius": _r(radius)}}
    corners = int(rng.integers(3, 8))
    base = rng.uniform(0.0, 2.0 * math.pi)
    angles = base + (np.arange(corners) + rng.uniform(-0.3, 0.3, corners)) * 2 * math.pi / corners
    reach = radius * rng.uniform(0.55, 1.0, corners)
    points = [_xy(centre + r * np.array([math.cos(a), math.sin(a)]))
              for a, r in zip(angles, reach, strict=True)]
    return {"name": name, "polygon": points}


def _fences(rng: np.random.Generator, o: MapOptions, start: np.ndarray, goal: np.ndarray
            ) -> list[dict[str, Any]]:
    """One or two fences across the map between start and goal, each with one gate wide
    enough for the herd at the default clearance."""
    h = o.height
    gate = 2.0 * (o.bound + _herd_clearance(o) + FENCE_THICKNESS / 2.0)
    lo, hi = sorted((start[0], goal[0]))
    count = int(rng.integers(1, 3))
    xs = np.sort(rng.uniform(lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo), count))
    out = []
    for x in xs:
        slant = rng.uniform(-0.1, 0.1) * h
        width = gate * rng.uniform(1.15, 1.6)
        y_gate = rng.uniform(width / 2 + 10.0, h - width / 2 - 10.0)

        def at(y: float, x: float = float(x), slant: float = float(slant)) -> list[float]:
            return _xy(np.array([x + slant * (y / h - 0.5), y]))

        out.append({"polyline": [at(0.0), at(y_gate - width / 2)],
                    "thickness": FENCE_THICKNESS})
        out.append({"polyline": [at(y_gate + width / 2), at(h)],
                    "thickness": FENCE_THICKNESS})
    return out


def _fences_cross_regions(fences: list[dict[str, Any]],
                          circles: list[tuple[np.ndarray, float]]) -> bool:
    """Whether a fence passes within 5 m of a region (of the disc that holds it)."""
    lines = [LineString(f["polyline"]) for f in fences]
    return any(line.distance(Point(*centre)) < radius + 5.0
               for line in lines for centre, radius in circles)


def _end_margin(o: MapOptions) -> float:
    """How far the start and the goal keep from every edge: beyond the default clearance."""
    return max(HERD_START_RADIUS + 10.0, o.bound + _herd_clearance(o) + END_ROOM)


@functools.lru_cache(maxsize=16)
def _herd_clearance(o: MapOptions) -> float:
    """The herd clearance the planner will use in contact mode (the larger of the two modes)."""
    from herdphys.model.spread import herd_clearance

    raw = {"name": "size", "herd": {"count": o.cows, "start": {"center": [0.0, 0.0],
                                                                "radius": HERD_START_RADIUS}},
           "physics": {"collisions": True}, "controller": {"method": "hold"}}
    return herd_clearance(parse_world(raw, "size", plan=False))


def _solvable(raw: dict[str, Any], o: MapOptions) -> World | None:
    """The planned world if a path exists in both modes with the default clearance."""
    contact = bool(raw["physics"]["collisions"])
    results = []
    for mode in (not contact, contact):        # the world's own mode last
        world = parse_world({**raw, "physics": {"collisions": mode}}, "generated", plan=False)
        spec, _ = resolved_path_plan(world)
        assert spec.clearance is not None and spec.fence_clearance is not None
        assert world.goal is not None
        if not obs.connected(obs.Obstacles.from_world(world), herd_start_centre(world),
                             world.goal.center, spec.clearance, spec.fence_clearance):
            return None
        try:
            results.append(plan_path(world))
        except NoPath:
            return None
    raw["time"]["duration"] = max(_duration(r.length) for r in results)
    raw["robots"]["start"]["center"] = _xy(_along(results[-1].waypoints, ROBOT_LEAD))
    return planned_world(parse_world(raw, "generated", plan=False), results[-1])


def _along(points: list[tuple[float, float]], distance: float) -> np.ndarray:
    """The point ``distance`` along a polyline (its end if it is shorter)."""
    for a, b in itertools.pairwise(points):
        step = math.dist(a, b)
        if step >= distance:
            t = distance / step
            return np.array([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        distance -= step
    return np.array(points[-1])


def _yaml_lines(raw: dict[str, Any], width: int = 100) -> list[str]:
    """The world in the shipped worlds' compact style: a section on one line where it fits,
    a list section one entry a line, each entry as one flow mapping where it fits."""
    lines = []
    for key, value in raw.items():
        one = f"{key}: {_flow(value)}"
        if not isinstance(value, (dict, list)) or len(one) <= width:
            lines.append(one)
            continue
        lines.append(f"{key}:")
        if isinstance(value, dict):
            lines += [f"  {k}: {_flow(v)}" for k, v in value.items()]
            continue
        for item in value:
            entry = f"  - {_flow(item)}"
            if len(entry) <= width or not isinstance(item, dict):
                lines.append(entry)
            else:
                pairs = [f"{k}: {_flow(v)}" for k, v in item.items()]
                lines += [f"  - {pairs[0]}", *(f"    {p}" for p in pairs[1:])]
    return lines


def _flow(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10**9)
    return text.strip().removesuffix("...").strip()


def _duration(length: float) -> float:
    return float(max(5000, math.ceil(length / HERD_SPEED / 1000.0) * 1000))


def _r(x: float) -> float:
    return round(float(x), 1)


def _xy(p: np.ndarray) -> list[float]:
    return [_r(p[0]), _r(p[1])]
