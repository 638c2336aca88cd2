"""The study's gain sweeps as figures: each metric against the gain, paper and contact mode on
the same axes with their 95% intervals, and the scouting-against-safety trade-off of Methods 1
and 2. Drawn with matplotlib's object API (no pyplot state), from :func:`findings.gain_curves`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

MODE_STYLE = {"paper": {"color": "C0", "marker": "o", "ls": "-"},
              "contact": {"color": "C3", "marker": "s", "ls": "--"}}
PANELS = (
    ("fraction_outside_bounds", "time outside the bounds (%)", 100.0),
    ("mean_lead_distance", "lead along the path (m)", 1.0),
    ("max_path_deviation", "max path deviation (m)", 1.0),
    ("turn_speed_ratio", "leader speed at turns / on straights", 1.0),
)
GAIN_LABEL = {"controller.k_L": "$k_L$", "controller.alpha": r"$\alpha$"}


def _series(points: Sequence[Mapping[str, Any]], scale: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    def col(key: str) -> np.ndarray:
        return np.array([np.nan if p[key] is None else p[key] * scale for p in points])

    return col("mean"), col("low"), col("high")


def gain_figure(curves: Mapping[str, Any], title: str, bound: float | None = None,
                paper_limit: float | None = None, seeds: int | None = None) -> Figure:
    """Four panels against the gain; ``bound`` marks d on the deviation panel and
    ``paper_limit`` the paper's k_L = 5 on every panel."""
    gains = np.asarray(curves["gains"], dtype=float)
    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for ax, (metric, label, scale) in zip(axes, PANELS, strict=True):
        for mode, style in MODE_STYLE.items():
            mean, low, high = _series(curves[mode][metric], scale)
            if np.all(np.isnan(mean)):
                continue
            ax.plot(gains, mean, lw=1.3, ms=4, label=f"{mode} mode", **style)
            ax.fill_between(gains, low, high, color=style["color"], alpha=0.15, lw=0)
        if metric == "max_path_deviation" and bound is not None:
            ax.axhline(bound, color="0.3", ls=":", lw=1, label=f"bound d = {bound:g} m")
        if metric == "turn_speed_ratio":
            ax.axhline(1.0, color="0.6", lw=0.8)
        if paper_limit is not None:
            ax.axvline(paper_limit, color="0.6", ls="-.", lw=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    key = str(curves.get("gain_key") or "gain")
    for ax in axes[2:]:
        ax.set_xlabel(GAIN_LABEL.get(key, key))
    axes[0].legend(fontsize=7, loc="upper left")
    axes[2].legend(fontsize=7, loc="upper left")
    shown = f", mean and 95% interval over {seeds} seeds" if seeds else ""
    fig.suptitle(f"{title}{shown}", fontsize=9)
    return fig


def tradeoff_figure(method1: Mapping[str, Any], method2: Mapping[str, Any],
                    bound: float | None = None, seeds: int | None = None) -> Figure:
    """Time outside the bounds and the largest path deviation against the lead distance, one
    curve per method and mode, gains annotated: what scouting distance costs in safety."""
    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 2)
    panels = (("fraction_outside_bounds", "time outside the bounds (%)", 100.0),
              ("max_path_deviation", "max path deviation (m)", 1.0))
    methods = ((method1, "Method 1, $k_L$", "C0", "o"), (method2, r"Method 2, $\alpha$", "C2", "^"))
    for ax, (metric, label, scale) in zip(axes, panels, strict=True):
        for curves, name, color, marker in methods:
            for mode, style in MODE_STYLE.items():
                lead, _, _ = _series(curves[mode]["mean_lead_distance"], 1.0)
                mean, low, high = _series(curves[mode][metric], scale)
                ax.errorbar(lead, mean, yerr=[mean - low, high - mean], color=color,
                            ls=style["ls"], marker=marker, ms=4, lw=1.1, capsize=2,
                            mfc=color if mode == "paper" else "white",
                            label=f"{name}, {mode} mode")
                if mode == "paper":
                    for g, x, y in zip(curves["gains"], lead, mean, strict=True):
                        ax.annotate(f"{g:g}", (x, y), xytext=(3, -9), textcoords="offset points",
                                    fontsize=6, color=color)
        if metric == "max_path_deviation" and bound is not None:
            ax.axhline(bound, color="0.3", ls=":", lw=1, label=f"bound d = {bound:g} m")
        ax.set_xlabel("lead along the path (m)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[0].legend(fontsize=7, loc="upper left")
    shown = f" (mean and 95% interval over {seeds} seeds; numbers: the gain)" if seeds else ""
    fig.suptitle(f"Scouting against safety, Methods 1 and 2{shown}", fontsize=9)
    return fig
