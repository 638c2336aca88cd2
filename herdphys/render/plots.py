"""The figures a paper about a run needs, with matplotlib's Agg backend (no display), as PNG/SVG.

* ``trajectory``: the map, terrain, danger regions, the path and its bounds, the herd centre's
  and the leader's paths (the style of the paper's Figs. 4, 10 and 13);
* ``timeseries``: the path deviation against the bound, the lead distance, the controller's
  gain (and ``s_min`` for Method 2, the separation for Method 3), cows inside danger regions,
  and contacts in contact mode;
* ``pair_force``: the herd model's pair force against separation (Fig. 1);
* ``field``: the total potential field and its negative gradient (Fig. 12), for a world with a
  goal, from :mod:`herdphys.model.fields` (the world's own constants for Method 3, the defaults
  otherwise).

Only the object-oriented API is used (``Figure``, never ``pyplot``), so nothing global changes.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib import patches
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from herdphys.model.herd import equilibrium_distance, pair_force_magnitude
from herdphys.render import style
from herdphys.render.view import world_extent
from herdphys.schema.rows import COW_IDS_KEY, Telemetry, telemetry_names
from herdphys.schema.world import DangerSpec, GoalSpec, TerrainSpec, World

if TYPE_CHECKING:
    from herdphys.model.fields import Field

FORMATS = ("png", "svg")
DPI = 150
FIGURES = ("trajectory", "timeseries", "pair_force", "field")


@dataclass(frozen=True)
class Written:
    """One figure's outcome: the files written, or why it was skipped."""

    name: str
    paths: tuple[Path, ...] = ()
    skipped: str | None = None


def _save(fig: Figure, out_dir: Path, name: str, formats: Sequence[str]) -> tuple[Path, ...]:
    """Each format to a temporary name, then renamed: a figure file is always whole."""
    paths = []
    for fmt in formats:
        final = out_dir / f"{name}.{fmt}"
        tmp = out_dir / f".{name}.partial.{fmt}"
        metadata = {"Date": None} if fmt == "svg" else {"Software": None}
        try:
            fig.savefig(tmp, format=fmt, dpi=DPI, metadata=metadata)
            os.replace(tmp, final)
        finally:
            tmp.unlink(missing_ok=True)
        paths.append(final)
    return tuple(paths)


def save_figure(fig: Figure, out_dir: Path, name: str,
                formats: Sequence[str] = FORMATS) -> tuple[Path, ...]:
    """``fig`` as ``out_dir/<name>.<format>``, whole files only: for reports that name figures."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return _save(fig, out_dir, name, formats)


def _figure(width: float, height: float) -> Figure:
    return Figure(figsize=(width, height), layout="constrained")


# -- the map --------------------------------------------------------------------------------

def _path_distance(points: np.ndarray, xx: np.ndarray, yy: np.ndarray) -> np.ndarray:
    """Distance from every grid point to the polyline (the core's bounds: a tube of radius d)."""
    best = np.full(xx.shape, np.inf)
    for a, b in itertools.pairwise(points):
        d = b - a
        u = np.clip(((xx - a[0]) * d[0] + (yy - a[1]) * d[1]) / float(d @ d), 0.0, 1.0)
        best = np.minimum(best, np.hypot(xx - (a[0] + u * d[0]), yy - (a[1] + u * d[1])))
    return best


def draw_map(ax: Axes, world: World, labels: bool = True) -> None:
    """The world as in the paper's figures: map, path with bounds, terrain, danger, fences, A
    and B."""
    x0, y0, x1, y1 = world_extent(world)
    ax.add_patch(patches.Rectangle((0, 0), world.map.width, world.map.height,
                                   facecolor=style.mpl(style.MAP_FILL),
                                   edgecolor=style.mpl(style.MAP_EDGE), lw=0.8, zorder=0))
    if world.path is not None:
        pts = np.asarray(world.path.waypoints, dtype=float)
        n = 600
        xs = np.linspace(x0, x1, n)
        ys = np.linspace(y0, y1, max(2, round(n * (y1 - y0) / (x1 - x0))))
        xx, yy = np.meshgrid(xs, ys)
        dist = _path_distance(pts, xx, yy)
        bound = world.path.bound
        ax.contourf(xx, yy, dist, levels=[-1.0, bound], colors=[style.mpl(style.BOUND_FILL)],
                    zorder=1)
        ax.contour(xx, yy, dist, levels=[bound], colors=[style.mpl(style.BOUND_EDGE)],
                   linewidths=0.9, zorder=2)
        ax.plot(pts[:, 0], pts[:, 1], ls=(0, (5, 3)), color=style.mpl(style.PATH), lw=1.0,
                zorder=3, label="path $r(x)$")
        ax.plot([], [], color=style.mpl(style.BOUND_EDGE), lw=0.9,
                label=f"bounds $b_\\pm$ ($d$ = {bound:g} m)")
    for t in world.terrain:
        ground = dict(facecolor=style.mpl(style.TERRAIN, 0.28), edgecolor=style.mpl(style.TERRAIN),
                      lw=0.9, hatch="..", zorder=2)
        patch, middle = _region_patch(t, ground)
        ax.add_patch(patch)
        if labels:
            ax.annotate(f"{t.name} ×{t.speed_factor:g}", middle, ha="center", va="center",
                        color=style.mpl(style.TERRAIN), fontweight="bold", fontsize=8,
                        zorder=6, bbox={"boxstyle": "round,pad=0.15", "fc": "white",
                                        "ec": "none", "alpha": 0.7})
    for d in world.danger:
        kw = dict(facecolor=style.mpl(style.DANGER, 0.25), edgecolor=style.mpl(style.DANGER),
                  lw=1.0, hatch="///", zorder=2)
        shape, centre = _region_patch(d, kw)
        ax.add_patch(shape)
        if labels:
            ax.annotate(d.name, centre, ha="center", va="center", color=style.mpl(style.DANGER),
                        fontweight="bold", fontsize=9, zorder=6,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                              "alpha": 0.75})
    for f in world.all_fences:
        pts = np.asarray(f.points, dtype=float)
        ax.plot(pts[:, 0], pts[:, 1], color=style.mpl(style.FENCE), lw=2.0, zorder=4,
                solid_capstyle="round")
    if world.goal is not None:
        ax.add_patch(_goal_patch(world.goal, facecolor=style.mpl(style.GOAL, 0.18),
                                 edgecolor=style.mpl(style.GOAL), lw=1.2, zorder=3))
    if labels:
        start = world.path.waypoints[0] if world.path is not None else (
            world.herd.start.center if world.herd.start is not None else None)
        for text, point in (("A", start), ("B", world.goal.center if world.goal else None)):
            if point is not None:
                ax.annotate(text, point, xytext=(-9, -9), textcoords="offset points",
                            ha="center", va="center", fontweight="bold", fontsize=10, zorder=6)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _describe(world: World) -> str:
    spec = world.controller
    bits = [spec.title]
    for key, symbol in (("k_L", "$k_L$"), ("alpha", r"$\alpha$")):
        value = getattr(spec, key, None)
        if value is not None:
            bits.append(f"{symbol} = {value:g}")
    bits.append(f"{world.mode} mode, seed {world.seed}")
    return ", ".join(bits)


def _draw_run(ax: Axes, traj: Mapping[str, np.ndarray], cows: bool = True,
              color: tuple[float, ...] | None = None, label: str | None = None) -> None:
    """A run's herd centre (green unless ``color``) and leader paths, and its cows."""
    if not len(traj["t"]):
        return
    center = traj["herd_center"]
    robots = traj["robots"]
    if robots.shape[1]:
        ax.plot(robots[:, 0, 0], robots[:, 0, 1], color=color or style.mpl(style.LEADER),
                lw=1.1 if color is None else 0.7, ls="-" if color is None else (0, (4, 2)),
                zorder=5, label=None if label else "leader $p_L$")
    ax.plot(center[:, 0], center[:, 1], color=color or style.mpl(style.HERD_CENTER), lw=1.6,
            zorder=5, label=label or "herd centre $p_f$")
    if cows:
        c = traj["cows"]
        some = f" ({len(traj[COW_IDS_KEY])} recorded)" if COW_IDS_KEY in traj else ""
        ax.scatter(c[0, :, 0], c[0, :, 1], s=3, color=style.mpl(style.TEXT_DIM), zorder=5,
                   label=f"cows at start{some}")
        ax.scatter(c[-1, :, 0], c[-1, :, 1], s=3, color=style.mpl(style.COW), zorder=5,
                   label=f"cows at t = {float(traj['t'][-1]):.0f} s{some}")


def _title(world: World, metrics: Mapping[str, object] | None) -> str:
    title = f"{world.name}: {_describe(world)}"
    if metrics:
        reached = metrics.get("time_to_goal")
        title += (f"\ngoal reached at t = {reached:.0f} s" if isinstance(reached, float | int)
                  else f"\nended: {metrics.get('end_reason')}")
    return title


def _map_figure(world: World, panels: int = 1) -> tuple[Figure, list[Axes]]:
    x0, y0, x1, y1 = world_extent(world)
    width = 7.5
    panel_h = max(2.5, (width - 0.8) * (y1 - y0) / (x1 - x0) + 0.6)
    fig = _figure(width, panel_h * panels + 0.3)
    axes = fig.subplots(panels, 1, squeeze=False)[:, 0]
    return fig, list(axes)


def trajectory_figure(world: World, traj: Mapping[str, np.ndarray] | None,
                      metrics: Mapping[str, object] | None = None) -> Figure:
    fig, (ax,) = _map_figure(world)
    draw_map(ax, world)
    if traj is not None:
        _draw_run(ax, traj)
    ax.set_title(_title(world, metrics), fontsize=9)
    ax.legend(loc="best", fontsize=7, framealpha=0.85)
    return fig


@dataclass(frozen=True)
class Run:
    """A run folder's world, trajectory and metrics, for the comparison figures."""

    name: str
    world: World
    traj: Mapping[str, np.ndarray]
    metrics: Mapping[str, object] | None = None


def comparison_figure(runs: Sequence[Run]) -> Figure:
    """One map per run, stacked, as the paper sets low and high gains (Figs. 4 and 10)."""
    fig, axes = _map_figure(runs[0].world, len(runs))
    for ax, run in zip(axes, runs, strict=True):
        draw_map(ax, run.world)
        _draw_run(ax, run.traj, cows=False)
        ax.set_title(_title(run.world, run.metrics), fontsize=8)
    axes[0].legend(loc="best", fontsize=7, framealpha=0.85)
    return fig


def same_map(a: World, b: World) -> bool:
    """Whether two worlds draw the same map (so their paths can share one)."""
    keys = ("map", "path", "danger", "fences", "goal")
    return all(getattr(a, k) == getattr(b, k) for k in keys)


def overlay_figure(runs: Sequence[Run]) -> Figure:
    """Every run's herd centre on one map, as the paper shows two starts (Fig. 13)."""
    fig, (ax,) = _map_figure(runs[0].world)
    draw_map(ax, runs[0].world)
    palette = [(0.17, 0.63, 0.17), (0.12, 0.47, 0.71), (0.58, 0.40, 0.74), (0.84, 0.15, 0.16),
               (0.55, 0.34, 0.29), (0.89, 0.47, 0.76), (0.50, 0.50, 0.50), (0.74, 0.74, 0.13)]
    for k, run in enumerate(runs):
        color = palette[k % len(palette)]
        _draw_run(ax, run.traj, cows=False, color=color,
                  label=f"{run.name}: {_describe(run.world)}")
    ax.set_title("Herd centre paths (solid) and leader paths (dashed)", fontsize=9)
    ax.legend(loc="best", fontsize=6, framealpha=0.85)
    return fig


def plot_comparison(runs: Sequence[Run], out_dir: Path,
                    formats: Sequence[str] = FORMATS) -> list[Written]:
    out_dir.mkdir(parents=True, exist_ok=True)
    results = [Written("comparison", _save(comparison_figure(runs), out_dir, "comparison",
                                           formats))]
    if all(same_map(runs[0].world, r.world) for r in runs[1:]):
        results.append(Written("overlay", _save(overlay_figure(runs), out_dir, "overlay",
                                                formats)))
    else:
        results.append(Written("overlay", skipped="the runs are on different maps"))
    return results


# -- over time ------------------------------------------------------------------------------

def timeseries_figure(world: World, traj: Mapping[str, np.ndarray]) -> Figure:
    t = traj["t"]
    panels: list[tuple[str, Callable[[Axes], None]]] = []

    if world.path is not None:
        bound = world.path.bound

        def deviation(ax: Axes) -> None:
            dev = traj["path_deviation"]
            ax.plot(t, dev, color=style.mpl(style.HERD_CENTER), lw=1.0)
            ax.axhline(bound, color=style.mpl(style.DANGER), ls="--", lw=0.9,
                       label=f"bound d = {bound:g} m")
            ax.fill_between(t, bound, dev, where=dev > bound, color=style.mpl(style.DANGER, 0.2))
            ax.legend(loc="upper right", fontsize=7)

        panels.append(("deviation (m)", deviation))
        if world.robots.size:
            def lead(ax: Axes) -> None:
                ax.plot(t, traj["lead_distance"], color=style.mpl(style.LEADER), lw=1.0)
                ax.axhline(0, color="0.6", lw=0.6)

            panels.append(("lead distance (m)", lead))
    for key in telemetry_names(traj):   # as the controller declared them (their units)
        if key in traj:
            def series(ax: Axes, key: Telemetry = key) -> None:
                ax.plot(t, traj[key], color=style.mpl(style.ROBOT), lw=1.0)
                if key.bound and world.path is not None:
                    ax.axhline(world.path.bound, color="0.6", ls=":", lw=0.8)

            panels.append((key.axis_label, series))
    names = [str(n) for n in traj.get("danger_names", np.array([]))]
    if names:
        def danger(ax: Axes) -> None:
            counts = traj["danger_counts"]
            for k, name in enumerate(names):
                ax.step(t, counts[:, k], where="post", lw=1.0, label=name)
            top = int(counts.max()) if counts.size else 0
            ax.set_ylim(-0.05 * max(1, top), max(1, top) * 1.25)
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            ax.legend(loc="upper right", fontsize=7, ncols=min(4, len(names)))

        panels.append(("cows in danger", danger))
    if world.has_contacts:
        def contacts(ax: Axes) -> None:
            ax.plot(t, traj["contacts"], color="0.3", lw=0.8)

        panels.append(("contacts", contacts))
    if not panels:
        def centre(ax: Axes) -> None:
            c = traj["herd_center"]
            ax.plot(t, np.hypot(*(c - c[0]).T), color=style.mpl(style.HERD_CENTER), lw=1.0)

        panels.append(("herd centre travel (m)", centre))

    fig = _figure(7.5, 1.45 * len(panels) + 0.8)
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, draw) in zip(axes, panels, strict=True):
        draw(ax)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"{world.name}: {_describe(world)}", fontsize=9)
    return fig


# -- the model ------------------------------------------------------------------------------

def pair_force_figure(world: World) -> Figure:
    model = world.herd.model
    r = np.linspace(0.5, 40.0, 800)
    f = pair_force_magnitude(r, model.theta1, model.theta2)
    eq = equilibrium_distance(model.theta1, model.theta2)
    fig = _figure(6.0, 3.6)
    ax = fig.add_subplot()
    ax.plot(r, f, color=style.mpl(style.ROBOT), lw=1.5,
            label=f"$\\theta_1 - \\theta_2 / r$   ($\\theta_1$ = {model.theta1:g}, "
                  f"$\\theta_2$ = {model.theta2:g})")
    ax.axhline(0, color="0.4", lw=0.7)
    ax.axvline(eq, color=style.mpl(style.DANGER), ls="--", lw=0.9,
               label=f"equilibrium $r = \\theta_2/\\theta_1$ = {eq:.2f} m")
    ax.fill_between(r, f, 0, where=f < 0, color=style.mpl(style.DANGER, 0.12))
    ax.fill_between(r, f, 0, where=f > 0, color=style.mpl(style.HERD_CENTER, 0.12))
    lo = max(float(f.min()), -4 * model.theta1) if model.theta1 > 0 else float(f.min())
    ax.set_ylim(lo, model.theta1 * 1.4 if model.theta1 > 0 else 0.01)
    ax.text(0.98, 0.08, "attraction above 0, repulsion below", transform=ax.transAxes,
            ha="right", fontsize=8, color="0.35")
    ax.set_xlabel("separation $\\|p_j - p_i\\|$ (m)")
    ax.set_ylabel("force magnitude $f_{ij}$")
    ax.set_title("Pair force between two agents (Fig. 1)", fontsize=9)
    ax.legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 0.14))
    ax.grid(alpha=0.3)
    return fig


def field_figure(world: World) -> Figure:
    """Fig. 12: the total potential (dark is low) and the direction of its negative gradient."""
    from herdphys.model.fields import Field, grid

    field = Field.from_world(world)
    x0, y0, x1, y1 = world_extent(world)
    nx = 240
    ny = max(2, round(nx * (y1 - y0) / (x1 - x0)))
    g = grid(field, (x0, x1, y0, y1), nx=nx, ny=ny)
    u = np.where(np.isfinite(g.potential), g.potential, np.nan)
    finite = u[np.isfinite(u)]
    lo = float(np.nanmin(finite))
    shifted = u - lo + 1e-9 * max(1.0, float(np.nanmax(finite) - lo))
    vmax = float(np.nanpercentile(shifted, 99.0))
    width = 7.0
    panel_h = (width - 1.7) * (y1 - y0) / (x1 - x0)
    fig = _figure(width, 2 * panel_h + 1.3)
    top, bottom = fig.subplots(2, 1, sharex=True)
    mesh = top.imshow(np.clip(shifted, None, vmax), origin="lower", extent=(x0, x1, y0, y1),
                      interpolation="bilinear", cmap="viridis",
                      norm=LogNorm(vmin=max(float(np.nanmin(shifted)), vmax * 1e-4),
                                   vmax=vmax))
    fig.colorbar(mesh, ax=top, label="$U_{tot} - \\min U_{tot}$ (log)", shrink=0.85)
    step = max(1, nx // 40)
    xs, ys = g.x[::step], g.y[::step]
    d = g.direction[::step, ::step]
    mag = np.linalg.norm(g.force[::step, ::step], axis=-1)
    arrows = bottom.quiver(xs, ys, d[..., 0], d[..., 1], np.log10(np.maximum(mag, 1e-12)),
                           cmap="viridis", angles="xy", pivot="mid", scale=45, width=0.0025)
    fig.colorbar(arrows, ax=bottom, label="$\\log_{10} |F_{tot}|$", shrink=0.85)
    for ax in (top, bottom):
        _field_outline(ax, world, field)
    top.set_xlabel("")
    own = world.controller.field_constants() is not None
    consts = (f"$k_{{goal}}$ = {field.k_goal:g}, $k_{{obst}}$ = "
              f"{', '.join(f'{k:g}' for k in field.k_obst)}"
              f"; {field.attraction} goal, repulsion {field.repulsion}")
    top.set_title(f"Total potential field $U_{{tot}}$ (Fig. 12, top): dark is low\n{consts}"
                  + ("" if own else " (defaults: the world's controller is not Method 3)"),
                  fontsize=8)
    bottom.set_title("Its negative gradient $F_{tot} = -\\nabla U_{tot}$ (Fig. 12, bottom): "
                     "direction",
                     fontsize=8)
    return fig


def _field_outline(ax: Axes, world: World, field: Field) -> None:
    x0, y0, x1, y1 = world_extent(world)
    for k, d in enumerate(world.danger):
        if d.circle is not None:
            ax.add_patch(patches.Circle(d.circle.center, d.circle.radius, fill=False,
                                        edgecolor=style.mpl(style.DANGER), lw=1.0))
        else:
            ax.add_patch(patches.Polygon(np.asarray(d.polygon), closed=True, fill=False,
                                         edgecolor=style.mpl(style.DANGER), lw=1.0))
        ax.add_patch(patches.Circle(tuple(field.centers[k]), float(field.influence[k]),
                                    fill=False, edgecolor=style.mpl(style.DANGER), lw=0.6,
                                    ls=":"))
    if world.goal is not None:
        ax.add_patch(_goal_patch(world.goal, fill=False, edgecolor="white", lw=1.2))
        ax.annotate("B", world.goal.center, ha="center", va="center", color="white",
                    fontweight="bold", fontsize=9)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_ylabel("y (m)")
    ax.set_xlabel("x (m)")


# -- all of them ----------------------------------------------------------------------------

def plot_all(world: World, traj: Mapping[str, np.ndarray] | None, out_dir: Path,
             formats: Sequence[str] = FORMATS,
             metrics: Mapping[str, object] | None = None) -> list[Written]:
    """Every figure that applies; the others are reported as skipped, with the reason."""
    out_dir.mkdir(parents=True, exist_ok=True)
    results = []

    def make(name: str, build: Callable[[], Figure]) -> None:
        results.append(Written(name, _save(build(), out_dir, name, formats)))

    make("trajectory", lambda: trajectory_figure(world, traj, metrics))
    if traj is not None and len(traj["t"]):
        make("timeseries", lambda: timeseries_figure(world, traj))
    else:
        results.append(Written("timeseries", skipped="no run: a world file has no time series"))
    make("pair_force", lambda: pair_force_figure(world))
    if world.goal is None:
        results.append(Written("field", skipped="the world has no goal, so no potential field"))
    else:
        make("field", lambda: field_figure(world))
    return results


def _region_patch(region: DangerSpec | TerrainSpec, style_kw: dict[str, Any]
                  ) -> tuple[patches.Patch, tuple[float, float]]:
    """A danger region's or terrain's circle or polygon as a patch, and where its label goes."""
    if region.circle is not None:
        x, y = region.circle.center
        return patches.Circle(region.circle.center, region.circle.radius, **style_kw), (x, y)
    outline = np.asarray(region.polygon, dtype=float)
    x, y = outline.mean(axis=0)
    return patches.Polygon(outline, closed=True, **style_kw), (x, y)


def _goal_patch(goal: GoalSpec, **kw: Any) -> patches.Patch:
    """The goal's shape: its disc, or its pen's polygon."""
    if goal.polygon is not None:
        return patches.Polygon(np.asarray(goal.polygon), closed=True, **kw)
    assert goal.radius is not None
    return patches.Circle(goal.center, goal.radius, **kw)
