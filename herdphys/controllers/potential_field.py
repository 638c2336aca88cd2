"""Method 3, potential-field navigation (section VI of the paper).

The herd centre should descend the total field of :mod:`herdphys.fields` (danger regions repel,
the goal attracts). The leader only steers the herd's heading, so only the field's unit
direction ``n = F_tot(p_f) / |F_tot(p_f)|`` is used. With ``p_fL = p_L - p_f`` and
``d_fL = |p_fL|``:

    p_L1' = (d_fL n - p_fL) / dt        puts the leader on the line p_f + n s, at distance d_fL
    p_L2' = k_L / d_fL * n              moves it along n at Method 1's speed law
    u = p_L1' + p_L2'

so after the step the leader stands at ``p_f + (d_fL + k_L / d_fL * dt) n``, and the herd, which
walks toward the leader, walks along ``n``; the separation settles where the leader's speed
matches the herd's, as in Method 1.

Decisions where the paper is loose:

* The paper writes ``p_L2' = d_fL' * dt * n``, a distance, not a velocity; ``d_fL' * n`` is used
  (the same number at the paper's ``dt = 1 s``).
* ``d_fL`` in the speed law is floored at ``min_distance``, as in Methods 1 and 2.
* Where the total force vanishes (at a balance point of the field) the last direction is kept.
* The goal field and the repulsion beyond a region's influence radius are the options
  ``attraction`` and ``repulsion``; see :mod:`herdphys.fields` for what each means.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar, Literal

from herdphys.controllers.base import Context, Controller, register
from herdphys.fields import (
    ATTRACTION,
    K_GOAL,
    K_OBST,
    REPULSION,
    Attraction,
    Field,
    FieldConstants,
    Repulsion,
)
from herdphys.world import ControllerSpec, Positive, World

if TYPE_CHECKING:
    from herdphys.state import SimState


class PotentialFieldSpec(ControllerSpec):
    method: Literal["potential_field"] = "potential_field"
    k_L: Positive = 3.0
    """Gain (m^2/s) of the separation law, as Method 1's ``k_L``."""
    k_goal: Positive = K_GOAL
    """Goal constant: the conical pull's magnitude (quadratic: per metre from the goal)."""
    k_obst: Positive = K_OBST
    """Repulsion constant of every danger region that sets no ``k_obst`` of its own."""
    attraction: Attraction = ATTRACTION
    """``conical``: U = k_goal |p - g| (as the paper names it); ``quadratic``: the gradient it
    writes, F = -k_goal (p - g)."""
    repulsion: Repulsion = REPULSION
    """``cutoff``: no repulsion beyond a region's influence radius; ``as_written``: the formula
    everywhere (it attracts beyond the radius)."""
    min_distance: Positive = 1.0
    """Floor on |p_L - p_f| (m) in the speed law."""

    needs_goal: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "Method 3 · potential field"

    def field_constants(self) -> FieldConstants:
        return FieldConstants(float(self.k_goal), float(self.k_obst), self.attraction,
                              self.repulsion)

    def world_warnings(self, world: World) -> list[str]:
        """Regions whose influence radius does not reach beyond their own edge."""
        out = []
        field = Field.from_world(world)
        for i, region in enumerate(world.danger):
            size = _size(region.circle.radius if region.circle else None, region.polygon)
            if field.influence[i] <= size:
                out.append(
                    f"danger[{i}] ({region.name}): influence {field.influence[i]:g} m does not "
                    f"exceed the region's size {size:g} m, so Method 3 repels the herd only once "
                    f"it is inside; set danger[{i}].influence (e.g. {size + 60:g})")
        return out


def _size(radius: float | None, polygon: list[tuple[float, float]] | None) -> float:
    """A circle's radius, or a polygon's largest centroid-to-vertex distance."""
    if radius is not None:
        return float(radius)
    assert polygon is not None
    cx = sum(p[0] for p in polygon) / len(polygon)
    cy = sum(p[1] for p in polygon) / len(polygon)
    return max(math.hypot(p[0] - cx, p[1] - cy) for p in polygon)


class PotentialField(Controller):
    """Keeps the leader ahead of the herd centre along the field's unit direction."""

    telemetry_names = ("separation",)

    def __init__(self, spec: PotentialFieldSpec, context: Context) -> None:
        super().__init__(spec, context)
        self.field = Field.from_world(context.world)
        self.k_L = float(spec.k_L)
        self.min_distance = float(spec.min_distance)
        self.nx, self.ny = 1.0, 0.0

    def reset(self, state: SimState) -> None:
        c, leader = state.herd_center, state.robots[0]
        if not self._update_direction(float(c[0]), float(c[1])):
            dx, dy = float(leader[0] - c[0]), float(leader[1] - c[1])
            dist = math.hypot(dx, dy)
            if dist > 0.0:
                self.nx, self.ny = dx / dist, dy / dist

    def _update_direction(self, x: float, y: float) -> bool:
        fx, fy = self.field.force_at(x, y)
        norm = math.hypot(fx, fy)
        if norm == 0.0 or not math.isfinite(norm):
            return False
        self.nx, self.ny = fx / norm, fy / norm
        return True

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        cx, cy = float(state.herd_center[0]), float(state.herd_center[1])
        self._update_direction(cx, cy)
        nx, ny = self.nx, self.ny
        dx = float(state.robots[0, 0]) - cx
        dy = float(state.robots[0, 1]) - cy
        dist = math.hypot(dx, dy)
        self.telemetry[0] = dist
        speed = self.k_L / max(dist, self.min_distance)
        ux = (dist * nx - dx) / self.dt + speed * nx
        uy = (dist * ny - dy) / self.dt + speed * ny
        return ux, uy


register(PotentialFieldSpec, PotentialField)
