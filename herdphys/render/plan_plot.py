"""The figure of a planned path: the map as the paper draws it, plus what the planner kept clear.

On top of :func:`herdphys.render.plots.trajectory_figure` (map, path, bounds, danger, fences,
goal) it outlines each obstacle grown by its clearance and the map shrunk by it (the edges the
path may touch), and marks the waypoints.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from herdphys.planning import obstacles as obs
from herdphys.render import style
from herdphys.render.plots import DPI, trajectory_figure
from herdphys.schema.world import World


def path_plan_figure(world: World, clearance: float | None, fence_clearance: float | None,
                title: str) -> Figure:
    """The planned ``world`` (waypoints filled in); clearances None draw no outline."""
    fig = trajectory_figure(world, None)
    ax = fig.axes[0]
    field = obs.Obstacles.from_world(world)
    outline = style.mpl(style.DANGER)
    first = True
    if clearance is not None:
        grown = field.inflated(clearance, fence_clearance if fence_clearance is not None
                               else clearance)
        inside = field.inside(clearance)
        for part in [*getattr(grown, "geoms", [grown]), *([] if inside.is_empty else [inside])]:
            for ring in [part.exterior, *part.interiors]:
                xy = np.asarray(ring.coords)
                ax.plot(xy[:, 0], xy[:, 1], ls=":", lw=0.9, color=outline, zorder=2,
                        label=f"clearance {clearance:g} m" if first else None)
                first = False
    assert world.path is not None
    pts = np.asarray(world.path.waypoints, dtype=float)
    ax.plot(pts[:, 0], pts[:, 1], ls="none", marker="o", ms=2.2,
            color=style.mpl(style.PATH), zorder=4, label="waypoints")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="best", fontsize=7, framealpha=0.85)
    return fig


def save(fig: Figure, path: Path) -> None:
    """Write the figure in the format its suffix names, whole or not at all."""
    fmt = path.suffix.lstrip(".").lower() or "png"
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")
    try:
        fig.savefig(tmp, format=fmt, dpi=DPI,
                    metadata={"Date": None} if fmt == "svg" else {"Software": None})
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
