"""What a robot observes: a documented vector of named blocks, built by one compiled call.

Every block is relative to the observing robot (the leader in the Gymnasium environment, each
robot in the PettingZoo one), in the map's axes, lengths divided by ``length_scale`` and
velocities by ``max_speed`` (see :class:`~herdphys.envs.options.EnvOptions`):

==================  ======  ==================================================================
block               size    what
==================  ======  ==================================================================
``herd_center``     2       herd centre minus the robot
``herd_spread``     1       root-mean-square distance of the cows from the herd centre
``herd_velocity``   2       the cows' mean velocity
``velocity``        2       the robot's own velocity
``robots``          2(n-1)  every other robot minus this one, in robot order (n > 1)
``goal``            2       goal centre minus the robot (worlds with a goal)
``path_point``      2       the path point nearest the herd centre, minus the robot (a path)
``path_tangent``    2       the path's unit tangent there (not scaled)
``path_ahead``      2       the path point ``lookahead`` metres further on, minus the robot
``path_deviation``  1       herd centre's distance from the path divided by the bound ``d``
``path_progress``   1       arc length of the herd centre's nearest path point / path length
``danger``          3       centre of the region nearest the herd centre minus the robot, and
                            the herd centre's distance from that region (``danger`` option)
``fence``           3       nearest fence point minus the robot, and the gap between the
                            robot's surface and the fence's (``fence`` option)
``time``            1       simulation time / the world's duration
==================  ======  ==================================================================

The builder is numpy only (no gymnasium), so that :mod:`herdphys.envs.policy_controller` gives
a learned policy the same observation in a plain ``herdphys`` run. Values are clipped to finite
bounds that no physical state exceeds (the simulation faults a body more than
``FAR_OUTSIDE`` map sizes away), so the spaces are honest Boxes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from herdphys.engine.metrics import FAR_OUTSIDE, MAX_COW_SPEED
from herdphys.envs.options import EnvOptions
from herdphys.model.geometry import point_at, project, region_distance, tangent_at
from herdphys.model.kernels import njit
from herdphys.model.state import SimState
from herdphys.schema.world import World

# Slots of the builder's params.
Q_LENGTH, Q_SPEED, Q_LOOKAHEAD, Q_BOUND, Q_PATH_LENGTH, Q_DURATION = 0, 1, 2, 3, 4, 5
Q_GOAL, Q_PATH, Q_DANGER, Q_FENCE, Q_GOAL_X, Q_GOAL_Y, Q_LIMIT = 6, 7, 8, 9, 10, 11, 12
Q_SPREAD = 13
N_Q = 14


@njit(cache=True)
def build_observations(positions: np.ndarray, velocities: np.ndarray, m: int,
                       observers: np.ndarray, t: float, path_points: np.ndarray,
                       path_cum: np.ndarray, kinds: np.ndarray, circles: np.ndarray,
                       verts: np.ndarray, offsets: np.ndarray, fence_points: np.ndarray,
                       fence_gaps: np.ndarray, params: np.ndarray, out: np.ndarray) -> float:
    """Each observer robot's observation into a row of ``out`` (see the module's table), in one
    compiled call. Returns the herd's progress coordinate: the arc length of the herd centre's
    nearest path point, or minus its distance from the goal without a path (0 without either).
    """
    n = positions.shape[0] - m
    scale = 1.0 / params[Q_LENGTH]
    vscale = 1.0 / params[Q_SPEED]
    spread_scale = 1.0 / params[Q_SPREAD]
    limit = params[Q_LIMIT]
    cx = 0.0
    cy = 0.0
    vx = 0.0
    vy = 0.0
    for i in range(m):
        cx += positions[i, 0]
        cy += positions[i, 1]
        vx += velocities[i, 0]
        vy += velocities[i, 1]
    cx /= m
    cy /= m
    vx /= m
    vy /= m
    spread = 0.0
    for i in range(m):
        dx = positions[i, 0] - cx
        dy = positions[i, 1] - cy
        spread += dx * dx + dy * dy
    spread = math.sqrt(spread / m)

    has_path = params[Q_PATH] > 0.0
    progress = 0.0
    dev = 0.0
    s_herd = 0.0
    px = 0.0
    py = 0.0
    tx = 0.0
    ty = 0.0
    ax = 0.0
    ay = 0.0
    if has_path:
        dev, s_herd = project(path_points, path_cum, cx, cy)
        px, py = point_at(path_points, path_cum, s_herd)
        tx, ty = tangent_at(path_points, path_cum, s_herd)
        ax, ay = point_at(path_points, path_cum, s_herd + params[Q_LOOKAHEAD])
        progress = s_herd
    elif params[Q_GOAL] > 0.0:
        progress = -math.hypot(cx - params[Q_GOAL_X], cy - params[Q_GOAL_Y])
    has_danger = params[Q_DANGER] > 0.0 and kinds.shape[0] > 0
    dk = 0
    dgap = 0.0
    if has_danger:
        dgap = np.inf
        for k in range(kinds.shape[0]):
            gap = region_distance(kinds, circles, verts, offsets, k, cx, cy)
            if gap < dgap:
                dgap = gap
                dk = k

    for row in range(observers.shape[0]):
        r = observers[row]
        ox = positions[m + r, 0]
        oy = positions[m + r, 1]
        j = 0
        out[row, j] = (cx - ox) * scale
        out[row, j + 1] = (cy - oy) * scale
        out[row, j + 2] = spread * spread_scale
        out[row, j + 3] = vx * vscale
        out[row, j + 4] = vy * vscale
        out[row, j + 5] = velocities[m + r, 0] * vscale
        out[row, j + 6] = velocities[m + r, 1] * vscale
        j += 7
        for other in range(n):
            if other == r:
                continue
            out[row, j] = (positions[m + other, 0] - ox) * scale
            out[row, j + 1] = (positions[m + other, 1] - oy) * scale
            j += 2
        if params[Q_GOAL] > 0.0:
            out[row, j] = (params[Q_GOAL_X] - ox) * scale
            out[row, j + 1] = (params[Q_GOAL_Y] - oy) * scale
            j += 2
        if has_path:
            out[row, j] = (px - ox) * scale
            out[row, j + 1] = (py - oy) * scale
            out[row, j + 2] = tx
            out[row, j + 3] = ty
            out[row, j + 4] = (ax - ox) * scale
            out[row, j + 5] = (ay - oy) * scale
            out[row, j + 6] = dev / params[Q_BOUND]
            out[row, j + 7] = s_herd / params[Q_PATH_LENGTH]
            j += 8
        if params[Q_DANGER] > 0.0:
            if has_danger:
                out[row, j] = (circles[dk, 0] - ox) * scale
                out[row, j + 1] = (circles[dk, 1] - oy) * scale
                out[row, j + 2] = dgap * scale
            else:
                out[row, j] = 0.0
                out[row, j + 1] = 0.0
                out[row, j + 2] = limit
            j += 3
        if params[Q_FENCE] > 0.0:
            gap = fence_gaps[r]
            if math.isfinite(gap):
                out[row, j] = (fence_points[r, 0] - ox) * scale
                out[row, j + 1] = (fence_points[r, 1] - oy) * scale
                out[row, j + 2] = gap * scale
            else:
                out[row, j] = 0.0
                out[row, j + 1] = 0.0
                out[row, j + 2] = limit
            j += 3
        out[row, j] = t / params[Q_DURATION]
        for k in range(out.shape[1]):
            value = out[row, k]
            if not (value <= limit):      # also NaN (a faulted state)
                out[row, k] = limit
            elif value < -limit:
                out[row, k] = -limit
    return progress


@dataclass(frozen=True)
class Block:
    name: str
    size: int
    low: float
    high: float


def herd_radius(world: World) -> float:
    """The herd's natural size (m): its start disc's radius, or the farthest given cow from
    their centre (at least a cow's diameter)."""
    herd = world.herd
    if herd.start is not None:
        radius = float(herd.start.radius)
    else:
        points = np.asarray(herd.positions, dtype=np.float64).reshape(-1, 2)
        radius = float(np.hypot(*(points - points.mean(axis=0)).T).max())
    return max(radius, 2.0 * float(herd.radius))


class ObservationBuilder:
    """The observation of a world under some options: its layout and the compiled builder.

    Built once per world; :meth:`build` fills ``out`` (observers, size) from a simulation's
    state and returns the herd's progress coordinate (see :func:`build_observations`).
    """

    def __init__(self, world: World, options: EnvOptions) -> None:
        n = world.robots.size
        if n < 1:
            raise ValueError("an environment needs at least one robot (robots.count >= 1)")
        has_path = world.path is not None
        has_goal = world.goal is not None
        danger = bool(world.danger) if options.danger is None else options.danger
        fence = bool(world.all_fences) if options.fence is None else options.fence
        side = max(world.map.width, world.map.height)
        diagonal = math.hypot(world.map.width, world.map.height)
        normalized = options.observation_scale == "normalized"
        length = options.length_scale or (diagonal if normalized else side / 4.0)
        speed = options.max_speed or world.robots.drive.max_speed
        self.length_scale = float(length)
        self.max_speed = float(speed)
        self.normalized = normalized
        if normalized:
            limit = 1.0
            """Every value is clipped to [-1, 1] (those that cannot be negative to [0, 1])."""
            spread = 2.0 * herd_radius(world)
            bound_scale = 2.0
        else:
            far = (2.0 * FAR_OUTSIDE + 1.0) * side / length
            """No relative position of bodies the simulation lets live exceeds this."""
            fast = max(MAX_COW_SPEED, 10.0 * world.robots.drive.max_speed,
                       diagonal / world.time.dt) / speed
            limit = float(max(far, fast, 1.0))
            spread = length
            bound_scale = 1.0
        self.limit = limit
        self.spread_scale = float(spread)
        """Metres the herd's spread is divided by."""
        blocks = [Block("herd_center", 2, -limit, limit), Block("herd_spread", 1, 0.0, limit),
                  Block("herd_velocity", 2, -limit, limit), Block("velocity", 2, -limit, limit)]
        if n > 1:
            blocks.append(Block("robots", 2 * (n - 1), -limit, limit))
        if has_goal:
            blocks.append(Block("goal", 2, -limit, limit))
        if has_path:
            blocks += [Block("path_point", 2, -limit, limit), Block("path_tangent", 2, -1, 1),
                       Block("path_ahead", 2, -limit, limit),
                       Block("path_deviation", 1, 0.0, limit),
                       Block("path_progress", 1, 0.0, 1.0)]
        if danger:
            blocks.append(Block("danger", 3, -limit, limit))
        if fence:
            blocks.append(Block("fence", 3, -limit, limit))
        blocks.append(Block("time", 1, 0.0, 1.0))
        self.blocks = tuple(blocks)
        self.size = sum(b.size for b in blocks)
        self.slices: dict[str, slice] = {}
        start = 0
        for b in blocks:
            self.slices[b.name] = slice(start, start + b.size)
            start += b.size
        self.low = np.concatenate([np.full(b.size, b.low) for b in blocks]).astype(np.float32)
        self.high = np.concatenate([np.full(b.size, b.high) for b in blocks]).astype(np.float32)

        params = np.zeros(N_Q)
        params[Q_LENGTH] = length
        params[Q_SPEED] = speed
        params[Q_LIMIT] = limit
        params[Q_SPREAD] = spread
        params[Q_DURATION] = world.time.duration
        if world.path is not None:
            params[Q_PATH] = 1.0
            params[Q_BOUND] = bound_scale * world.path.bound
            params[Q_LOOKAHEAD] = (options.lookahead if options.lookahead is not None
                                   else world.path.bound)
        if world.goal is not None:
            params[Q_GOAL] = 1.0
            params[Q_GOAL_X], params[Q_GOAL_Y] = world.goal.center
        params[Q_DANGER] = 1.0 if danger else 0.0
        params[Q_FENCE] = 1.0 if fence else 0.0
        self.params = params
        self.has_path = has_path
        self._path_points = np.zeros((0, 2))
        self._path_cum = np.zeros(0)

    def bind(self, state: SimState) -> None:
        """Use a simulation's geometry (its path length sets the progress scale)."""
        geometry = state.geometry
        path = geometry.path
        if path is not None:
            self._path_points, self._path_cum = path.points, path.cum
            self.params[Q_PATH_LENGTH] = max(path.length, 1e-9)
        regions = geometry.regions
        self._regions = (regions.kinds, regions.circles, regions.verts, regions.offsets)

    def build(self, state: SimState, observers: np.ndarray, out: np.ndarray) -> float:
        kinds, circles, verts, offsets = self._regions
        fences = state.robot_fence
        return float(build_observations(
            state.positions, state.velocities, state.m, observers, state.t, self._path_points,
            self._path_cum, kinds, circles, verts, offsets, fences.points, fences.gaps,
            self.params, out))

    def as_dict(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """The named blocks of one observation (copies)."""
        return {name: vector[where].copy() for name, where in self.slices.items()}
