"""Where the world lands on the screen: one uniform scale, y pointing up, a small pixel margin.

The drawn rectangle is the world's map together with anything placed outside it (path, bounds,
danger regions, fences, goal, start), so nothing the world defines falls off the frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from herdphys.render.options import DEFAULT_BOX, round16
from herdphys.schema.world import World


def world_extent(world: World) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) in metres: the map and every static thing the world places."""
    boxes: list[tuple[float, float, float, float]] = [(0.0, 0.0, world.map.width,
                                                        world.map.height)]

    def disc(cx: float, cy: float, r: float) -> None:
        boxes.append((cx - r, cy - r, cx + r, cy + r))

    def points(pts: list[tuple[float, float]] | np.ndarray, grow: float = 0.0) -> None:
        a = np.asarray(pts, dtype=float).reshape(-1, 2)
        if len(a):
            lo, hi = a.min(axis=0) - grow, a.max(axis=0) + grow
            boxes.append((float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])))

    if world.path is not None:
        points(world.path.waypoints, world.path.bound)
    for d in world.danger:
        if d.circle is not None:
            disc(*d.circle.center, d.circle.radius)
        else:
            points(d.polygon or [])
    for f in world.all_fences:
        points(f.points)
    if world.goal is not None:
        if world.goal.polygon is not None:
            points(world.goal.polygon)
        else:
            disc(*world.goal.center, world.goal.radius or 0.0)
    for spec in (world.herd, world.robots):
        if spec.positions is not None:
            points(spec.positions)
        elif spec.start is not None:
            disc(*spec.start.center, spec.start.radius)
    a = np.array(boxes)
    return (float(a[:, 0].min()), float(a[:, 1].min()), float(a[:, 2].max()),
            float(a[:, 3].max()))


def margin_for(width: int) -> int:
    """Pixel margin around the world: 16 px at 1280 wide."""
    return max(6, round(width / 80))


def frame_size(extent: tuple[float, float, float, float],
               request: tuple[int, int | None] | None) -> tuple[int, int]:
    """The frame size for a request (see :class:`~herdphys.render.options.RenderOptions`)."""
    x0, y0, x1, y1 = extent
    ew, eh = x1 - x0, y1 - y0
    if request is not None and request[1] is not None:
        return round16(request[0]), round16(request[1])
    if request is not None:
        width = round16(request[0])
    else:
        box_w, box_h = DEFAULT_BOX
        pad = 2 * margin_for(box_w)
        width = box_w if ew * (box_h - pad) >= eh * (box_w - pad) else \
            round16((box_h - pad) * ew / eh + pad)
    pad = 2 * margin_for(width)
    return width, round16((width - pad) * eh / ew + pad)


@dataclass(frozen=True)
class View:
    """Maps world metres to frame pixels (``px = ox + (x - x0) s``, ``py = oy + (y1 - y) s``)."""

    width: int
    height: int
    x0: float
    y0: float
    x1: float
    y1: float
    scale: float
    ox: float
    oy: float

    @classmethod
    def fit(cls, extent: tuple[float, float, float, float], size: tuple[int, int]) -> View:
        x0, y0, x1, y1 = extent
        width, height = size
        pad = margin_for(width)
        scale = min((width - 2 * pad) / (x1 - x0), (height - 2 * pad) / (y1 - y0))
        ox = (width - (x1 - x0) * scale) / 2
        oy = (height - (y1 - y0) * scale) / 2
        return cls(width, height, x0, y0, x1, y1, scale, ox, oy)

    def px(self, xy: np.ndarray) -> np.ndarray:
        """World points (..., 2) to pixel coordinates (float)."""
        xy = np.asarray(xy, dtype=float)
        out = np.empty_like(xy)
        out[..., 0] = self.ox + (xy[..., 0] - self.x0) * self.scale
        out[..., 1] = self.oy + (self.y1 - xy[..., 1]) * self.scale
        return out

    def point(self, x: float, y: float) -> tuple[float, float]:
        return (self.ox + (x - self.x0) * self.scale, self.oy + (self.y1 - y) * self.scale)

    def scaled(self, factor: int) -> View:
        """The same view on a frame ``factor`` times larger (for supersampled drawing)."""
        return View(self.width * factor, self.height * factor, self.x0, self.y0, self.x1,
                    self.y1, self.scale * factor, self.ox * factor, self.oy * factor)
