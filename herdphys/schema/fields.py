"""The potential field's constants: what a controller that navigates by a field (Method 3 and
its subclasses) hands the field builder (:meth:`herdphys.model.fields.Field.from_world`), and
the defaults it falls back on. Here, below the model, so the world's controller spec can name
them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Attraction = Literal["conical", "quadratic", "geodesic"]
Repulsion = Literal["cutoff", "as_written"]

K_GOAL = 1.0
"""Default goal constant (the unit: only ratios to it matter for the conical field)."""
K_OBST = 3.0e6
"""The repulsion constant the paper worlds set (m^3 per unit of k_goal): for a 30 m region with
a 90 m influence radius it balances the conical goal pull of 1 about 76.5 m from the centre, 47
m outside the edge. Without such a setting each region gets its own constant (see
:func:`balancing_constant`)."""
ATTRACTION: Attraction = "geodesic"
REPULSION: Repulsion = "cutoff"


@dataclass(frozen=True)
class FieldConstants:
    """The constants a field is built with (a controller that navigates by one supplies its
    own through ``ControllerSpec.field_constants``). ``None`` means: derive it from the map and
    the herd when the field is built (:meth:`Field.from_world`)."""

    k_goal: float = K_GOAL
    k_obst: float | None = None
    """One repulsion constant for every region that sets none; None: each region its own,
    balancing the goal's pull ``clearance`` outside its edge."""
    attraction: Attraction = ATTRACTION
    repulsion: Repulsion = REPULSION
    clearance: float | None = None
    """How far (m) outside a region's edge its repulsion balances the goal's pull; None: the
    herd's (:func:`herdphys.model.spread.herd_clearance`)."""
    reach: float | None = None
    """How far (m) beyond that balance a region's influence reaches; None: the leader's
    regulated distance (:func:`regulated_distance`)."""
    k_L: float = 3.0
    """The leader's gain, for its regulated distance ``k_L / v``."""
    edge: bool = True
    """Whether the field has the map's edge bands (:mod:`herdphys.model.mapedge`)."""
