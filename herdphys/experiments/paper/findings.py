"""Each figure's claim in the paper, the number measured here, and whether the two agree.

Every function returns a plain dict (JSON-ready: it goes into ``report.json`` as it is) with the
paper's ``claim`` and its ``section``, the measured numbers, a one-line ``measured`` text and a
``verdict`` (``agrees`` or ``differs``) with a ``note`` saying how. The rules behind each
verdict are in the function's docstring, so a reader can check them against the numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from herdphys.experiments.paper.calibration import Calibration, fit_line
from herdphys.experiments.paper.study import Study
from herdphys.model.goal import Goal
from herdphys.model.prediction import PAPER_INTERCEPT, PAPER_SLOPE
from herdphys.schema.world import World

PAPER_ZERO = 3.25
"""Fig. 1's zero crossing, theta2 / theta1 = 0.0732 / 0.0225, as the paper's values give it."""
PAPER_KL_LIMIT = 5.0
"""Fig. 4's caption: k_L <= 5 keeps the herd within the bounds, k_L > 5 lets it stray."""
SLOPE_TOLERANCE = 0.10
"""How far one calibration's slope may be from 0.0102 and still agree: the scatter of the
default protocol over base seeds is about +-10% (docs/methods.md)."""


def stat(row: Mapping[str, Any], metric: str, scale: float = 1.0) -> dict[str, Any]:
    """One metric of a summary row: mean, 95% interval and n (values times ``scale``)."""
    def get(name: str) -> float | None:
        value = row.get(f"{metric}.{name}")
        return None if value is None else float(value) * scale

    n = row.get(f"{metric}.n")
    return {"mean": get("mean"), "low": get("ci95_low"), "high": get("ci95_high"),
            "n": int(n) if n is not None else 0}


def _verdict(ok: bool, agrees: str, differs: str) -> dict[str, str]:
    return {"verdict": "agrees", "note": agrees} if ok else {"verdict": "differs",
                                                              "note": differs}


# -- Fig. 1 ---------------------------------------------------------------------------------

def pair_force_zero(theta1: float, theta2: float, lo: float = 0.5, hi: float = 40.0) -> float:
    """Where the simulation's own force kernel between two cows changes sign (bisection)."""
    from herdphys.model.herd import herd_forces

    def pull(r: float) -> float:
        cows = np.array([[0.0, 0.0], [r, 0.0]])
        out = np.zeros((2, 2))
        herd_forces(cows, np.zeros((0, 2)), theta1, theta2, np.zeros((2, 2)), 0.0, 1.0, out)
        return float(out[0, 0])          # on cow 0, toward cow 1: positive attracts

    if not pull(lo) < 0.0 < pull(hi):
        raise ValueError("the pair force does not change sign between lo and hi")
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if pull(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def fig1(world: World) -> dict[str, Any]:
    """Agrees if the kernel's zero is within 0.01 m of the paper's 3.25 m."""
    model = world.herd.model
    zero = pair_force_zero(model.theta1, model.theta2)
    return {
        "section": "II.A",
        "claim": "the pair force f_ij = theta1 - theta2 / |p_j - p_i| repels agents closer "
                 "than theta2 / theta1 = 0.0732 / 0.0225 = 3.25 m and attracts them beyond, "
                 "tending to theta1 far away",
        "zero_m": zero, "paper_zero_m": PAPER_ZERO,
        "theta1": model.theta1, "theta2": model.theta2,
        "measured": f"the simulation's force kernel between two cows changes sign at "
                    f"{zero:.4f} m",
        **_verdict(abs(zero - PAPER_ZERO) < 0.01, "the same zero", f"zero at {zero:.3f} m"),
    }


# -- Figs. 5-7 ------------------------------------------------------------------------------

def calibration(result: Calibration) -> dict[str, Any]:
    """Agrees if the fitted slope is within 10% of 0.0102 (one calibration's scatter)."""
    data = result.to_json()
    slope, intercept, r2 = data["slope"], data["intercept"], data["r2"]
    per_n = {row["n"]: row for row in data["per_n"]}
    n5 = 5 if 5 in per_n else sorted(per_n)[len(per_n) // 2]
    line_r2 = [fit_line(c.t[c.t >= result.warmup], c.separation[c.t >= result.warmup])[2]
               for c in result.curves if c.n == n5 and np.count_nonzero(c.t >= result.warmup) > 2]
    rel = slope / PAPER_SLOPE - 1.0
    return {
        "section": "V.A",
        "claim": "with n leaders held still the separation falls linearly until the herd is "
                 "~20 m away (Figs. 5, 6), and the approach speed is v_n = 0.0102 n - 0.0013 "
                 "m/s for 30 cows (Fig. 7)",
        "slope": slope, "intercept": intercept, "r2": r2,
        "paper_slope": PAPER_SLOPE, "paper_intercept": PAPER_INTERCEPT,
        "slope_vs_paper": rel,
        "fig5_n": n5, "v_fig5_n": per_n[n5]["speed"],
        "paper_v_fig5_n": PAPER_SLOPE * n5 + PAPER_INTERCEPT,
        "fig5_line_r2_min": min(line_r2) if line_r2 else None,
        "leaders": list(result.leaders), "runs_per_n": len(result.seeds),
        "seeds": list(result.seeds),
        "all_reached_stop": not result.unfinished(),
        "far_field_slope": data["far_field_slope"],
        "measured": f"v_n = {slope:.5f} n {intercept:+.5f} (r² = {r2:.4f}); slope "
                    f"{100 * rel:+.1f}% from the paper's; each {n5}-leader run's separation "
                    f"is a line with r² >= {min(line_r2) if line_r2 else float('nan'):.3f}",
        **_verdict(abs(rel) <= SLOPE_TOLERANCE,
                   f"slope within {100 * SLOPE_TOLERANCE:.0f}% of 0.0102; intercept "
                   f"{intercept:+.4f} against -0.0013",
                   f"slope {100 * rel:+.1f}% from 0.0102"),
    }


# -- Fig. 4 ---------------------------------------------------------------------------------

def gain_limit(study: Study, name: str, mode: str) -> dict[str, Any]:
    """Per gain: how many seeds let the herd centre out of the bounds; the gain limit.

    ``highest_within``: the largest tested gain such that it and every smaller tested gain kept
    the herd centre within the bounds (``fraction_outside_bounds == 0``) in every seed.
    ``lowest_outside``: the smallest tested gain with a seed that left them.
    """
    key = study.sweeps[name].gain_key
    assert key is not None
    per_gain = []
    for gain in study.gains(name):
        runs = study.runs(name, mode, gain)
        outside = [r for r in runs if (r["fraction_outside_bounds"] or 0.0) > 0.0]
        summary = study.summary(name, mode, gain)
        per_gain.append({
            "gain": gain, "runs": len(runs), "runs_outside": len(outside),
            "fraction_outside": stat(summary, "fraction_outside_bounds"),
            "max_path_deviation_max": max(r["max_path_deviation"] for r in runs),
            "lead_distance": stat(summary, "mean_lead_distance"),
        })
    highest = None
    for item in per_gain:
        if item["runs_outside"]:
            break
        highest = item["gain"]
    lowest = next((i["gain"] for i in per_gain if i["runs_outside"]), None)
    return {"highest_within": highest, "lowest_outside": lowest, "per_gain": per_gain}


def fig4(study: Study, world: World, low: float, high: float) -> dict[str, Any]:
    """Agrees if, in paper mode, every tested k_L <= 5 kept the herd in (all seeds) and every
    tested k_L > 5 let it out in some seed. The bound d was chosen for this (see the note)."""
    modes = {mode: gain_limit(study, "method1", mode) for mode in ("paper", "contact")}
    paper = modes["paper"]
    below = [i for i in paper["per_gain"] if i["gain"] <= PAPER_KL_LIMIT]
    above = [i for i in paper["per_gain"] if i["gain"] > PAPER_KL_LIMIT]
    ok = all(i["runs_outside"] == 0 for i in below) and all(i["runs_outside"] for i in above)
    bound = world.path.bound if world.path is not None else None
    lead = {g: stat(study.summary("method1", "paper", g), "mean_lead_distance")
            for g in (low, high)}
    seeds = len(study.seeds)

    def limit_text(m: dict[str, Any]) -> str:
        hi, lo = m["highest_within"], m["lowest_outside"]
        return (f"highest k_L within the bounds in all {seeds} seeds: "
                f"{'none' if hi is None else f'{hi:g}'}"
                + (f" (first out: {lo:g})" if lo is not None else " (no tested gain let it out)"))

    hi, lo = paper["highest_within"], paper["lowest_outside"]
    first_out = next((i for i in paper["per_gain"] if i["runs_outside"]), None)
    choice = (f"d = {bound:g} m was chosen to put the split near the caption's 5 "
              "(worlds/paper-fixed-gain.yaml), so where it falls is by construction of d, not a "
              "finding")
    agrees = (f"the split is at 5 as in the caption over all {seeds} seeds, in both modes; "
              f"{choice}")
    differs = ("the shape agrees, low gains keep the herd in and high gains let it out at "
               f"the turns, but the split is not at 5: the herd stays in up to k_L = "
               f"{'none' if hi is None else f'{hi:g}'} in every seed"
               + (f" and first leaves at {lo:g} ({first_out['runs_outside']} of {seeds} seeds)"
                  if first_out is not None and lo is not None else "")
               + f"; {choice}")
    return {
        "section": "IV.C",
        "claim": "at low gains (k_L <= 5) the herd stays within the bounds but the leader is "
                 "close; at high gains (k_L > 5) the leader is farther ahead and the herd "
                 "strays out of the bounds at the turns",
        "paper_limit": PAPER_KL_LIMIT, "bound": bound, "by_construction": True,
        "low_gain": low, "high_gain": high,
        "lead_low": lead[low], "lead_high": lead[high],
        "modes": modes,
        "measured": f"paper mode: {limit_text(modes['paper'])}; contact mode: "
                    f"{limit_text(modes['contact'])}; lead along the path "
                    f"{lead[low]['mean']:.0f} m at k_L = {low:g}, {lead[high]['mean']:.0f} m "
                    f"at k_L = {high:g}",
        **_verdict(ok, agrees, differs),
    }


# -- Fig. 10 --------------------------------------------------------------------------------

def fig10(study: Study, low: float, high: float, same: float) -> dict[str, Any]:
    """Agrees if, in paper mode, the lead grows from the low to the high alpha, the leader is
    slower near the turns than on the straights at every alpha (the 95% interval of the speed
    ratio lies below 1), and at ``same`` Method 2 spends less time outside the bounds than
    Method 1."""
    per_alpha: dict[str, list[dict[str, Any]]] = {}
    for mode in ("paper", "contact"):
        rows: list[dict[str, Any]] = []
        for alpha in study.gains("method2"):
            s = study.summary("method2", mode, alpha)
            rows.append({"alpha": alpha, "lead_distance": stat(s, "mean_lead_distance"),
                         "fraction_outside": stat(s, "fraction_outside_bounds"),
                         "turn_speed_ratio": stat(s, "turn_speed_ratio"),
                         "mean_gain": stat(s, "mean_gain")})
        per_alpha[mode] = rows
    compare = {}
    for mode in ("paper", "contact"):
        m1 = study.summary("method1", mode, same)
        m2 = study.summary("method2", mode, same)
        compare[mode] = {
            "method1": {k: stat(m1, metric) for k, metric in _COMPARED.items()},
            "method2": {k: stat(m2, metric) for k, metric in _COMPARED.items()},
        }
    paper = {r["alpha"]: r for r in per_alpha["paper"]}
    ratios = [r["turn_speed_ratio"]["mean"] for r in per_alpha["paper"]]
    worst = max(ratios)
    tops = [r["turn_speed_ratio"]["high"] for r in per_alpha["paper"]]
    slows = all(top is not None and top < 1.0 for top in tops)
    c1, c2 = compare["paper"]["method1"], compare["paper"]["method2"]
    out1, out2 = c1["fraction_outside"]["mean"], c2["fraction_outside"]["mean"]
    lead1, lead2 = c1["lead_distance"]["mean"], c2["lead_distance"]["mean"]
    turn1, turn2 = c1["turn_speed_ratio"]["mean"], c2["turn_speed_ratio"]["mean"]
    grows = paper[high]["lead_distance"]["mean"] > paper[low]["lead_distance"]["mean"]
    ok = grows and slows and out2 < out1
    text = (f"lead {paper[low]['lead_distance']['mean']:.0f} m at alpha = {low:g}, "
            f"{paper[high]['lead_distance']['mean']:.0f} m at alpha = {high:g}; leader's speed "
            f"at the turns / on the straights {min(ratios):.2f}-{worst:.2f} over alpha (Method 1 "
            f"at k_L = {same:g}: {turn1:.2f}); at {same:g}, time outside the bounds "
            f"{100 * out2:.2f}% (Method 2) vs {100 * out1:.2f}% (Method 1), lead "
            f"{lead2:.0f} m vs {lead1:.0f} m")
    return {
        "section": "V.D",
        "claim": "the leader explores farther ahead at larger alpha, like Method 1 at larger "
                 "k_L, but slows down at the turns, for all alpha, until the herd is no longer "
                 "in danger of leaving the bounds",
        "low_alpha": low, "high_alpha": high, "compared_at": same,
        "per_alpha": per_alpha, "method2_vs_method1": compare,
        "turn_speed_ratio_method2": turn2, "turn_speed_ratio_method1": turn1,
        "measured": text,
        **_verdict(ok, "the leader waits at the turns at every alpha, and keeps the herd in "
                       f"the bounds more than Method 1 at the same gain, at the cost of "
                       f"{lead1 - lead2:.0f} m of lead",
                   "see the numbers: "
                   + ", ".join(t for t, bad in (("the lead does not grow with alpha", not grows),
                                                ("at some alpha the leader is not "
                                                 "measurably slower at the turns", not slows),
                                                ("Method 2 is not out of bounds less",
                                                 out2 >= out1)) if bad)),
    }


_COMPARED = {"fraction_outside": "fraction_outside_bounds", "lead_distance": "mean_lead_distance",
             "max_path_deviation": "max_path_deviation", "danger_entries": "danger_entries",
             "turn_speed_ratio": "turn_speed_ratio", "time_to_goal": "time_to_goal"}


# -- Fig. 12 --------------------------------------------------------------------------------

def balance_distance(world: World, index: int) -> float | None:
    """How far outside region ``index``'s edge, on its far side from the goal, the field's
    repulsion balances the goal's pull (where the herd centre would stall), or None."""
    from herdphys.model.fields import Field

    field = Field.from_world(world)
    centre = field.centers[index]
    away = centre - np.asarray(field.goal)
    away /= np.linalg.norm(away)
    region = world.danger[index]
    size = region.circle.radius if region.circle is not None else 0.0

    def along(d: float) -> float:
        return float(field.force([centre + d * away])[0] @ away)

    lo, hi = max(size, 1e-3), float(field.influence[index])
    if not along(lo) > 0.0 > along(hi - 1e-9):
        return None
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if along(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi) - size


def fig12(world: World) -> dict[str, Any]:
    """Agrees if the potential's lowest point on a 1 m grid lies inside the goal circle and
    every region pushes the herd back before its edge (a balance point outside the edge)."""
    from herdphys.model.fields import Field, grid

    field = Field.from_world(world)
    g = grid(field, (0.0, world.map.width, 0.0, world.map.height),
             nx=int(world.map.width) + 1, ny=int(world.map.height) + 1)
    u = np.where(np.isfinite(g.potential), g.potential, np.inf)
    iy, ix = np.unravel_index(int(np.argmin(u)), u.shape)
    low = (float(g.x[ix]), float(g.y[iy]))
    assert world.goal is not None
    gap = math.dist(low, world.goal.center)
    balance = {d.name: balance_distance(world, k) for k, d in enumerate(world.danger)}
    ok = gap <= Goal.of(world.goal).radius and all(v is not None and v > 0
                                                   for v in balance.values())
    shown = ", ".join(f"{k} {v:.0f} m" if v is not None else f"{k} none"
                      for k, v in balance.items())
    return {
        "section": "VI.A-B",
        "claim": "the total potential (attractive goal B plus a repulsive field per danger "
                 "region) is lowest at B, and its negative gradient leads the herd to B round "
                 "the regions; the paper gives no constants",
        "minimum_at": list(low), "goal": list(world.goal.center), "minimum_to_goal_m": gap,
        "balance_outside_edge_m": balance,
        "k_goal": field.k_goal, "k_obst": [float(k) for k in field.k_obst],
        "influence": [float(r) for r in field.influence],
        "measured": f"lowest potential at ({low[0]:.0f}, {low[1]:.0f}), {gap:.1f} m from B; "
                    f"behind each region the field balances the goal's pull at {shown} "
                    "outside its edge",
        **_verdict(ok, "in shape; the paper gives no constants, these are the ones chosen "
                       "in worlds/paper-potential-field.yaml",
                   "the field's minimum or a region's push is not where the paper shows it"),
    }


# -- Fig. 13 --------------------------------------------------------------------------------

def start_numbers(study: Study, name: str, mode: str) -> dict[str, Any]:
    runs = study.runs(name, mode)
    s = study.summary(name, mode)
    return {
        "runs": len(runs),
        "reached": sum(1 for r in runs if r["reached_goal"]),
        "success_rate": stat(s, "reached_goal"),
        "closest_approach_min": min(r["closest_approach"] for r in runs),
        "closest_approach": stat(s, "closest_approach"),
        "danger_entries": stat(s, "danger_entries"),
        "time_to_goal": stat(s, "time_to_goal"),
        "mean_separation": stat(s, "mean_separation"),
    }


def fig13(study: Study, world: World) -> dict[str, Any]:
    """Agrees if, in paper mode, the herd reached B in every seed from both starts and its
    centre never entered a danger region (closest approach > 0 in every run)."""
    starts = {start: {mode: start_numbers(study, name, mode) for mode in ("paper", "contact")}
              for start, name in (("A", "method3-A"), ("west", "method3-west"))}
    paper = [starts[s]["paper"] for s in starts]
    ok = all(p["reached"] == p["runs"] and p["closest_approach_min"] > 0 for p in paper)
    spec = world.controller
    k_l = float(getattr(spec, "k_L", 0.0))
    v_n = PAPER_SLOPE * world.robots.size + PAPER_INTERCEPT
    text = "; ".join(
        f"from {start}: reached B in {n['paper']['reached']}/{n['paper']['runs']} (paper), "
        f"{n['contact']['reached']}/{n['contact']['runs']} (contact), herd centre at least "
        f"{min(n['paper']['closest_approach_min'], n['contact']['closest_approach_min']):.0f} m "
        f"from danger, leader {n['paper']['mean_separation']['mean']:.0f} m from the herd"
        for start, n in starts.items())
    return {
        "section": "VI.C",
        "claim": "potential-field navigation takes the herd to B from two different starts "
                 "round the danger regions, without a planned path; the leader does not venture "
                 "farther ahead when the herd is away from danger",
        "starts": starts, "k_L": k_l, "expected_separation_m": k_l / v_n,
        "measured": text,
        **_verdict(ok, f"from both starts; the leader keeps about k_L / v_n = {k_l / v_n:.0f} "
                       "m ahead whatever the danger",
                   "not every run reached B with its centre out of danger"),
    }


# -- the study table ------------------------------------------------------------------------

STUDY_METRICS = (
    ("reached_goal", "reached B", 100.0, 0, "%"),
    ("time_to_goal", "time to B (s)", 1.0, 0, ""),
    ("fraction_outside_bounds", "time outside bounds (%)", 100.0, 2, ""),
    ("max_path_deviation", "max path deviation (m)", 1.0, 1, ""),
    ("mean_lead_distance", "lead along path (m)", 1.0, 1, ""),
    ("danger_entries", "cow entries into danger", 1.0, 1, ""),
    ("danger_cow_seconds", "cow-seconds in danger", 1.0, 0, ""),
    ("closest_approach", "closest approach to danger (m)", 1.0, 1, ""),
)
BODY_METRICS = (
    ("min_cow_distance", "min cow distance (m)", 1.0, 2, ""),
    ("overlap_share", "time with cows overlapping (%)", 100.0, 1, ""),
    ("touch_share", "time with cows touching (%)", 100.0, 1, ""),
    ("nearest_neighbour", "nearest cow (m)", 1.0, 2, ""),
    ("herd_radius", "herd radius (m)", 1.0, 2, ""),
    ("mean_separation", "leader-herd distance (m)", 1.0, 1, ""),
)
"""(metric, column title, scale, digits, unit) of the study's two tables."""


def study_table(study: Study, rows: Sequence[Any]) -> list[dict[str, Any]]:
    """Every table row in both modes: its label, mode and each metric's statistics."""
    out = []
    for row in rows:
        for mode in ("paper", "contact"):
            s = study.summary(row.sweep, mode, row.gain)
            out.append({
                "label": row.label, "sweep": row.sweep, "gain": row.gain, "mode": mode,
                "runs": int(s["runs_ok"]), "failed": int(s["runs_failed"]),
                "metrics": {m: stat(s, m, scale) for m, _, scale, _, _ in
                            (*STUDY_METRICS, *BODY_METRICS)},
            })
    return out


PAIRED_METRICS = (
    ("time_to_goal", "time to B (s)", 1.0, 0, ""),
    ("max_path_deviation", "max path deviation (m)", 1.0, 1, ""),
    ("mean_lead_distance", "lead along path (m)", 1.0, 1, ""),
    ("danger_entries", "cow entries into danger", 1.0, 1, ""),
    ("danger_cow_seconds", "cow-seconds in danger", 1.0, 0, ""),
    ("herd_radius", "herd radius (m)", 1.0, 2, ""),
    ("nearest_neighbour", "nearest cow (m)", 1.0, 2, ""),
)


def paired_differences(study: Study, rows: Sequence[Any]) -> list[dict[str, Any]]:
    """Per table row, contact minus paper mode seed by seed (both modes run the same seeds):
    the mean difference and its t interval, far tighter than comparing the two means."""
    from herdphys.experiments.batch.stats import summarize

    out = []
    for row in rows:
        paper = {r["seed_index"]: r for r in study.runs(row.sweep, "paper", row.gain)}
        contact = {r["seed_index"]: r for r in study.runs(row.sweep, "contact", row.gain)}
        common = sorted(set(paper) & set(contact))
        metrics = {}
        for metric, _, scale, _, _ in PAIRED_METRICS:
            diffs = [(contact[k][metric] - paper[k][metric]) * scale for k in common
                     if contact[k].get(metric) is not None and paper[k].get(metric) is not None]
            est = summarize(diffs)
            metrics[metric] = {"mean": est.mean, "low": est.low, "high": est.high, "n": est.n}
        out.append({"label": row.label, "sweep": row.sweep, "gain": row.gain,
                    "pairs": len(common), "metrics": metrics})
    return out


def gain_curves(study: Study, name: str,
                metrics: Sequence[str] = ("fraction_outside_bounds", "mean_lead_distance",
                                          "max_path_deviation", "danger_entries",
                                          "turn_speed_ratio")) -> dict[str, Any]:
    """A sweep's metrics against its gain, per mode (what the study's plots draw)."""
    out: dict[str, Any] = {"gain_key": study.sweeps[name].gain_key,
                           "gains": list(study.gains(name))}
    for mode in ("paper", "contact"):
        out[mode] = {m: [stat(study.summary(name, mode, g), m) for g in study.gains(name)]
                     for m in metrics}
    return out
