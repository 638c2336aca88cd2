"""Method 3, potential-field navigation (section VI of the paper).

The herd centre should descend the total field of :mod:`herdphys.model.fields` (danger regions
repel,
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
  ``attraction`` and ``repulsion``; see :mod:`herdphys.model.fields` for what each means. The
  default
  goal field, ``geodesic``, measures the distance to the goal round the regions, so two regions
  close together leave no hollow for the herd to stall in (the paper worlds keep ``conical``).
* The paper gives no field constants. By default they come from the map and the herd
  (:meth:`herdphys.model.fields.Field.from_world`): each region's repulsion balances the goal's pull
  ``clearance`` outside its edge (1.5 herd radii), and reaches ``reach`` beyond that (the
  leader's regulated distance).

``explore`` (the paper's future work, section VIII) lets the leader range farther ahead while
the herd is far from every danger region, as Method 2's gain grows away from the bounds:

    k = k_L + (alpha - k_L) w,        w = clip(g / ramp, 0, 1)

``g`` being the herd centre's distance to the nearest region's influence circle (where the field
begins to act), so inside any region's field ``k = k_L``, plain Method 3. The leader then settles
about ``k / v`` ahead (``v`` the herd's walking speed). When the herd nears a region ``k`` falls,
the leader moves slower than the herd and the herd closes up; ``ramp`` (default: the lead to give
up, ``(alpha - k_L) / v``) is how far out that starts. It is an option of this method rather than
a method of its own because it is Method 3 with one rule more (its field, its law, its keys), and
``--set controller.explore={}`` then compares the two on any world.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field as Default
from pydantic import Strict, model_validator

from herdphys.controllers.base import Context, Controller, register
from herdphys.model.fields import Field
from herdphys.schema.fields import (
    ATTRACTION,
    K_GOAL,
    REPULSION,
    Attraction,
    FieldConstants,
    Repulsion,
)
from herdphys.schema.rows import Telemetry
from herdphys.schema.world import ControllerSpec, NonNegative, Positive, Section, World

if TYPE_CHECKING:
    from herdphys.model.state import SimState

Auto = Literal["auto"]


class ExploreSpec(Section):
    """Method 3 that explores: a gain that grows from ``k_L`` to ``alpha`` away from danger."""

    alpha: Positive = 10.0
    """Gain (m^2/s) when the herd is at least ``ramp`` outside every region's influence (Method
    2's default alpha): the leader then settles about ``alpha / v`` ahead of the herd."""
    ramp: Positive | Auto = "auto"
    """Distance (m) outside the regions' influence over which the gain grows from ``k_L`` to
    ``alpha``; ``auto``: ``(alpha - k_L) / v``, the lead the leader gives up near danger."""


class PotentialFieldSpec(ControllerSpec):
    method: Literal["potential_field"] = "potential_field"
    k_L: Positive = 3.0
    """Gain (m^2/s) of the separation law, as Method 1's ``k_L``."""
    k_goal: Positive = K_GOAL
    """Goal constant: the conical pull's magnitude (quadratic: per metre from the goal)."""
    k_obst: Positive | Auto = "auto"
    """Repulsion constant of every danger region that sets no ``k_obst`` of its own; ``auto``:
    each region the one that balances the goal's pull ``clearance`` outside its edge."""
    clearance: NonNegative | Auto = "auto"
    """How far (m) outside a region's edge the herd centre is held (where the region's
    repulsion balances the goal's pull); ``auto``: 1.5 times the herd's expected radius."""
    reach: NonNegative | Auto = "auto"
    """How far (m) beyond that balance a region's influence reaches, for regions that set no
    ``influence``; ``auto``: the leader's regulated distance ``k_L / v``."""
    attraction: Attraction = ATTRACTION
    """``conical``: U = k_goal |p - g| (as the paper names it); ``quadratic``: the gradient it
    writes, F = -k_goal (p - g)."""
    repulsion: Repulsion = REPULSION
    """``cutoff``: no repulsion beyond a region's influence radius; ``as_written``: the formula
    everywhere (it attracts beyond the radius)."""
    min_distance: Positive = 1.0
    """Floor on |p_L - p_f| (m) in the speed law."""
    edge: Annotated[bool, Strict()] = True
    """Whether the field turns the herd from the map's edge (a band along each side,
    :mod:`herdphys.model.mapedge`); false: the paper's field of regions and goal only, as the
    paper's worlds keep it."""
    explore: Annotated[ExploreSpec | None, Default(default=None)]
    """``{alpha, ramp}``: let the leader range farther ahead away from danger (``{}`` for the
    defaults); null: plain Method 3."""

    needs_goal: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "Method 3 · potential field"

    @model_validator(mode="after")
    def _explore_grows(self) -> PotentialFieldSpec:
        if self.explore is not None and self.explore.alpha < self.k_L:
            raise ValueError(f"explore.alpha ({self.explore.alpha:g}) is below k_L "
                             f"({self.k_L:g}): exploring would bring the leader closer")
        return self

    @property
    def title(self) -> str:
        base = super().title
        return base.replace(self.label, f"{self.label} (explores)", 1) if self.explore \
            else base

    def field_constants(self) -> FieldConstants:
        return FieldConstants(
            k_goal=float(self.k_goal),
            k_obst=None if self.k_obst == "auto" else float(self.k_obst),
            attraction=self.attraction, repulsion=self.repulsion,
            clearance=None if self.clearance == "auto" else float(self.clearance),
            reach=None if self.reach == "auto" else float(self.reach),
            k_L=float(self.k_L), edge=self.edge)

    def world_warnings(self, world: World) -> list[str]:
        """Regions whose field lets the herd centre nearer their edge than the herd is wide."""
        from herdphys.model.spread import expected_herd_radius

        if world.goal is None or not world.danger:
            return []
        field = Field.from_world(world)
        radius = expected_herd_radius(world)
        balance = field.balance_distances()
        out = []
        for i, region in enumerate(world.danger):
            size = float(field.sizes[i])
            margin = float(balance[i]) - size
            if margin < radius:
                where = (f"{margin:.0f} m outside its edge" if margin > 0.0
                         else "only inside it")
                out.append(
                    f"danger[{i}] ({region.name}): Method 3 holds the herd centre back "
                    f"{where}, less than the herd's expected radius {_metres(radius)}, so cows "
                    f"will stray in; leave danger[{i}].influence and k_obst unset (and "
                    "controller.k_obst, clearance, reach auto) for a field made for this herd")
        return out


def _metres(x: float) -> str:
    """A length for a message: whole metres, in powers of ten beyond a million."""
    return f"{x:.0f} m" if abs(x) < 1e6 else f"{x:.3g} m"


SEPARATION = Telemetry("separation", unit="m", tex="separation $d_{fL}$")
"""The leader's distance from the herd centre."""
EXPLORE_GAIN = Telemetry("gain", label="k_L", tex="gain $k_L$", digits=2, stands_for="k_L")
"""The exploring gain (with ``explore`` only)."""


class PotentialField(Controller):
    """Keeps the leader ahead of the herd centre along the field's unit direction."""

    keeps_robots_on_map = True

    telemetry_names: tuple[str, ...] = (SEPARATION,)

    def __init__(self, spec: PotentialFieldSpec, context: Context) -> None:
        if spec.explore is not None:
            self.telemetry_names = (SEPARATION, EXPLORE_GAIN)
        super().__init__(spec, context)
        self.field = Field.from_world(context.world)
        self.k_L = float(spec.k_L)
        self.min_distance = float(spec.min_distance)
        self.nx, self.ny = 1.0, 0.0
        self.explore = _Explore.build(spec, self.field, context.world)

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

    def way_on(self, state: SimState) -> np.ndarray | None:
        """The field's direction at the herd centre: the way the leader leads it on."""
        return np.array([self.nx, self.ny])

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        cx, cy = float(state.herd_center[0]), float(state.herd_center[1])
        self._update_direction(cx, cy)
        nx, ny = self.nx, self.ny
        dx = float(state.robots[0, 0]) - cx
        dy = float(state.robots[0, 1]) - cy
        dist = math.hypot(dx, dy)
        self.telemetry[0] = dist
        gain = self.k_L
        if self.explore is not None:
            gain = self.explore.gain(cx, cy)
            self.telemetry[1] = gain
        speed = gain / max(dist, self.min_distance)
        ux = (dist * nx - dx) / self.dt + speed * nx
        uy = (dist * ny - dy) / self.dt + speed * ny
        return ux, uy


class _Explore:
    """The exploring gain ``k_L + (alpha - k_L) w`` (see the module's docs)."""

    def __init__(self, k_L: float, alpha: float, ramp: float, field: Field) -> None:
        self.k_L, self.alpha, self.ramp = k_L, alpha, ramp
        self.centers = [(float(c[0]), float(c[1])) for c in field.centers]
        self.influence = [float(r) for r in field.influence]

    @classmethod
    def build(cls, spec: PotentialFieldSpec, field: Field, world: World) -> _Explore | None:
        if spec.explore is None:
            return None
        from herdphys.model.fields import regulated_distance

        alpha, k_L = float(spec.explore.alpha), float(spec.k_L)
        ramp = spec.explore.ramp
        if ramp == "auto":
            ramp = max(regulated_distance(world, alpha) - regulated_distance(world, k_L), 1.0)
        return cls(k_L, alpha, float(ramp), field)

    def weight(self, x: float, y: float) -> float:
        """0 inside any region's influence, 1 from ``ramp`` outside every one."""
        gap = math.inf
        for (cx, cy), r in zip(self.centers, self.influence, strict=True):
            gap = min(gap, math.hypot(x - cx, y - cy) - r)
        return min(max(gap / self.ramp, 0.0), 1.0)

    def gain(self, x: float, y: float) -> float:
        return self.k_L + (self.alpha - self.k_L) * self.weight(x, y)


register(PotentialFieldSpec, PotentialField)
