"""``herdphys plan WORLD [--out plan.png]``: plan a world's path and show it, without running.

Prints the waypoints, the path's length, the clearance it keeps from danger, from the map's
edge (and from fences in contact mode), its tightest turn and the planning time; ``--out``
draws it (PNG or SVG). A world with ``path.waypoints`` (drawn by hand, or planned earlier and
recorded) is measured as it stands. No feasible path is the loader's one-line error naming
``path.plan``, exit 2. """

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path
from typing import Any

from herdphys.commands.common import add_world_arguments
from herdphys.schema.errors import UsageError

SUFFIXES = (".png", ".svg")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_world_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, metavar="FILE",
                        help="draw the plan into this PNG or SVG file")


def main(args: argparse.Namespace) -> int:
    from herdphys.io.loading import load_world, path_plan_for
    from herdphys.planning import planned_world

    out: Path | None = args.out
    if out is not None:
        if out.suffix.lower() not in SUFFIXES:
            raise UsageError(f"--out {out}: must end in .png or .svg")
        if out.is_dir():
            raise UsageError(f"--out {out}: is a folder; give a file name such as plan.png")
        if not out.parent.is_dir():
            raise UsageError(f"--out {out}: folder {out.parent} does not exist")
    world = load_world(args.world, args.overrides, args.seed, plan=False)
    if world.path is None:
        raise UsageError(f"{args.world}: has no path section to plan (add path: {{plan: {{}}, "
                         "bound: D}})")
    if world.path.plan is not None:
        given = world.path.plan
        result = path_plan_for(world, args.world, args.overrides)
        world = planned_world(world, result)
        lines = planned_lines(result, given, world.path.bound if world.path else 0.0)
    else:
        lines = measured_lines(world)
    assert world.path is not None
    points = world.path.waypoints
    print(f"{args.world}: {world.name}, {world.mode} mode")
    for line in lines:
        print(line)
    print(f"waypoints ({len(points)}):")
    for x, y in points:
        print(f"  [{x:g}, {y:g}]")
    if out is not None:
        from herdphys.render.plan_plot import path_plan_figure, save

        planned = world.path.planned
        clearance = planned.plan.clearance if planned is not None else None
        fence = planned.plan.fence_clearance if planned is not None else None
        save(path_plan_figure(world, clearance, fence, title(world)), out)
        print(f"drawn: {out}")
    return 0


def planned_lines(result: Any, given: Any, bound: float) -> list[str]:
    """What the planner made; ``given`` is the plan as written (None where defaulted)."""
    spec = result.plan
    default = (f": the bound {bound:g} m plus 1.5 times the herd's expected radius "
               f"{result.herd_radius:.1f} m" if given.clearance is None else "")
    lines = [f"method: {spec.method}"
             + (f" ({spec.iterations} iterations)" if spec.iterations else ""),
             f"length: {result.length:.1f} m",
             _clearance_line("clearance from danger", result.clearance, spec.clearance,
                             default),
             _clearance_line("clearance from the map's edge", result.edge_clearance,
                             spec.clearance, ": the danger clearance")]
    if result.fence_clearance is not None:
        lines.append(_clearance_line("clearance from fences", result.fence_clearance,
                                     spec.fence_clearance,
                                     ": the danger clearance" if given.fence_clearance is None
                                     else ""))
    lines.append(_turn_line(result.tightest_turn, spec.turn_radius,
                            ": the bound" if given.turn_radius is None else ""))
    lines.append(f"planning time: {result.seconds:.3f} s")
    return lines


def measured_lines(world: Any) -> list[str]:
    """A path given as waypoints: how it was made (if recorded) and what it keeps."""
    from herdphys.planning import obstacles as obs
    from herdphys.planning.smoothing import tightest_turn

    path = world.path
    points = path.waypoints
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(points))
    field = obs.Obstacles.from_world(world)
    danger, fence = obs.measured_clearance(field, points)
    made = (f"planned earlier with method {path.planned.plan.method} (path.planned)"
            if path.planned is not None else "drawn by hand (path.waypoints)")
    lines = [f"path: {made}", f"length: {length:.1f} m",
             f"clearance from danger: {_m(danger)}",
             f"clearance from the map's edge: {_m(obs.edge_clearance(field, points))}"]
    if fence is not None:
        lines.append(f"clearance from fences: {_m(fence)}")
    turn = tightest_turn(points)
    lines.append(f"tightest turn: {'straight' if turn is None else _corner(turn)}")
    return lines


def title(world: Any) -> str:
    planned = world.path.planned
    if planned is None:
        return f"{world.name}: path drawn by hand"
    kept = "-" if planned.clearance is None else f"{planned.clearance:g} m"
    return (f"{world.name}: planned by {planned.plan.method}, {planned.length:.0f} m, "
            f"keeps {kept} from danger")


def _clearance_line(label: str, kept: float | None, asked: float, note: str) -> str:
    if kept is None:
        return f"{label}: no regions (asked {asked:g} m)"
    return f"{label}: {kept:.2f} m (asked {asked:g} m{note})"


def _turn_line(turn: float | None, asked: float, note: str) -> str:
    if turn is None:
        return "tightest turn: straight path"
    from herdphys.planning.smoothing import turns_as_asked

    short = "" if turns_as_asked(turn, asked) else "; tighter where a rounder turn would cut " \
        "the clearance"
    return f"tightest turn: {_corner(turn)} (asked {asked:g} m{note}{short})"


def _corner(turn: float) -> str:
    return "a sharp corner" if turn == 0.0 else f"{turn:.1f} m radius"


def _m(x: float) -> str:
    return "no regions" if not math.isfinite(x) else f"{x:.2f} m"
