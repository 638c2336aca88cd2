"""One frame of a run, drawn with pygame from recorded arrays and the resolved world.

What stays put (map, grid, path bounds, terrain, danger regions, fences, goal, labels) is drawn
once, at twice the size and scaled down for smooth edges. Trails are added to a copy of that
layer as rows come in, so a frame costs one blit plus the moving things: cows (pink when they
fear the robots, ``herd.robots_as``; red when inside a danger region), robots with the overall
leader in orange (unicycles as their footprint turned to their heading, with a nose line), the
herd centre, and the heads-up panel.

Cows and robots are drawn to scale but never smaller than a few pixels: on the paper's 600 m
map a 0.75 m cow would otherwise be one and a half pixels wide. The map itself is to scale
(see the scale bar).

A large herd (:data:`POINT_HERD` cows drawn or more) whose cows are narrower than a pixel at the
frame's scale is drawn as points instead: one pixel a cow, written into the frame's pixels in
one numpy assignment, rather than a disc blitted per cow. Enlarged to a few pixels, ten
thousand cows would only merge into a blot; as points the herd's density shows, and the frame
costs a fraction of the blits (docs/scale.md, "Rendering"). A smaller herd keeps its discs at
any scale, so that every cow stays visible.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from herdphys.engine.dynamics import dynamics_class
from herdphys.model.geometry import CIRCLE, Regions
from herdphys.model.terrain import Terrain
from herdphys.render import style
from herdphys.render._pygame import pygame
from herdphys.render.timeline import Frame, History
from herdphys.render.view import View, world_extent
from herdphys.schema.rows import COLUMNS, PANEL_COLUMNS, Telemetry, declared
from herdphys.schema.world import DangerSpec, RobotsAsSpec, TerrainSpec, World

SUPERSAMPLE = 2
POINT_HERD = 1000
"""The fewest cows drawn as points when a cow is narrower than a pixel (see the module's
description); fewer keep their discs."""
STRIKE_FLASH = 10.0
"""Sim seconds a struck cow stays marked (at least half a second of playback)."""
COLUMN_UNITS = {c.name: c.unit for c in COLUMNS if c.label and c.per == "step"}
FieldDirection = Callable[[float, float], tuple[float, float] | None]
"""Unit direction of Method 3's field at a point (None where it is undefined)."""


def nice_step(target: float) -> float:
    """The 1-2-5 number nearest below ``target`` (scale bars, grid lines)."""
    exp = 10.0 ** math.floor(math.log10(target))
    for k in (5.0, 2.0, 1.0):
        if k * exp <= target:
            return k * exp
    return exp


def format_time(t: float) -> str:
    """``3:28:23  (12503 s)``: clock time for reading, seconds for the record."""
    whole = int(t)
    h, rest = divmod(whole, 3600)
    m, s = divmod(rest, 60)
    clock = f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"
    secs = f"{t:.0f}" if float(t).is_integer() else f"{t:.1f}"
    return f"{clock}  ({secs} s)"


def _num(value: float, unit: str = "", digits: int = 1) -> str:
    if value is None or not math.isfinite(float(value)):
        return "–"
    return f"{float(value):.{digits}f}{unit}"


def telemetry_text(value: Telemetry, number: float) -> str:
    """A telemetry value for the panel, in its declared unit and digits (three figures for a
    value declared with neither)."""
    if value.unit or value.digits is not None:
        return _num(number, f" {value.unit}" if value.unit else "",
                    1 if value.digits is None else value.digits)
    return f"{number:.3g}" if math.isfinite(number) else "–"


def field_direction_for(world: World) -> FieldDirection | None:
    """Method 3's field direction at a point, when the world's leader navigates by a field."""
    if world.controller.field_constants() is None or world.goal is None:
        return None
    from herdphys.model.fields import Field

    field = Field.from_world(world)

    def direction(x: float, y: float) -> tuple[float, float] | None:
        fx, fy = field.force_at(x, y)
        norm = math.hypot(fx, fy)
        if not math.isfinite(norm) or norm == 0.0:
            return None
        return fx / norm, fy / norm

    return direction


NOSE_BEYOND = 0.8
"""How far a unicycle's heading line reaches past its body, in body half-lengths (radii)."""
NOSE_MIN = 5.0
"""...and at least this many line widths (px at 640 px wide: 10 px at the default 1280), so
the heading reads at a glance however small the robot is drawn."""


def _cut(text: str, font: pygame.font.Font, width: float) -> str:
    """``text``, shortened with an ellipsis until it is no wider than ``width`` px."""
    if font.size(text)[0] <= width:
        return text
    while len(text) > 1 and font.size(text + "…")[0] > width:
        text = text[:-1]
    return text.rstrip() + "…"


class Fonts:
    """The frame's typefaces at one size, with a cache of rendered strings."""

    def __init__(self, size: int) -> None:
        if not pygame.font.get_init():
            pygame.font.init()
        regular, bold = style.font_file(False), style.font_file(True)
        self.size = size
        self.regular = pygame.font.Font(regular, size)
        self.bold = pygame.font.Font(bold, size)
        self.small = pygame.font.Font(regular, max(8, round(size * 0.72)))
        self._cache: dict[tuple[str, tuple[int, int, int], bool, bool], pygame.Surface] = {}

    def text(self, text: str, color: tuple[int, int, int], bold: bool = False,
             rich: bool = False) -> pygame.Surface:
        """``text`` as a picture; with ``rich``, ``_x`` and ``_{xy}`` are subscripts
        (``k_L(s_min)``), for labels of our own, never for names from a world file."""
        key = (text, color, bold, rich)
        surf = self._cache.get(key)
        if surf is None:
            if len(self._cache) > 4096:
                self._cache.clear()
            surf = self._render(text, color, bold, rich)
            self._cache[key] = surf
        return surf

    def wrapped(self, text: str, color: tuple[int, int, int], width: float,
                bold: bool = False) -> list[pygame.Surface]:
        """:meth:`lines` of ``text`` as pictures."""
        return [self.text(line, color, bold) for line in self.lines(text, width, bold)]

    def lines(self, text: str, width: float, bold: bool = False) -> list[str]:
        """``text`` in lines no wider than ``width`` px: broken between words, never after a
        ``+`` (``fixed gain + unblock`` breaks before ``+ unblock``); a word wider than a
        line on its own is cut short with an ellipsis."""
        font = self.bold if bold else self.regular
        words: list[str] = []
        for word in text.split(" "):
            if words and (words[-1] == "+" or word == "·"):
                words[-1] += " " + word   # a layer stays with its +, a · with the word before
            else:
                words.append(word)
        lines: list[str] = []
        for word in words:
            if lines and font.size(f"{lines[-1]} {word}")[0] <= width:
                lines[-1] = f"{lines[-1]} {word}"
            else:
                lines.append(word)
        return [_cut(line, font, width) for line in lines]

    def _render(self, text: str, color: tuple[int, int, int], bold: bool, rich: bool
                ) -> pygame.Surface:
        font = self.bold if bold else self.regular
        parts: list[tuple[str, bool]] = []
        pos = 0
        for match in re.finditer(r"_\{([^}]*)\}|_([A-Za-z0-9]+)", text) if rich else ():
            parts.append((text[pos:match.start()], False))
            parts.append((match.group(1) or match.group(2), True))
            pos = match.end()
        parts.append((text[pos:], False))
        if not any(sub for _, sub in parts):
            return font.render(text, True, color)
        pieces = [(self.small if sub else font).render(s, True, color) for s, sub in parts if s]
        height = font.get_height()
        drop = round(height * 0.28)
        out = pygame.Surface((sum(p.get_width() for p in pieces), height + drop),
                             pygame.SRCALPHA)
        x = 0
        for piece, (_, sub) in zip(pieces, [p for p in parts if p[0]], strict=True):
            out.blit(piece, (x, height - piece.get_height() + drop if sub else 0))
            x += piece.get_width()
        return out


def _disc(radius: float, fill: tuple[int, int, int], edge: tuple[int, int, int] | None = None,
          edge_width: float = 0.0) -> tuple[pygame.Surface, float]:
    """A smooth disc sprite (drawn 4x larger, scaled down) and its centre offset."""
    k = 4
    half = math.ceil(radius + edge_width + 1)
    big = pygame.Surface((2 * half * k, 2 * half * k), pygame.SRCALPHA)
    c = half * k
    if edge is not None and edge_width > 0:
        pygame.draw.circle(big, edge, (c, c), round((radius + edge_width) * k))
    pygame.draw.circle(big, fill, (c, c), round(radius * k))
    return pygame.transform.smoothscale(big, (2 * half, 2 * half)), float(half)


def _thick_polyline(surface: pygame.Surface, color: tuple[int, ...], pts: np.ndarray,
                    half_width: float, closed: bool = False) -> None:
    """A polyline ``2 * half_width`` wide with round joins: the union of discs and strips."""
    pts = np.asarray(pts, dtype=float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    for a, b in itertools.pairwise(pts):
        d = b - a
        length = math.hypot(*d)
        if length == 0:
            continue
        nx, ny = -d[1] / length * half_width, d[0] / length * half_width
        pygame.draw.polygon(surface, color, [(a[0] + nx, a[1] + ny), (b[0] + nx, b[1] + ny),
                                             (b[0] - nx, b[1] - ny), (a[0] - nx, a[1] - ny)])
    for p in pts:
        pygame.draw.circle(surface, color, (p[0], p[1]), half_width)


def _dashes(pts: np.ndarray, dash: float, gap: float) -> list[np.ndarray]:
    """Dashes along a polyline (pixel units) as point runs; the pattern continues round corners.

    Dash k covers arc length [k (dash + gap), k (dash + gap) + dash].
    """
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    total = float(cum[-1])
    period = dash + gap
    out: list[np.ndarray] = []
    for k in range(math.ceil(total / period) if total > 0 else 0):
        lo, hi = k * period, min(k * period + dash, total)
        inner = (cum > lo) & (cum < hi)
        s = np.concatenate([[lo], cum[inner], [hi]])
        out.append(np.column_stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])]))
    return out


def _inside_any(regions: Regions, pts: np.ndarray) -> np.ndarray:
    """Which points lie inside any danger region (the core's rule: even-odd for polygons)."""
    inside = np.zeros(len(pts), dtype=bool)
    x, y = pts[:, 0], pts[:, 1]
    for k in range(len(regions)):
        if regions.kinds[k] == CIRCLE:
            cx, cy, r = regions.circles[k]
            inside |= (x - cx) ** 2 + (y - cy) ** 2 < r * r
            continue
        verts = regions.verts[regions.offsets[k]:regions.offsets[k + 1]]
        odd = np.zeros(len(pts), dtype=bool)
        xj, yj = verts[-1]
        with np.errstate(divide="ignore", invalid="ignore"):
            for xi, yi in verts:
                crosses = (yi > y) != (yj > y)
                odd ^= crosses & (x < (xj - xi) * (y - yi) / (yj - yi) + xi)
                xj, yj = xi, yi
        inside |= odd
    return inside


def cows_as_points_at(world: World, scale: float) -> bool:
    """Whether a frame at ``scale`` (pixels a metre) draws the world's cows as points: a large
    herd (:data:`POINT_HERD` recorded cows or more) of cows narrower than a pixel."""
    drawn = len(world.output.recorded_cows(world.herd.size))
    return drawn >= POINT_HERD and 2.0 * world.herd.radius * scale < 1.0


def _subset_note(world: World) -> str:
    """What the legend adds to "cow" when the run recorded only some of the herd."""
    subset = world.output.record_cows
    if subset == "all":
        return ""
    if subset.every is not None:
        return f" (1 in {subset.every} shown)"
    return f" (the first {subset.first} shown)"


@dataclass(frozen=True)
class _Footprint:
    """A unicycle's outline (m): a box of length by width, or a circle of radius."""

    box: bool
    length: float
    width: float
    radius: float

    @classmethod
    def of(cls, world: World) -> _Footprint | None:
        """The world's robot outline; None for robots drawn as discs (no heading)."""
        outline = dynamics_class(world.robots.dynamics).outline(world.robots)
        if outline is None:
            return None
        return cls(outline.box, outline.length, outline.width,
                   0.5 * math.hypot(outline.length, outline.width) if outline.box
                   else 0.5 * outline.length)


@dataclass(frozen=True)
class _Panel:
    """The heads-up panel's place and what it holds."""

    rect: pygame.Rect
    background: pygame.Surface
    rows: tuple[tuple[str, str], ...]
    label_x: int
    value_x: int
    top: int
    line: int
    title_widths: tuple[int, ...] = ()
    """Widths (px) of the title's lines: the name, then the method and its layers."""


class Scene:
    """Draws frames of one world at one size. :meth:`draw` returns the same surface each time
    (overwritten by the next call)."""

    def __init__(self, world: World, size: tuple[int, int], speed: float | None = None,
                 cows_as_points: bool | None = None) -> None:
        """``cows_as_points``: draw every cow as a point (True) or a disc (False); None: as the
        world's herd and the frame's scale say (:func:`cows_as_points`)."""
        self.world = world
        self.view = View.fit(world_extent(world), size)
        self.size = size
        self.speed = speed
        self.status: str | None = None
        """An extra line for the panel (the live window: paused, speed)."""
        self.field_direction = field_direction_for(world)
        self.has_contacts = world.has_contacts
        self.regions = Regions.of_danger(world.danger)
        self.terrain = Terrain.from_world(world).regions
        self.footprint = _Footprint.of(world)
        self.cows_as_points = (cows_as_points_at(world, self.view.scale)
                               if cows_as_points is None else cows_as_points)
        perception = world.herd.perception
        self.roles_shown = perception != "member"
        """Whether some cows may fear the robots: then the row's ``cow_roles`` colour them."""
        self.mixed = isinstance(perception, RobotsAsSpec) and perception.mixed is not None
        """Whether the herd mixes followers and evaders (the legend names both)."""
        w, h = size
        self.unit = max(1.0, w / 640)
        """One 'pixel' of line width at 640 px wide; lines scale with the frame."""
        self.fonts = Fonts(max(10, round(min(w, 1.5 * h) / 80)))
        self.surface = pygame.Surface(size, 0, 32)
        self._make_sprites()
        self._static = self._draw_static()
        self._panel: _Panel | None = None  # laid out at the first frame, from its row's keys
        self._scale_bar: pygame.Surface | None = None
        self._scale_bar_pos = (0, 0)
        self._canvas = self._static.copy()
        self._drawn = 0
        self._trail_width = max(1, round(self.unit * 1.2))

    # -- what never moves -------------------------------------------------------------------

    def _make_sprites(self) -> None:
        s = self.view.scale
        min_r = max(2.0, self.size[0] / 480)
        world = self.world
        cow_r = max(world.herd.radius * s, min_r)
        self._cow = _disc(cow_r, style.COW)
        self._cow_danger = _disc(cow_r, style.COW_IN_DANGER)
        self._cow_evader = _disc(cow_r, style.COW_EVADER)
        self._cow_struck = _disc(cow_r * 1.6, style.COW_STRUCK, (255, 255, 255),
                                 max(0.8, 0.4 * self.unit))
        robot_r = max(world.robots.radius * s, min_r * 1.25)
        self._robot_r = robot_r
        self._robot = _disc(robot_r, style.ROBOT, (255, 255, 255), max(0.8, 0.35 * self.unit))
        self._leader = _disc(robot_r * 1.45, style.LEADER, (60, 40, 20),
                             max(1.0, 0.5 * self.unit))

    def _draw_static(self) -> pygame.Surface:
        ss = SUPERSAMPLE
        view = self.view.scaled(ss)
        world = self.world
        u = self.unit * ss
        big = pygame.Surface((view.width, view.height), 0, 32)
        big.fill(style.BACKDROP)
        x0, y1 = view.point(0.0, world.map.height)
        x1, y0 = view.point(world.map.width, 0.0)
        map_rect = pygame.Rect(round(x0), round(y1), round(x1 - x0), round(y0 - y1))
        big.fill(style.MAP_FILL, map_rect)
        step = nice_step(max(world.map.width, world.map.height) / 8)
        for gx in np.arange(step, world.map.width, step):
            px = view.point(gx, 0.0)[0]
            pygame.draw.line(big, style.GRID, (px, map_rect.top), (px, map_rect.bottom),
                             max(1, round(u * 0.5)))
        for gy in np.arange(step, world.map.height, step):
            py = view.point(0.0, gy)[1]
            pygame.draw.line(big, style.GRID, (map_rect.left, py), (map_rect.right, py),
                             max(1, round(u * 0.5)))
        pygame.draw.rect(big, style.MAP_EDGE, map_rect, max(1, round(u * 0.6)))

        if world.path is not None:
            pts = view.px(np.asarray(world.path.waypoints))
            r = world.path.bound * view.scale
            _thick_polyline(big, style.BOUND_EDGE, pts, r + 0.8 * u)
            _thick_polyline(big, style.BOUND_FILL, pts, r)

        if world.terrain:
            _draw_regions(big, view, world.terrain, style.TERRAIN, style.TERRAIN_FILL_ALPHA,
                          max(1, round(0.8 * u)))
        if world.danger:
            _draw_regions(big, view, world.danger, style.DANGER, style.DANGER_FILL_ALPHA,
                          max(1, round(1.0 * u)))

        if world.path is not None:
            pts = view.px(np.asarray(world.path.waypoints))
            width = max(1, round(0.9 * u))
            for run in _dashes(pts, 7 * u, 5 * u):
                pygame.draw.lines(big, style.PATH, False, run.tolist(), width)

        for f in world.all_fences:
            half = max(0.9 * u, f.thickness * view.scale / 2)
            _thick_polyline(big, style.FENCE, view.px(np.asarray(f.points)), half)

        if world.goal is not None:
            layer = pygame.Surface(big.get_size(), pygame.SRCALPHA)
            if world.goal.polygon is not None:
                pen = view.px(np.asarray(world.goal.polygon)).tolist()
                pygame.draw.polygon(layer, (*style.GOAL, 45), pen)
                pygame.draw.polygon(layer, style.GOAL, pen, max(1, round(1.2 * u)))
            else:
                c = view.point(*world.goal.center)
                r = (world.goal.radius or 0.0) * view.scale
                pygame.draw.circle(layer, (*style.GOAL, 45), c, r)
                pygame.draw.circle(layer, style.GOAL, c, r, max(1, round(1.2 * u)))
            big.blit(layer, (0, 0))

        static = pygame.transform.smoothscale(big, self.size)
        self._busy = self._busy_mask(static)
        self._draw_labels(static)
        return static

    def _busy_mask(self, static: pygame.Surface) -> np.ndarray:
        """Pixels showing something (not plain field or grid): where panels should not go."""
        rgb = pygame.surfarray.array3d(static).astype(np.int16)
        busy = np.ones(rgb.shape[:2], dtype=bool)
        for plain in (style.MAP_FILL, style.GRID, style.BACKDROP):
            busy &= np.abs(rgb - np.array(plain)).sum(axis=2) > 12
        return busy

    def _start_point(self) -> tuple[float, float] | None:
        world = self.world
        if world.path is not None:
            return world.path.waypoints[0]
        if world.herd.start is not None:
            return world.herd.start.center
        return None

    def _draw_labels(self, static: pygame.Surface) -> None:
        view, world, fonts = self.view, self.world, self.fonts
        for k, d in enumerate(world.danger):
            cx, cy = self.regions.centers[k]
            label = fonts.text(d.name, style.DANGER, bold=True)
            px, py = view.point(cx, cy)
            static.blit(label, label.get_rect(center=(round(px), round(py))))
        for k, t in enumerate(world.terrain):
            cx, cy = self.terrain.centers[k]
            label = fonts.text(f"{t.name} ×{t.speed_factor:g}", style.TERRAIN, bold=True)
            px, py = view.point(cx, cy)
            static.blit(label, label.get_rect(center=(round(px), round(py))))
        start = self._start_point()
        marks = [("A", start, 0.0)] if start is not None else []
        if world.goal is not None:
            marks.append(("B", world.goal.center, (world.goal.radius or 0.0) * view.scale))
        for text, point, radius in marks:
            label = fonts.text(text, style.TEXT, bold=True)
            px, py = view.point(*point)
            off = max(0.9 * label.get_height(), radius * 0.71 + 0.6 * label.get_height())
            static.blit(label, label.get_rect(center=(round(px - off), round(py + off))))

    def _corner_rects(self, w: int, h: int) -> dict[str, pygame.Rect]:
        pad = max(4, round(self.view.ox + 4 * self.unit)), max(4, round(self.view.oy
                                                                        + 4 * self.unit))
        W, H = self.size
        return {
            "top-left": pygame.Rect(pad[0], pad[1], w, h),
            "top-right": pygame.Rect(W - pad[0] - w, pad[1], w, h),
            "bottom-left": pygame.Rect(pad[0], H - pad[1] - h, w, h),
            "bottom-right": pygame.Rect(W - pad[0] - w, H - pad[1] - h, w, h),
        }

    def _quietest(self, rects: dict[str, pygame.Rect], avoid: Sequence[str] = ()) -> str:
        def score(rect: pygame.Rect) -> int:
            r = rect.clip(pygame.Rect((0, 0), self.size))
            return int(self._busy[r.left:r.right, r.top:r.bottom].sum())

        names = [n for n in rects if n not in avoid]
        return min(names, key=lambda n: score(rects[n]))

    def _panel_rows(self, telemetry: Iterable[str]) -> tuple[tuple[str, str], ...]:
        """(what, label) of each panel row, given the run's telemetry (as declared: its
        labels; a plain name is shown as it is)."""
        world = self.world
        values = declared(telemetry)
        rows = [("time", "time")]
        shown = {t.stands_for for t in values}
        if values and "k_L" not in shown and getattr(world.controller, "k_L", None) is not None:
            rows.append(("k_L", "k_L"))   # the method's constant gain, when no value shows it
        rows += [(t, t.panel_label) for t in values]
        for column in PANEL_COLUMNS:
            if self._shows(column.needs):
                rows.append((column.name, column.label))
        return tuple(rows)

    def _shows(self, needs: str) -> bool:
        """Whether a column that ``needs`` something means anything in this world."""
        world = self.world
        return {
            "": True,
            "path": world.path is not None,
            "leader": world.path is not None and world.robots.size > 0,
            "formation": world.robots.formation == "rigid" and world.robots.size > 1,
            "danger": bool(world.danger),
            "contact": self.has_contacts,
        }[needs]

    def _make_panel(self, telemetry: Iterable[str]) -> _Panel:
        fonts, world, u = self.fonts, self.world, self.unit
        rows = self._panel_rows(telemetry)
        label_w = max(fonts.text(label, style.TEXT, rich=True).get_width() for _, label in rows)
        value_w = max(fonts.text(t, style.TEXT).get_width() for t in (
            "10:00:00  (36000 s)", "123.4 m  (d 48 m)", "30 cows  (D1 12, D2 12)"))
        line = round(fonts.regular.get_linesize() * 1.08)
        gap = round(0.8 * fonts.size)
        padx, pady = round(0.7 * fonts.size), round(0.5 * fonts.size)
        legend = self._legend_items()
        legend_w = sum(item.get_width() for item, _ in legend) + 0.6 * fonts.size * len(legend)
        width = round(padx * 2 + max(label_w + gap + value_w, legend_w))
        # The name and the method with its layers wrap to the panel's width, not widen it.
        title = [*fonts.wrapped(world.name, style.TEXT, width - 2 * padx, bold=True),
                 *fonts.wrapped(world.controller.title, style.TEXT_DIM, width - 2 * padx)]
        title_h = line * len(title)
        height = pady * 2 + title_h + line * (len(rows) + 3)  # + footer, status, legend
        rects = self._corner_rects(width, height)
        rect = rects[self._quietest(rects)]

        bg = pygame.Surface(rect.size, pygame.SRCALPHA)
        bg.fill((*style.PANEL, style.PANEL_ALPHA))
        pygame.draw.rect(bg, (*style.MAP_EDGE, 255), bg.get_rect(), max(1, round(0.5 * u)))
        for i, text in enumerate(title):
            bg.blit(text, (padx, pady + i * line))
        top = pady + title_h
        for i, (_, label) in enumerate(rows):
            bg.blit(fonts.text(label, style.TEXT_DIM, rich=True), (padx, top + i * line))
        y = top + line * (len(rows) + 2) + line // 2
        x = float(padx)
        for item, mid in legend:
            bg.blit(item, (round(x), round(y - mid)))
            x += item.get_width() + 0.6 * fonts.size
        return _Panel(rect, bg, rows, padx, padx + label_w + gap, top, line,
                      tuple(t.get_width() for t in title))

    def _legend_items(self) -> list[tuple[pygame.Surface, float]]:
        """Symbol-and-name pictures for the legend line, each with its vertical middle."""
        fonts, world = self.fonts, self.world
        note = _subset_note(world)
        entries: list[tuple[pygame.Surface | None, float, str]]
        if self.mixed:
            entries = [(*self._cow, "follower" + note), (*self._cow_evader, "evader")]
        elif self.roles_shown:
            entries = [(*self._cow_evader, "cow, fears robots" + note)]
        else:
            entries = [(*self._cow, "cow" + note)]
        if world.robots.size:
            entries.append((*self._leader, "leader"))
            if world.robots.size > 1:
                entries.append((*self._robot, "robot"))
        entries.append((None, max(3.0, 3.6 * self.unit) + 1, "herd centre"))
        items = []
        for sprite, half, name in entries:
            label = fonts.text(name, style.TEXT_DIM)
            gap = round(0.3 * fonts.size)
            w = round(2 * half) + gap + label.get_width()
            h = max(round(2 * half), label.get_height())
            item = pygame.Surface((w, h), pygame.SRCALPHA)
            if sprite is None:
                self._draw_center_mark(item, (half, h / 2), 1.0)
            else:
                item.blit(sprite, (0, round(h / 2 - half)))
            item.blit(label, (round(2 * half) + gap, round((h - label.get_height()) / 2)))
            items.append((item, h / 2))
        return items

    def _make_scale_bar(self, panel: _Panel) -> tuple[pygame.Surface, tuple[int, int]]:
        fonts, u, view = self.fonts, self.unit, self.view
        length_m = nice_step(0.18 * (view.x1 - view.x0))
        length = length_m * view.scale
        label = fonts.text(f"{length_m:g} m", style.TEXT)
        bar_h = max(4, round(2.6 * u))
        pad = round(0.4 * fonts.size)
        w = round(length) + 2 * pad
        h = label.get_height() + bar_h + 3 * pad
        surf = pygame.Surface((w, h), pygame.SRCALPHA)
        surf.fill((*style.PANEL, 170))
        surf.blit(label, label.get_rect(midtop=(w // 2, pad)))
        y = pad * 2 + label.get_height()
        half = round(length / 2)
        pygame.draw.rect(surf, style.TEXT, (pad, y, round(length), bar_h))
        pygame.draw.rect(surf, (255, 255, 255), (pad + half, y + 1, round(length) - half - 1,
                                                 bar_h - 2))
        for tick in (0, half, round(length) - 1):
            pygame.draw.line(surf, style.TEXT, (pad + tick, y - pad // 2), (pad + tick, y))
        rects = self._corner_rects(w, h)
        corners = [c for c in rects if c.startswith("bottom")]
        avoid = [c for c in rects if c not in corners]
        panel_corner = [c for c, r in rects.items() if r.colliderect(panel.rect)]
        where = self._quietest(rects, avoid=avoid + [c for c in panel_corner
                                                     if c in corners][:1])
        return surf, rects[where].topleft

    # -- what moves ------------------------------------------------------------------------

    def _extend_trails(self, history: History, upto: int) -> None:
        """Add the trail segments up to row ``upto - 1`` to the canvas (once each)."""
        if upto < self._drawn:  # a new run in the same scene: start over
            self._canvas = self._static.copy()
            self._drawn = 0
        if upto - self._drawn < 1:
            return
        lo = max(0, self._drawn - 1)
        width = self._trail_width
        if self.world.robots.size:
            self._polyline(self._canvas, style.LEADER_TRAIL,
                           self.view.px(history.leaders[lo:upto]), width)
        self._polyline(self._canvas, style.HERD_CENTER,
                       self.view.px(history.centers[lo:upto]), width)
        self._drawn = upto

    @staticmethod
    def _polyline(surface: pygame.Surface, color: tuple[int, int, int], pts: np.ndarray,
                  width: int) -> None:
        if len(pts) >= 2:
            pygame.draw.lines(surface, color, False, pts.tolist(), width)

    def _draw_center_mark(self, surface: pygame.Surface, p: tuple[float, float],
                          scale: float) -> None:
        r = max(3.0, 3.6 * self.unit) * scale
        w = max(1, round(1.0 * self.unit * scale))
        x, y = p
        for color, extra in (((255, 255, 255), w + 1), (style.HERD_CENTER, 0)):
            pygame.draw.line(surface, color, (x - r, y), (x + r, y), w + extra)
            pygame.draw.line(surface, color, (x, y - r), (x, y + r), w + extra)

    def draw(self, frame: Frame) -> pygame.Surface:
        """The picture of ``frame``: valid until the next call."""
        view = self.view
        self._extend_trails(frame.history, frame.trail)
        surf = self.surface
        surf.blit(self._canvas, (0, 0))
        if frame.trail > 0:
            width = self._trail_width
            if len(frame.robots):
                a = view.px(frame.history.leaders[frame.trail - 1])
                pygame.draw.line(surf, style.LEADER_TRAIL, a, view.px(frame.robots[0]), width)
            a = view.px(frame.history.centers[frame.trail - 1])
            pygame.draw.line(surf, style.HERD_CENTER, a, view.px(frame.herd_center), width)

        cows = view.px(frame.cows)
        self._draw_strikes(surf, frame, cows)
        danger = _inside_any(self.regions, frame.cows) if len(self.regions) else None
        evader = self._evaders(frame)
        if self.cows_as_points:
            self._draw_cow_points(surf, cows, danger, evader)
        else:
            sprite, half = self._cow
            corners = np.rint(cows - half).astype(int).tolist()
            if (danger is None or not danger.any()) and evader is None:
                surf.fblits([(sprite, c) for c in corners])
            else:
                # 0 a follower, 1 an evader, 2 in danger (whatever its role).
                kind = np.zeros(len(corners), np.intp) if evader is None else evader.astype(
                    np.intp)
                if danger is not None:
                    kind[danger] = 2
                sprites = (sprite, self._cow_evader[0], self._cow_danger[0])
                surf.fblits([(sprites[k], c)
                             for c, k in zip(corners, kind.tolist(), strict=True)])
        if len(frame.robots):
            robots = view.px(frame.robots)
            headings = frame.headings
            if self.footprint is not None and headings is not None \
                    and np.isfinite(headings).all():
                self._draw_unicycles(surf, robots, headings)
            else:
                sprite, half = self._robot
                surf.fblits([(sprite, c)
                             for c in np.rint(robots[1:] - half).astype(int).tolist()])
                sprite, half = self._leader
                surf.blit(sprite, np.rint(robots[0] - half).astype(int).tolist())
        center = view.point(*frame.herd_center)
        self._draw_field_arrow(surf, frame.herd_center, center)
        self._draw_center_mark(surf, center, 1.0)
        self._draw_panel(surf, frame)
        assert self._scale_bar is not None
        surf.blit(self._scale_bar, self._scale_bar_pos)
        return surf

    def _evaders(self, frame: Frame) -> np.ndarray | None:
        """Which drawn cows fear the robots (the frame's row's ``cow_roles``); None: none."""
        if not self.roles_shown:
            return None
        roles = np.asarray(frame.row.cow_roles)
        if roles.shape != (len(frame.cows),) or not roles.any():
            return None
        return roles.astype(bool)

    def _draw_cow_points(self, surf: pygame.Surface, cows: np.ndarray,
                         danger: np.ndarray | None, evader: np.ndarray | None = None) -> None:
        """Each cow as the one pixel its centre falls in (pink if it fears the robots, red
        inside a danger region), in one assignment to the frame's pixels; cows off the frame
        are left out."""
        w, h = self.size
        ix = np.floor(cows[:, 0]).astype(np.intp)
        iy = np.floor(cows[:, 1]).astype(np.intp)
        on = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        cow = surf.map_rgb(style.COW)
        color: np.ndarray | int = cow
        if evader is not None:
            color = np.where(evader[on], surf.map_rgb(style.COW_EVADER), cow)
        if danger is not None:
            color = np.where(danger[on], surf.map_rgb(style.COW_IN_DANGER), color)
        pixels = pygame.surfarray.pixels2d(surf)
        try:
            pixels[ix[on], iy[on]] = color
        finally:
            del pixels   # unlocks the surface

    def _draw_unicycles(self, surf: pygame.Surface, robots: np.ndarray,
                        headings: np.ndarray) -> None:
        """Each robot's footprint turned to its heading, with a nose line along it; to scale,
        but never smaller than the holonomic robots' discs (the leader larger, in orange)."""
        footprint = self.footprint
        assert footprint is not None
        s, u = self.view.scale, self.unit
        edge = max(1, round(0.6 * u))
        for i in range(len(robots) - 1, -1, -1):      # the leader last, on top
            x, y = float(robots[i, 0]), float(robots[i, 1])
            least = self._robot_r * (1.45 if i == 0 else 1.0)
            color = style.LEADER if i == 0 else style.ROBOT
            ex, ey = math.cos(float(headings[i])), -math.sin(float(headings[i]))  # y is down
            nx, ny = -ey, ex
            if footprint.box:
                half_l, half_w = footprint.length / 2 * s, footprint.width / 2 * s
                grow = max(1.0, least / half_l)
                half_l, half_w = half_l * grow, half_w * grow
                corners = [(x + a * half_l * ex + b * half_w * nx,
                            y + a * half_l * ey + b * half_w * ny)
                           for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1))]
                pygame.draw.polygon(surf, color, corners)
                pygame.draw.polygon(surf, (255, 255, 255), corners, edge)
                reach = half_l
            else:
                reach = max(footprint.radius * s, least)
                pygame.draw.circle(surf, color, (x, y), reach)
                pygame.draw.circle(surf, (255, 255, 255), (x, y), reach, edge)
            nose = reach + max(NOSE_BEYOND * reach, NOSE_MIN * u)
            tip = (x + nose * ex, y + nose * ey)
            pygame.draw.line(surf, style.ROBOT_NOSE, (x, y), tip, max(1, round(u)))

    def _draw_strikes(self, surf: pygame.Surface, frame: Frame, cows: np.ndarray) -> None:
        """A ring under each cow a robot struck in the last moments (``STRIKE_FLASH``)."""
        struck = frame.row.last_strike
        if not len(struck) or not np.isfinite(struck).any():
            return
        window = max(STRIKE_FLASH, 0.5 * (self.speed or 0.0))
        with np.errstate(invalid="ignore"):
            recent = (frame.t - struck >= 0.0) & (frame.t - struck < window)
        if not recent.any():
            return
        sprite, half = self._cow_struck
        surf.fblits([(sprite, c) for c in np.rint(cows[recent] - half).astype(int).tolist()])

    def _draw_field_arrow(self, surf: pygame.Surface, at: np.ndarray,
                          p: tuple[float, float]) -> None:
        if self.field_direction is None:
            return
        d = self.field_direction(float(at[0]), float(at[1]))
        if d is None:
            return
        length = 14 * self.unit
        ux, uy = d[0], -d[1]
        tip = (p[0] + ux * length, p[1] + uy * length)
        w = max(1, round(0.9 * self.unit))
        pygame.draw.line(surf, style.FIELD_ARROW, p, tip, w)
        head = 4 * self.unit
        left = (tip[0] - head * (ux - 0.5 * uy), tip[1] - head * (uy + 0.5 * ux))
        right = (tip[0] - head * (ux + 0.5 * uy), tip[1] - head * (uy - 0.5 * ux))
        pygame.draw.polygon(surf, style.FIELD_ARROW, [tip, left, right])

    def _panel_values(self, panel: _Panel, frame: Frame) -> list[tuple[str, bool]]:
        """(value, alarm) for each panel row."""
        row, world = frame.row, self.world
        out: list[tuple[str, bool]] = []
        for what, _ in panel.rows:
            if isinstance(what, Telemetry):   # the method's and layers' values, as declared
                out.append((telemetry_text(what, float(row.telemetry[what])), False))
            elif what == "time":
                out.append((format_time(frame.t), False))
            elif what == "k_L":
                out.append((_num(world.controller.k_L, digits=2), False))  # type: ignore[attr-defined]
            elif what == "path_deviation":
                dev = float(row.path_deviation)
                assert world.path is not None
                out.append((f"{_num(dev, ' m')}  (d {world.path.bound:g} m)",
                            math.isfinite(dev) and dev > world.path.bound))
            elif what == "danger_counts":
                counts = [int(c) for c in np.asarray(row.danger_counts).reshape(-1)]
                total = sum(counts)
                text = f"{total} cow" + ("" if total == 1 else "s")
                named = [f"{n.name} {c}" for n, c in zip(world.danger, counts, strict=True)
                         if c][:3]
                if named:
                    text += "  (" + ", ".join(named) + ")"
                out.append((text, total > 0))
            elif what in ("contacts", "robot_cow_strikes"):
                count = int(getattr(row, what))
                out.append((f"{count}", what == "robot_cow_strikes" and count > 0))
            elif what in COLUMN_UNITS:
                out.append((_num(float(getattr(row, what)), COLUMN_UNITS[what]), False))
            else:
                raise AssertionError(f"no panel row '{what}'")
        return out

    def _draw_panel(self, surf: pygame.Surface, frame: Frame) -> None:
        if self._panel is None:
            self._panel = self._make_panel(frame.row.telemetry.keys())
            self._scale_bar, self._scale_bar_pos = self._make_scale_bar(self._panel)
        panel, fonts = self._panel, self.fonts
        x, y = panel.rect.topleft
        surf.blit(panel.background, (x, y))
        for i, (value, alarm) in enumerate(self._panel_values(panel, frame)):
            ty = y + panel.top + i * panel.line
            surf.blit(fonts.text(value, style.DANGER if alarm else style.TEXT, bold=alarm),
                      (x + panel.value_x, ty))
        world = self.world
        footer = f"{world.mode} mode · seed {world.seed}"
        if self.speed is not None:
            footer += f" · {self.speed:g}× speed"
        ty = y + panel.top + len(panel.rows) * panel.line
        surf.blit(fonts.text(footer, style.TEXT_DIM), (x + panel.label_x, ty))
        if self.status:
            surf.blit(fonts.text(self.status, style.TEXT, bold=True),
                      (x + panel.label_x, ty + panel.line))


def _draw_regions(big: pygame.Surface, view: View, regions: Iterable[DangerSpec | TerrainSpec],
                  colour: tuple[int, int, int], alpha: int, edge_w: int) -> None:
    """Circles and polygons (danger regions, terrain) filled see-through, edged solid."""
    layer = pygame.Surface(big.get_size(), pygame.SRCALPHA)
    fill = (*colour, alpha)
    for region in regions:
        if region.circle is not None:
            c = view.point(*region.circle.center)
            r = region.circle.radius * view.scale
            pygame.draw.circle(layer, fill, c, r)
            pygame.draw.circle(layer, colour, c, r, edge_w)
        else:
            poly = [tuple(p) for p in view.px(np.asarray(region.polygon))]
            pygame.draw.polygon(layer, fill, poly)
            pygame.draw.polygon(layer, colour, poly, edge_w)
    big.blit(layer, (0, 0))
