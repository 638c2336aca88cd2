"""The goal: a disc or a pen (a polygon), which cows are inside it, and when the run ends.

One place answers "is this cow in the goal": the end rule, ``cows_in_goal``, the controllers
that count delivered cows and the Strömbom herd's ``delivered: leave`` all ask
:meth:`Goal.contains`. A disc counts a point inside when its squared distance from the centre
is below the squared radius, as the compiled per-step observe does; a polygon by the even-odd
rule, as danger regions are.

``center`` is where controllers and planning aim (a pen's is its representative point, see
:class:`herdphys.schema.world.GoalSpec`); ``radius`` is the disc's, or, for a pen, the distance
from that point to the pen's nearest side: the largest disc about the aim point that lies
inside the pen, the scale a controller that thinks of the goal as a disc reads.

The end rule (``goal.until``): ``center``, the herd centre inside the goal, or ``{cows: F}``,
at least that share of the cows inside. The default rule on a disc is checked by the compiled
observe, as it always was (:attr:`Goal.observed_by_kernel`); any other by :meth:`Goal.reached`
after each step, O(m) for a disc and O(m v) for a pen of v sides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from herdphys.model.geometry import _inside_polygon, _polygon_edge_distance
from herdphys.model.kernels import njit
from herdphys.schema.world import GoalSpec


@njit(cache=True)
def _inside_pen(verts: np.ndarray, xy: np.ndarray, out: np.ndarray) -> None:
    for i in range(xy.shape[0]):
        out[i] = _inside_polygon(verts, 0, verts.shape[0], xy[i, 0], xy[i, 1])


@dataclass(frozen=True)
class Goal:
    """A world's goal, built once (see the module's docs)."""

    center: np.ndarray
    """(2,) the point controllers and planning aim at."""
    radius: float
    """The disc's radius, or a pen's largest disc about ``center`` inside it (m)."""
    polygon: np.ndarray | None = None
    """(v, 2) the pen's corners, or None for a disc."""
    until_cows: float | None = None
    """The share of the cows inside that ends the run, or None (the herd centre ends it)."""

    @classmethod
    def of(cls, spec: GoalSpec) -> Goal:
        center = np.array(spec.center, dtype=np.float64)
        if spec.polygon is None:
            assert spec.radius is not None, "a disc goal has a radius (validated)"
            return cls(center, float(spec.radius), None, spec.until_cows)
        verts = np.ascontiguousarray(spec.polygon, dtype=np.float64)
        inner = float(_polygon_edge_distance(verts, 0, len(verts), float(center[0]),
                                             float(center[1])))
        return cls(center, inner, verts, spec.until_cows)

    @property
    def observed_by_kernel(self) -> bool:
        """Whether the compiled observe checks the end rule (a disc, the herd centre in it)."""
        return self.polygon is None and self.until_cows is None

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """(N,) whether each point of ``xy`` (N, 2) is inside the goal."""
        if self.polygon is None:
            gap = xy - self.center
            return gap[:, 0] ** 2 + gap[:, 1] ** 2 < self.radius ** 2
        out = np.zeros(len(xy), dtype=np.bool_)
        _inside_pen(self.polygon, np.ascontiguousarray(xy, dtype=np.float64), out)
        return out

    def fraction_inside(self, cows: np.ndarray) -> float:
        """The share of ``cows`` (m, 2) inside the goal (0 for no cows)."""
        if len(cows) == 0:
            return 0.0
        return int(np.count_nonzero(self.contains(cows))) / len(cows)

    def reached(self, cows: np.ndarray, herd_center: np.ndarray) -> bool:
        """Whether the end rule is met by this state."""
        if self.until_cows is None:
            return bool(self.contains(np.asarray(herd_center, dtype=np.float64).reshape(1, 2))[0])
        inside = int(np.count_nonzero(self.contains(cows)))
        return inside >= math.ceil(self.until_cows * len(cows) - 1e-9)
