"""Method 3's potential field (section VI of the paper): danger regions repel, the goal attracts.

The field acts on the herd centre ``p``. Each danger region ``i`` (centre ``c_i``, influence
radius ``r_i``, constant ``k_i``) repels with the paper's

    U_rep,i(p) = 1/2 k_i (1/d_i - 1/r_i)^2              d_i = |p - c_i|
    F_rep,i(p) = -grad U_rep,i = k_i (1/d_i - 1/r_i) (p - c_i) / d_i^3

and the goal ``g`` attracts. Two places where the paper is loose are explicit options:

* ``attraction``: the paper calls the goal field conical and writes ``U_att = k_goal |p - g|``,
  but then gives ``F_att = -k_goal (p - g)``, the gradient of the quadratic bowl
  ``1/2 k_goal |p - g|^2``. ``conical`` (the potential as named and written) pulls with the
  constant magnitude ``k_goal``, so the balance between attraction and repulsion is the same
  everywhere on the map; ``quadratic`` uses the written force, whose pull grows with the
  distance to the goal (far from the goal the regions then deflect the herd less);
  ``geodesic`` (Method 3's default) is the cone with the distance measured round the regions'
  balance discs (:mod:`herdphys.model.geodesic`): the conical field wherever the goal is in view,
  without the hollow in front of two close regions where the conical one holds a herd.
* ``repulsion``: ``(1/d - 1/r)`` changes sign at ``d = r``, so as written a region *attracts*
  everything beyond its influence radius (weakly, tending to 0 far away). ``cutoff`` (the
  default, the usual rule) sets ``U_rep = F_rep = 0`` for ``d >= r``; both are continuous there.
  ``as_written`` applies the formula everywhere.

``d_i`` is measured from the region's centre, as in the paper (for a polygon, its vertex
centroid), so the influence radius ``r_i`` (``danger[].influence`` in a world file) must exceed
the region's own size for the herd to be repelled before it reaches the region. The paper gives
no constants; unless a world sets them, :meth:`Field.from_world` derives them from the map and
the herd: region i's repulsion balances the goal's pull the herd's clearance outside its edge
(:func:`balancing_constant`, :func:`herdphys.model.spread.herd_clearance`) and reaches the leader's
regulated distance beyond that (:func:`regulated_distance`); docs/maps.md gives the reasons.

Only the direction of the total force steers the herd (the controller normalises it), so for
the conical goal field only the ratios ``k_i / k_goal`` matter.

Use::

    from herdphys.model.fields import Field, grid
    field = Field.from_world(world)            # parameters from a potential_field controller
    field.force([[100.0, 80.0]])               # (1, 2) total force at one point
    g = grid(field, (0, 600, 0, 400), nx=121, ny=81)   # g.potential (81, 121), g.force (81, 121, 2)

The potential is ``+inf`` at a region's centre and the force there (and at the goal, for the
conical field) is taken as zero: both are singular points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from herdphys.model.geodesic import GeodesicGoal, carrot
from herdphys.model.kernels import njit
from herdphys.model.mapedge import EdgeBand, edge_term
from herdphys.schema.fields import (
    K_GOAL,
    REPULSION,
    Attraction,
    FieldConstants,
    Repulsion,
)

if TYPE_CHECKING:
    from herdphys.schema.world import World

COMPILE_ABOVE = 200_000
"""Point-corner pairs of one :meth:`Field.evaluate` above which the kernels are compiled: a
geodesic pull in plain Python is slow per pair, but compiling costs seconds, so only a large
evaluation (a figure's grid) pays for it."""





def _herd_start(world: World) -> tuple[float, float]:
    herd = world.herd
    if herd.start is not None:
        return (float(herd.start.center[0]), float(herd.start.center[1]))
    points = herd.positions or [(0.0, 0.0)]
    return (sum(p[0] for p in points) / len(points), sum(p[1] for p in points) / len(points))


def regulated_distance(world: World, k_L: float) -> float:
    """The leader's regulated distance from the herd, ``k_L / v`` (m), ``v`` the herd's walking
    speed (:func:`herdphys.model.spread.herd_walking_speed`); the herd's radius if it does not
    walk."""
    from herdphys.model.spread import expected_herd_radius, herd_walking_speed

    speed = herd_walking_speed(world)
    if not 0.0 < speed < math.inf:
        return expected_herd_radius(world)
    return k_L / speed


def _edge_band(world: World, consts: FieldConstants, goal: tuple[float, float]) -> EdgeBand:
    """The map's edge bands (:mod:`herdphys.model.mapedge`): the balance at the herd's
    clearance ``c`` from the side (1.5 expected radii, or the controller's ``clearance``), the
    band ``2 c`` wide. Not a region's reach (the leader's regulated distance, which is 56 m for
    the paper's herd and five robots but 280 m with one robot, the herd walking slower): a band
    that wide would cover most of a map and bend every field line in it."""
    from herdphys.model.spread import herd_clearance

    clearance = consts.clearance if consts.clearance is not None else herd_clearance(world)
    width, height = float(world.map.width), float(world.map.height)
    corners = ((0.0, 0.0), (width, 0.0), (width, height), (0.0, height))
    pulls = []
    for s in range(4):
        far = max(math.dist(goal, corners[s]), math.dist(goal, corners[(s + 1) % 4]))
        pulls.append(consts.k_goal * (far if consts.attraction == "quadratic" else 1.0))
    return EdgeBand.of(width, height, goal, 2.0 * float(clearance), float(clearance),
                       (pulls[0], pulls[1], pulls[2], pulls[3]))


def balancing_constant(size: float, balance: float, influence: float, pull: float) -> float:
    """The ``k`` whose repulsion equals ``pull`` at ``balance`` m from the region's centre.

    With the cutoff, ``F_rep(d) = k (1/d - 1/r) / d^2`` falls from infinity at the centre to 0
    at the influence radius ``r``, so it crosses any pull once: ``k = pull d^3 r / (r - d)``.
    A balance at or beyond the influence radius cannot be had; the balance is then put halfway
    from the region's edge (``size``) to ``r``."""
    if balance >= influence:
        balance = 0.5 * (max(size, 0.0) + influence)
    # Products, not powers: constants beyond a double become inf, never an OverflowError.
    return pull * balance * balance * balance * influence / (influence - balance)


@njit(cache=True)
def _at(x: float, y: float, gx: float, gy: float, k_goal: float, conical: bool,
        centers: np.ndarray, influence: np.ndarray, k_obst: np.ndarray,
        cutoff: bool, geodesic: bool, g_centers: np.ndarray, g_radii: np.ndarray,
        g_verts: np.ndarray, g_to_goal: np.ndarray, g_fences: np.ndarray, g_clear: float,
        g_goal_clear: float, g_vert_clear: np.ndarray, edge: np.ndarray
        ) -> tuple[float, float, float]:
    """(U, Fx, Fy) of the total field at (x, y)."""
    rest = 0.0
    if geodesic:
        gx, gy, rest = carrot(x, y, gx, gy, g_centers, g_radii, g_verts, g_to_goal, g_fences,
                              g_clear, g_goal_clear, g_vert_clear)
    dx = x - gx
    dy = y - gy
    dist = math.sqrt(dx * dx + dy * dy)
    if conical:
        u = k_goal * (dist + rest)
        if dist > 0.0:
            fx = -k_goal * dx / dist
            fy = -k_goal * dy / dist
        else:
            fx = 0.0
            fy = 0.0
    else:
        u = 0.5 * k_goal * dist * dist
        fx = -k_goal * dx
        fy = -k_goal * dy
    for i in range(centers.shape[0]):
        ox = x - centers[i, 0]
        oy = y - centers[i, 1]
        d = math.sqrt(ox * ox + oy * oy)
        r = influence[i]
        if cutoff and d >= r:
            continue
        if d == 0.0:
            u = math.inf
            continue
        gap = 1.0 / d - 1.0 / r
        u += 0.5 * k_obst[i] * gap * gap
        scale = k_obst[i] * gap / (d * d * d)
        fx += scale * ox
        fy += scale * oy
    eu, ex, ey = edge_term(x, y, edge)
    return u + eu, fx + ex, fy + ey


@njit(cache=True)
def _evaluate(xy: np.ndarray, gx: float, gy: float, k_goal: float, conical: bool,
              centers: np.ndarray, influence: np.ndarray, k_obst: np.ndarray, cutoff: bool,
              geodesic: bool, g_centers: np.ndarray, g_radii: np.ndarray,
              g_verts: np.ndarray, g_to_goal: np.ndarray, g_fences: np.ndarray,
              g_clear: float, g_goal_clear: float, g_vert_clear: np.ndarray,
              edge: np.ndarray, u_out: np.ndarray, f_out: np.ndarray) -> None:
    for j in range(xy.shape[0]):
        u, fx, fy = _at(xy[j, 0], xy[j, 1], gx, gy, k_goal, conical, centers, influence,
                        k_obst, cutoff, geodesic, g_centers, g_radii, g_verts, g_to_goal,
                        g_fences, g_clear, g_goal_clear, g_vert_clear, edge)
        u_out[j] = u
        f_out[j, 0] = fx
        f_out[j, 1] = fy


@dataclass(frozen=True)
class Field:
    """The parameters of one total field: the goal and one repelling circle per danger region."""

    goal: tuple[float, float]
    centers: np.ndarray
    """(k, 2) region centres."""
    influence: np.ndarray
    """(k,) influence radii r_i (m), measured from the centres."""
    k_obst: np.ndarray
    """(k,) repulsion constants k_obst,i."""
    names: tuple[str, ...] = ()
    sizes: np.ndarray | Sequence[float] = ()
    """(k,) each region's size (a circle's radius, a polygon's largest centroid-to-vertex
    distance), for the balance's distance from its edge; zeros if not given."""
    k_goal: float = K_GOAL
    attraction: Attraction = "conical"
    """How the goal pulls (a field built by hand is the paper's cone unless it says so)."""
    repulsion: Repulsion = REPULSION
    geodesic: GeodesicGoal | None = None
    """For the ``geodesic`` attraction: the discs the way to the goal goes round (None: the
    regions' balance discs, built here)."""
    edge: EdgeBand | None = None
    """The map's edge bands (:mod:`herdphys.model.mapedge`); None: no edge term (a field built
    by hand)."""

    def __post_init__(self) -> None:
        if self.attraction not in ("conical", "quadratic", "geodesic"):
            raise ValueError("attraction must be conical, quadratic or geodesic, not "
                             f"{self.attraction!r}")
        if self.repulsion not in ("cutoff", "as_written"):
            raise ValueError(f"repulsion must be cutoff or as_written, not {self.repulsion!r}")
        k = len(self.influence)
        centers = np.ascontiguousarray(self.centers, dtype=np.float64).reshape(k, 2)
        object.__setattr__(self, "centers", centers)
        object.__setattr__(self, "influence",
                           np.ascontiguousarray(self.influence, dtype=np.float64))
        object.__setattr__(self, "k_obst", np.ascontiguousarray(self.k_obst, dtype=np.float64))
        if len(self.k_obst) != k:
            raise ValueError("centers, influence and k_obst need one entry per region")
        if not self.names:
            object.__setattr__(self, "names", tuple(f"region {i}" for i in range(k)))
        sizes = np.zeros(k) if len(self.sizes) == 0 else np.asarray(self.sizes, dtype=float)
        if len(sizes) != k:
            raise ValueError("sizes needs one entry per region")
        object.__setattr__(self, "sizes", sizes)
        if self.attraction == "geodesic" and self.geodesic is None:
            object.__setattr__(self, "geodesic", GeodesicGoal.build(
                self.goal, self.centers, self.balance_distances()))

    @classmethod
    def from_world(cls, world: World) -> Field:
        """The field of a world: its goal and danger regions.

        The constants and options come from the world's controller when it navigates by a
        field (``field_constants()``: Method 3 and its subclasses), else the defaults of this
        module. Region i (size ``s_i``: a circle's radius, a polygon's largest centroid-to-vertex
        distance) gets, unless it sets its own:

        * ``influence`` ``r_i = s_i + clearance + reach``;
        * ``k_obst`` the constants' ``k_obst`` if given, else :func:`balancing_constant`: the
          repulsion equals the goal's pull at ``s_i + clearance`` from the centre.

        Extreme numbers (a herd model that never walks, a region wider than a double) give
        constants of inf or nan, quietly: the run then faults, and ``check`` prints no numpy
        warning among its lines.
        """
        with np.errstate(all="ignore"):
            return cls._of_world(world)

    @classmethod
    def _of_world(cls, world: World) -> Field:
        from herdphys.model.geometry import Regions

        if world.goal is None:
            raise ValueError(f"world {world.name!r} has no goal, so it has no potential field")
        consts = world.controller.field_constants() or FieldConstants()
        regions = Regions.of_danger(world.danger)
        goal = (float(world.goal.center[0]), float(world.goal.center[1]))
        sizes = regions.circles[:, 2]
        influence = np.empty(len(sizes))
        k_obst = np.empty(len(sizes))
        if len(sizes):
            from herdphys.model.spread import herd_clearance

            clearance = (consts.clearance if consts.clearance is not None
                         else herd_clearance(world))
            reach = (consts.reach if consts.reach is not None
                     else regulated_distance(world, consts.k_L))
        for i, d in enumerate(world.danger):
            size = float(sizes[i])
            influence[i] = d.influence if d.influence is not None else size + clearance + reach
            if d.k_obst is not None:
                k_obst[i] = d.k_obst
            elif consts.k_obst is not None:
                k_obst[i] = consts.k_obst
            else:
                pull = consts.k_goal * (1.0 if consts.attraction != "quadratic" else math.dist(
                    goal, regions.centers[i]))
                k_obst[i] = balancing_constant(size, size + clearance, influence[i], pull)
        field = cls(
            goal=goal,
            centers=regions.centers.copy(),
            influence=influence,
            k_obst=k_obst,
            names=regions.names,
            sizes=sizes.copy(),
            k_goal=float(consts.k_goal),
            attraction="conical" if consts.attraction == "geodesic" else consts.attraction,
            repulsion=consts.repulsion,
            edge=_edge_band(world, consts, goal) if consts.edge else None,
        )
        if consts.attraction != "geodesic":
            return field
        fences = np.zeros((0, 4))
        fence_clearance = 0.0
        if world.fences:
            from herdphys.model.split import holding_fences
            from herdphys.model.spread import herd_clearance

            fences = holding_fences(world)
            if len(fences):
                fence_clearance = (consts.clearance if consts.clearance is not None
                                   else herd_clearance(world))
        around = GeodesicGoal.build(goal, field.centers, field.balance_distances(),
                                    keep_out=(_herd_start(world),), fences=fences,
                                    clearance=fence_clearance,
                                    bounds=(0.0, float(world.map.width), 0.0,
                                            float(world.map.height)))
        return replace(field, attraction="geodesic", geodesic=around)

    def balance_distances(self) -> np.ndarray:
        """(k,) how far from each region's centre (m) its repulsion alone equals the goal's
        pull (the pull's magnitude at the region's centre, for the quadratic field).

        No field line of one region's field comes closer: nearer, the repulsion outweighs any
        inward part of the pull, so the herd centre, which walks along the field, is pushed out.
        """
        out = np.empty(len(self.influence))
        for i in range(len(out)):
            centre = self.centers[i]
            pull = self.k_goal * (1.0 if self.attraction != "quadratic" else math.dist(
                self.goal, (float(centre[0]), float(centre[1]))))
            r, k = float(self.influence[i]), float(self.k_obst[i])
            lo, hi = 0.0, r
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if k * (r - mid) > pull * mid * mid * mid * r:   # k (1/d - 1/r) / d^2 > pull
                    lo = mid
                else:
                    hi = mid
            out[i] = 0.5 * (lo + hi)
        return out

    def _args(self) -> tuple[Any, ...]:
        cached = self.__dict__.get("_packed")
        if cached is not None:
            return cached  # type: ignore[no-any-return]
        g = self.geodesic if self.attraction == "geodesic" else None
        empty = np.zeros((0, 2))
        packed = (self.goal[0], self.goal[1], self.k_goal, self.attraction != "quadratic",
                  self.centers, self.influence, self.k_obst, self.repulsion == "cutoff",
                  g is not None, g.centers if g else empty, g.radii if g else np.zeros(0),
                  g.verts if g else empty, g.to_goal if g else np.zeros(0),
                  g.fences if g else np.zeros((0, 4)), g.clearance if g else 0.0,
                  g.goal_clear if g else 0.0, g.vert_clear if g else np.zeros(0),
                  (self.edge or EdgeBand.none()).params)
        object.__setattr__(self, "_packed", packed)
        return packed

    def evaluate(self, xy: np.ndarray | Sequence[Sequence[float]]
                 ) -> tuple[np.ndarray, np.ndarray]:
        """(potential (...), force (..., 2)) at points ``xy`` of shape (..., 2)."""
        pts = np.asarray(xy, dtype=np.float64)
        if pts.shape[-1:] != (2,):
            raise ValueError(f"points must have shape (..., 2), got {pts.shape}")
        flat = np.ascontiguousarray(pts.reshape(-1, 2))
        if self.geodesic is not None and self.attraction == "geodesic" and \
                len(flat) * (len(self.geodesic.verts) + 1) > COMPILE_ABOVE:
            from herdphys.model import kernels

            kernels.compile_kernels()    # a grid for a figure: seconds in plain Python
        u = np.empty(len(flat))
        f = np.empty((len(flat), 2))
        args: tuple[Any, ...] = (flat, *self._args(), u, f)
        _evaluate(*args)
        return u.reshape(pts.shape[:-1]), f.reshape(pts.shape)

    def potential(self, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
        """U_tot at points of shape (..., 2): shape (...)."""
        return self.evaluate(xy)[0]

    def force(self, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
        """F_tot = -grad U_tot at points of shape (..., 2): shape (..., 2)."""
        return self.evaluate(xy)[1]

    def direction(self, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
        """The unit direction of F_tot (the controller's ``n``); zero where the force is zero."""
        f = self.force(xy)
        norm = np.linalg.norm(f, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0.0, f / norm, 0.0)

    def force_at(self, x: float, y: float) -> tuple[float, float]:
        """F_tot at one point, without array overhead (the controller calls this every step)."""
        _, fx, fy = _at(float(x), float(y), *self._args())
        return fx, fy


@dataclass(frozen=True)
class FieldGrid:
    """The field sampled on a regular grid, ready for ``contourf`` / ``quiver`` / ``streamplot``."""

    x: np.ndarray
    """(nx,) x coordinates."""
    y: np.ndarray
    """(ny,) y coordinates."""
    potential: np.ndarray
    """(ny, nx) U_tot; +inf at region centres that fall on the grid."""
    force: np.ndarray
    """(ny, nx, 2) F_tot."""

    @property
    def direction(self) -> np.ndarray:
        """(ny, nx, 2) unit direction of F_tot (zero where it vanishes)."""
        norm = np.linalg.norm(self.force, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0.0, self.force / norm, 0.0)


def potential(field: Field, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """U_tot at points of shape (..., 2)."""
    return field.potential(xy)


def force(field: Field, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """F_tot at points of shape (..., 2)."""
    return field.force(xy)


def direction(field: Field, xy: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """Unit direction of F_tot at points of shape (..., 2)."""
    return field.direction(xy)


def grid(field: Field, extent: tuple[float, float, float, float], nx: int = 121,
         ny: int = 81) -> FieldGrid:
    """Sample the field on ``nx`` x ``ny`` points covering ``extent = (x0, x1, y0, y1)``.

    Rows are y (matplotlib's ``imshow(origin="lower")`` / ``contourf(x, y, U)`` layout).
    """
    if nx < 2 or ny < 2:
        raise ValueError("a grid needs nx >= 2 and ny >= 2")
    x0, x1, y0, y1 = extent
    x = np.linspace(x0, x1, nx)
    y = np.linspace(y0, y1, ny)
    xx, yy = np.meshgrid(x, y)
    u, f = field.evaluate(np.stack([xx, yy], axis=-1))
    return FieldGrid(x, y, u, f)
