"""A comparison's figures: per metric, each variant's paired difference from the baseline with
its 95% interval, a row per world (and the pooled row). Drawn with matplotlib's object API on
the Agg canvas (no pyplot state, no display), so they draw the same on a server; matplotlib is
imported when a figure is drawn, never by importing this module.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from herdphys.engine.reporter import describe
from herdphys.experiments.compare.paired import Paired
from herdphys.experiments.compare.variants import ALL

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from herdphys.experiments.compare.plan import ComparePlan

MARKERS = "osD^vP*Xh<>"


def figure_name(metric: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", metric) + ".png"


def metric_figure(plan: ComparePlan, metric: str, table: Sequence[Paired]) -> Figure:
    """One metric: a row per world, each variant a marker at its mean difference with a
    horizontal bar for its interval, and a line at 0 (no difference)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # only where figures are drawn
    from matplotlib.figure import Figure
    worlds = [w.name for w in plan.worlds] + ([ALL] if len(plan.worlds) > 1 else [])
    variants = [v for v in plan.variants if v != plan.baseline]
    by = {(p.world, p.variant): p for p in table if p.metric == metric}
    height = 1.2 + 0.32 * len(worlds) * max(1, len(variants)) ** 0.5
    fig = Figure(figsize=(7.0, height), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    step = 0.7 / max(1, len(variants))
    for j, variant in enumerate(variants):
        ys, xs, lows, highs = [], [], [], []
        for i, world in enumerate(worlds):
            p = by.get((world, variant))
            if p is None or p.diff_mean is None:
                continue
            y = len(worlds) - 1 - i + (len(variants) - 1) / 2 * step - j * step
            ys.append(y)
            xs.append(p.diff_mean)
            lows.append(p.diff_mean - p.ci_low if p.ci_low is not None else 0.0)
            highs.append(p.ci_high - p.diff_mean if p.ci_high is not None else 0.0)
        ax.errorbar(xs, ys, xerr=[lows, highs], fmt=MARKERS[j % len(MARKERS)], ms=5,
                    capsize=3, lw=1.2, color=f"C{j % 10}", label=variant)
    ax.axvline(0.0, color="0.3", lw=0.9)
    if len(worlds) > 1:
        ax.axhline(0.5, color="0.8", lw=0.8, ls="--")
    ax.set_yticks(range(len(worlds)), list(reversed(worlds)), fontsize=8)
    ax.set_ylim(-0.6, len(worlds) - 0.4)
    said = describe(metric)   # the reporter's label and unit, a plugin's too
    name = metric if said is None else f"{said.label} ({said.unit})" if said.unit else said.label
    ax.set_xlabel(f"{name}: variant - {plan.baseline}, paired by seed (95% interval)",
                  fontsize=9)
    ax.tick_params(axis="x", labelsize=8)
    ax.grid(axis="x", alpha=0.3)
    if variants:
        ax.legend(fontsize=8, loc="best")
    return fig


def write_figures(folder: Path, plan: ComparePlan, table: Sequence[Paired]) -> list[Path]:
    """A PNG per metric into ``folder``; returns the files."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for metric in plan.metrics:
        path = folder / figure_name(metric)
        metric_figure(plan, metric, table).savefig(path, dpi=110)
        out.append(path)
    return out
