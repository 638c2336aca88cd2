"""The calibration's figures (the paper's Figs. 5, 6 and 7) as PNG files, drawn with matplotlib.

matplotlib is imported here only, with the Agg backend, so the simulation never needs it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from herdphys.experiments.paper.calibration import Calibration
from herdphys.io.record import atomic_write_bytes
from herdphys.model.prediction import PAPER_INTERCEPT, PAPER_SLOPE


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> None:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    atomic_write_bytes(path, buf.getvalue())


def fig5_n(calibration: Calibration) -> int:
    """The n Fig. 5 shows: 5 leaders as in the paper, else the middle of those calibrated."""
    leaders = calibration.leaders
    return 5 if 5 in leaders else sorted(leaders)[len(leaders) // 2]


def fig5(calibration: Calibration, path: Path) -> None:
    """Separation over time of every run with the Fig. 5 number of leaders."""
    plt = _pyplot()
    n = fig5_n(calibration)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for c in calibration.curves:
        if c.n == n:
            ax.plot(c.t, c.separation, lw=1.2,
                    label=f"seed {c.seed_index}: {c.speed * 1000:.1f} mm/s")
    ax.axhline(calibration.stop_distance, color="0.5", ls=":", lw=1)
    ax.set(xlabel="time (s)", ylabel="separation herd centre - leaders (m)",
           title=f"{n} stationary leaders, {calibration.cows} cows ({calibration.mode} mode)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def mean_curve(calibration: Calibration, n: int, samples: int = 400
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean separation over the runs with n leaders: (t, mean, runs still going).

    Each run is interpolated onto a common time grid; a run that has reached the stop distance
    counts at its last separation from then on (the herd has arrived), so the mean ends at the
    stop distance instead of jumping as runs drop out.
    """
    runs = [c for c in calibration.curves if c.n == n]
    t = np.linspace(0.0, max(float(c.t[-1]) for c in runs), samples)
    values = np.array([np.interp(t, c.t, c.separation) for c in runs])
    count = np.sum([t <= c.t[-1] for c in runs], axis=0)
    return t, values.mean(axis=0), count


def fig6(calibration: Calibration, path: Path) -> None:
    """Mean separation over time for each number of leaders (thin once some runs have ended)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cmap = plt.get_cmap("viridis")
    count = len(calibration.leaders)
    runs = len(calibration.seeds)
    for i, n in enumerate(calibration.leaders):
        t, mean, going = mean_curve(calibration, n)
        color = cmap(i / max(count - 1, 1))
        full = going == runs
        ax.plot(t[full], mean[full], color=color, lw=1.6, label=f"n = {n}")
        rest = np.flatnonzero(~full)
        if len(rest):
            tail = slice(max(rest[0] - 1, 0), None)
            ax.plot(t[tail], mean[tail], color=color, lw=1.0, ls="--")
    ax.axhline(calibration.stop_distance, color="0.5", ls=":", lw=1)
    ax.set(xlabel="time (s)", ylabel="mean separation (m)",
           title=f"Mean over {runs} runs per n ({calibration.mode} mode); dashed: "
                 "some have arrived")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def fig7(calibration: Calibration, path: Path) -> None:
    """Approach speed against n: per-n mean and spread, the fit, and the paper's line."""
    plt = _pyplot()
    slope, intercept, r2 = calibration.fit()
    rows = calibration.per_n()
    n = np.array([r["n"] for r in rows], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in rows:
        ax.plot([r["n"]] * len(r["speeds"]), r["speeds"], ".", color="0.6", ms=4)
    ax.errorbar(n, [r["speed"] for r in rows], yerr=[r["speed_std"] for r in rows], fmt="o",
                color="C0", capsize=3, label="mean ± sd over seeds")
    xs = np.linspace(0, n.max() + 0.5, 50)
    ax.plot(xs, slope * xs + intercept, color="C0",
            label=f"fit: v_n = {slope:.4f} n {intercept:+.4f} (r² = {r2:.3f})")
    ax.plot(xs, PAPER_SLOPE * xs + PAPER_INTERCEPT, color="C3", ls="--",
            label=f"paper: v_n = {PAPER_SLOPE} n {PAPER_INTERCEPT:+}")
    ax.set(xlabel="number of leaders n", ylabel="herd approach speed v_n (m/s)",
           title=f"Approach speed vs leaders, {calibration.cows} cows ({calibration.mode} mode)",
           xlim=(0, n.max() + 0.5))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def write_figures(calibration: Calibration, folder: Path) -> list[Path]:
    """fig5_separation.png, fig6_mean_separation.png, fig7_speed_vs_leaders.png in folder."""
    paths = [folder / "fig5_separation.png", folder / "fig6_mean_separation.png",
             folder / "fig7_speed_vs_leaders.png"]
    fig5(calibration, paths[0])
    fig6(calibration, paths[1])
    fig7(calibration, paths[2])
    return paths
