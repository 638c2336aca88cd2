"""World -> pymunk Space, and bulk reads and writes of body state through ``pymunk.batch``.

Why one pymunk step is the paper's difference equation: Chipmunk first moves every body,
``p += v * h``, then updates velocities, ``v = v * damping**h + f / mass * h``. The paper's step
is ``p' = p + dt * v``, ``v' = a * v + F(p)`` with F taken at the old positions: the same order.
With ``space.damping = a ** (1 / dt)`` and a force of ``F * mass / dt`` one pymunk step is one
paper step; with ``dt = 1``, ``mass = 1`` and one substep it is the same to the last bit.

With k substeps of h = dt / k the constant force would add only ``F * (1 - a) / (k (1 - a**(1/k)))``
to the velocity over the step (0.965 F at k = 8), so every force is scaled by the inverse of that
factor: without contacts a step still gives exactly ``v' = a v + F``. Chipmunk clears forces
after each step, so they are written again before each substep.

Paper mode has no shapes at all, so nothing can collide. Contact mode gives cows and robots
circle shapes, fences static segments (one static body per fence) and danger regions static
shapes that collide with nothing (see ``DANGER_FILTER``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymunk
import pymunk.autogeometry
import pymunk.batch as batch

from herdphys.engine.bulk import BulkReader
from herdphys.model.kernels import njit
from herdphys.model.mapgeometry import Fences
from herdphys.schema.world import World

COW = 1
ROBOT = 2
FENCE = 3
DANGER = 4

_READ = batch.BodyFields.POSITION | batch.BodyFields.VELOCITY
_WRITE = batch.BodyFields.VELOCITY | batch.BodyFields.FORCE
_WRITE_FORCE = batch.BodyFields.FORCE


def spatial_hash(world: World) -> tuple[float, int] | None:
    """``(cell size, cells)`` for ``Space.use_spatial_hash``, or None for pymunk's tree.

    pymunk suggests cells the size of a body and about ten cells a body; 1.5 diameters
    measured as well as any (tools/benchmarks/bench_broadphase.py).
    """
    if world.physics.broadphase != "hash":
        return None
    cell = world.physics.hash_cell
    if cell is None:
        cell = 3.0 * max(world.herd.radius, world.robots.radius)
    return cell, 10 * (world.herd.size + world.robots.size)


def substep_force_scale(damping: float, substeps: int) -> float:
    """The factor that makes k substeps of a constant force add the full F to the velocity."""
    if substeps == 1 or damping == 1.0:
        return 1.0
    per_substep = damping ** (1.0 / substeps)
    return substeps * (1.0 - per_substep) / (1.0 - damping)


@njit(cache=True)
def _unpack(table: np.ndarray, rows: np.ndarray, pos_col: int, vel_col: int,
            positions: np.ndarray, velocities: np.ndarray) -> None:
    for i in range(rows.shape[0]):
        r = rows[i]
        positions[i, 0] = table[r, pos_col]
        positions[i, 1] = table[r, pos_col + 1]
        velocities[i, 0] = table[r, vel_col]
        velocities[i, 1] = table[r, vel_col + 1]


@njit(cache=True)
def _pack(out: np.ndarray, rows: np.ndarray, col: int, values: np.ndarray) -> None:
    for i in range(rows.shape[0]):
        r = rows[i]
        out[r, col] = values[i, 0]
        out[r, col + 1] = values[i, 1]


@njit(cache=True)
def _pack2(out: np.ndarray, rows: np.ndarray, col_a: int, a: np.ndarray, col_b: int,
           b: np.ndarray) -> None:
    for i in range(rows.shape[0]):
        r = rows[i]
        out[r, col_a] = a[i, 0]
        out[r, col_a + 1] = a[i, 1]
        out[r, col_b] = b[i, 0]
        out[r, col_b + 1] = b[i, 1]


class BodyTable:
    """Positions and velocities of the cows then the robots, read and written in bulk.

    ``pymunk.batch`` walks bodies in the engine's own order, so the rows are mapped to ours by
    body id once, when the space is complete (the space is never changed after building).
    Field offsets come from ``pymunk.batch.get_body_layout``, never hard-coded.
    """

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body]) -> None:
        self.space = space
        ids = batch.Buffer()
        batch.get_space_bodies(space, batch.BodyFields.BODY_ID, ids)
        engine_ids = np.frombuffer(ids.int_buf(), dtype=np.uintp).tolist()
        # The engine also walks the static body once shapes hang on it: it keeps a zero row.
        row_of = {body_id: row for row, body_id in enumerate(engine_ids)}
        self.rows = np.array([row_of[b.id] for b in bodies], dtype=np.intp)
        engine_rows = len(engine_ids)

        self._reader = BulkReader(space, _READ)
        read = self._reader.layout
        self._pos_col = read[batch.BodyFields.POSITION][0]
        self._vel_col = read[batch.BodyFields.VELOCITY][0]

        write = batch.get_body_layout(_WRITE)
        self._out = np.zeros((engine_rows, write.float_stride))
        self._out_vel_col = write[batch.BodyFields.VELOCITY][0]
        self._out_force_col = write[batch.BodyFields.FORCE][0]
        self._write = batch.Buffer()
        self._write.set_float_buf(self._out)

        force_only = batch.get_body_layout(_WRITE_FORCE)
        self._force_out = np.zeros((engine_rows, force_only.float_stride))
        self._force_col = force_only[batch.BodyFields.FORCE][0]
        self._write_force = batch.Buffer()
        self._write_force.set_float_buf(self._force_out)

    def read(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        """Fill (N, 2) arrays with every body's position and velocity, in our order."""
        _, table = self._reader.read()
        _unpack(table, self.rows, self._pos_col, self._vel_col, positions, velocities)

    def write(self, velocities: np.ndarray, forces: np.ndarray) -> None:
        """Set every body's velocity and force (rows in our order)."""
        _pack2(self._out, self.rows, self._out_vel_col, velocities, self._out_force_col, forces)
        batch.set_space_bodies(self.space, _WRITE, self._write)

    def write_forces(self, forces: np.ndarray) -> None:
        """Set every body's force only (contact mode, and the substeps after the first)."""
        _pack(self._force_out, self.rows, self._force_col, forces)
        batch.set_space_bodies(self.space, _WRITE_FORCE, self._write_force)


@dataclass
class Bodies:
    """The pymunk objects of a world. Shapes hold only weak references to bodies: keep these."""

    space: pymunk.Space
    cows: list[pymunk.Body]
    robots: list[pymunk.Body]
    fences: list[pymunk.Body] = field(default_factory=list)
    """One static body per fence (in ``world.all_fences`` order: the map's border last, when
    fenced), so a contact names its fence."""
    regions: list[pymunk.Body] = field(default_factory=list)
    """One static body per danger region, carrying the region's shapes."""
    shapes: list[pymunk.Shape] = field(default_factory=list)


DANGER_FILTER = pymunk.ShapeFilter(categories=1 << 4, mask=0)
"""Danger regions are shapes that collide with nothing: part of the space (its queries find
them with a matching filter), while a body's overlap with a region is measured exactly from
the geometry each step (:mod:`herdphys.engine.metrics`), not from sensor callbacks."""


def build_space(world: World, cows: np.ndarray, robots: np.ndarray, contact: bool,
                fences: Fences | None = None) -> Bodies:
    """The pymunk space of a world, with bodies at the given start positions, at rest.

    ``contact``: cows and robots get circle shapes and fences solid segments (``fences``, the
    map geometry's: the one place a fence is cut into segments); without it (paper mode)
    bodies have no shapes and robots are kinematic, so nothing collides.
    """
    space = pymunk.Space()
    space.damping = world.herd.model.damping ** (1.0 / world.time.dt)
    space.sleep_time_threshold = float("inf")
    space.iterations = world.physics.iterations
    space.collision_slop = world.physics.collision_slop
    cells = spatial_hash(world)
    if cells is not None:
        space.use_spatial_hash(*cells)
    out = Bodies(space, [], [])

    for x, y in cows:
        body = pymunk.Body(world.herd.mass, float("inf"))
        body.position = (float(x), float(y))
        space.add(body)
        out.cows.append(body)
        if contact:
            _add_circle(out, body, world.herd.radius, COW, world)

    for x, y in robots:
        if contact:
            body = pymunk.Body(world.robots.mass, float("inf"))
        else:
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        body.position = (float(x), float(y))
        space.add(body)
        out.robots.append(body)
        if contact:
            _add_circle(out, body, world.robots.radius, ROBOT, world)

    if contact:
        # The fences' segments as the map's geometry cut them (the run's own, when given),
        # grouped by the fence they belong to.
        fences = Fences.from_world(world) if fences is None else fences
        pieces: list[list[tuple[list[float], float]]] = [[] for _ in world.all_fences]
        for segment, half, owner in zip(fences.segments.tolist(), fences.half.tolist(),
                                        fences.owner.tolist(), strict=True):
            pieces[owner].append((segment, half))
        for own in pieces:
            body = pymunk.Body(body_type=pymunk.Body.STATIC)
            space.add(body)
            out.fences.append(body)
            for (ax, ay, bx, by), half in own:
                seg = pymunk.Segment(body, (ax, ay), (bx, by), half)
                seg.friction = world.physics.friction
                seg.elasticity = world.physics.elasticity
                seg.collision_type = FENCE
                space.add(seg)
                out.shapes.append(seg)
        for region in world.danger:
            body = pymunk.Body(body_type=pymunk.Body.STATIC)
            space.add(body)
            out.regions.append(body)
            for shape in _danger_shapes(body, region.circle, region.polygon):
                shape.sensor = True
                shape.filter = DANGER_FILTER
                shape.collision_type = DANGER
                space.add(shape)
                out.shapes.append(shape)
    return out


def _add_circle(out: Bodies, body: pymunk.Body, radius: float, kind: int, world: World) -> None:
    shape = pymunk.Circle(body, radius)
    shape.friction = world.physics.friction
    shape.elasticity = world.physics.elasticity
    shape.collision_type = kind
    out.space.add(shape)
    out.shapes.append(shape)


def _danger_shapes(static: pymunk.Body, circle: object, polygon: list[tuple[float, float]] | None
                   ) -> list[pymunk.Shape]:
    if circle is not None:
        return [pymunk.Circle(static, circle.radius, offset=circle.center)]  # type: ignore[attr-defined]
    assert polygon is not None
    points = list(polygon)
    if _signed_area(points) < 0:           # pymunk wants counter-clockwise winding
        points.reverse()
    pieces = pymunk.autogeometry.convex_decomposition([*points, points[0]], 0.01)
    return [pymunk.Poly(static, list(piece)) for piece in pieces]


def _signed_area(points: list[tuple[float, float]]) -> float:
    return 0.5 * sum(x0 * y1 - x1 * y0
                     for (x0, y0), (x1, y1) in zip(points, [*points[1:], points[0]], strict=True))
