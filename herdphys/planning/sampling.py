"""A sampling-based path: OMPL's RRT* in the free space (the optional ``planning`` extra).

RRT* grows a tree of random collision-free motions and rewires it toward the shortest path;
OMPL's path simplifier then shortcuts the answer. Two choices make it repeatable and exact:

* It stops after a number of **iterations**, not a time, and OMPL's random generator is seeded
  from the world's seed, so the same world gives the same path on any machine (and a rerun of
  a world file needs no planning at all: the waypoints are written into it).
* A motion is valid when shapely says the free space covers the whole segment (not by checking
  sample points along it), so no motion clips a corner of an inflated obstacle.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

INSTALL = "pip install 'ompl>=2.0,<3' (herdphys's planning extra)"


class PlannerMissing(Exception):
    """OMPL is not installed."""


def _ompl() -> tuple[Any, Any, Any]:
    """OMPL's modules; 2.x only (1.x had other Python bindings, with another API)."""
    from importlib import metadata

    try:
        from ompl import base, geometric, util
        major = int(metadata.version("ompl").split(".")[0])
    except (ImportError, metadata.PackageNotFoundError, ValueError):
        raise PlannerMissing(INSTALL) from None
    if major != 2:
        raise PlannerMissing(f"{INSTALL}; found OMPL {metadata.version('ompl')}")
    return base, geometric, util


def available() -> bool:
    try:
        _ompl()
    except PlannerMissing:
        return False
    return True


def rrt_star_path(piece: Polygon, start: Sequence[float], goal: Sequence[float],
                  iterations: int, seed: int) -> list[tuple[float, float]] | None:
    """RRT* from start to goal inside ``piece``.

    States are drawn from the piece's bounding box, not the whole map: the free space keeps the
    clearance from the map's edge, so a sample in that band could never be valid."""
    ob, og, ou = _ompl()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(_ompl_seed(seed))
    shapely.prepare(piece)

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    x0, y0, x1, y1 = piece.bounds
    for axis, (low, high) in enumerate(((x0, x1), (y0, y1))):
        bounds.setLow(axis, float(low))
        bounds.setHigh(axis, float(high))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(
        lambda s: bool(shapely.intersects_xy(piece, float(s[0]), float(s[1]))))
    info = setup.getSpaceInformation()

    class CoveredMotion(ob.MotionValidator):  # type: ignore[misc, name-defined]
        def checkMotion(self, a: Any, b: Any, *rest: Any) -> bool:
            return bool(piece.covers(LineString([(a[0], a[1]), (b[0], b[1])])))

    validator = CoveredMotion(info)
    info.setMotionValidator(validator)
    a, b = space.allocState(), space.allocState()
    a[0], a[1] = float(start[0]), float(start[1])
    b[0], b[1] = float(goal[0]), float(goal[1])
    setup.setStartAndGoalStates(a, b)
    setup.setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    setup.setPlanner(og.RRTstar(info))

    done = [0]

    def spent() -> bool:
        done[0] += 1
        return done[0] > iterations

    setup.solve(ob.PlannerTerminationCondition(spent))
    if not setup.haveExactSolutionPath():
        return None
    setup.simplifySolution()
    path = setup.getSolutionPath()
    points = [(float(path.getState(i)[0]), float(path.getState(i)[1]))
              for i in range(path.getStateCount())]
    points[0] = (float(start[0]), float(start[1]))
    points[-1] = (float(goal[0]), float(goal[1]))
    return points


def _ompl_seed(seed: int) -> int:
    """OMPL's seed from the world's: its own stream of the world's one seed (OMPL refuses 0)."""
    state = np.random.SeedSequence([seed, 0x504C414E]).generate_state(1)[0]
    return int(state % (2**31 - 1)) + 1
