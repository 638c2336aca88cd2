"""Strömbom, Hoitt and Cloud 2026 (arXiv 2602.16750), figure 1, beside the published numbers.

    nice python tools/studies/strombom_2026.py   # the docs' counts (docs/strombom.md)
    nice python tools/studies/strombom_2026.py --trials 20 --p-step 0.1   # figure 1A-B's own counts
    nice python tools/studies/strombom_2026.py --only 1c --trials 100     # figure 1C's
    nice python tools/studies/strombom_2026.py --contact         # the same herd as bodies
    nice python tools/studies/strombom_2026.py --only 1ab --set controller.stop_near_center=false

worlds/strombom-2026.yaml is the paper's field, herd and robot; each trial draws its 46
agents uniform in the code's start square from the trial's seed. Figure 1A-B: time to
completion and proportion delivered against the follower proportion p, for lead-only
(``lead_herd`` with ``strategy: lead``), herd-only (``collect_drive``) and mixed
(``lead_herd``), 6000 s each. Figure 1C: mixed at p = 0.5 against the switching probability
pi, 6000 s. Figure 1D: the same with no time limit (here: ``--1d-limit``). The published
numbers are the means and standard deviations of the code repository's own result files
(Lt/Lp, St/Sp, Mt/Mp: 20 trials per p; Mtps/Mpps: 100 per pi; TC: 50 per pi).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))   # tools.studies.strombom_trials

import numpy as np

from herdphys import World
from herdphys.io.loading import parse_world, read_world_file
from tools.studies.strombom_trials import Outcome, mean_sd, trial

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "strombom-2026.yaml"
SHIFT = 50.0
"""The code's origin (its target) sits at (50, 50) in the world file."""
L = 100.0
N = 46

# Means and sds (over trials) of the published result files, p = 0, 0.1, ..., 1.
FIG1A = {
    "lead": [(6000, 0), (6000, 0), (6000, 0), (6000, 0), (6000, 0), (6000, 0), (6000, 0),
             (6000, 0), (6000, 0), (6000, 0), (566, 127)],
    "herd": [(517, 135), (6000, 0), (6000, 0), (6000, 0), (6000, 0), (6000, 0), (6000, 0),
             (6000, 0), (6000, 0), (6000, 0), (6000, 0)],
    "mixed": [(498, 184), (1125, 188), (1260, 247), (1211, 152), (1242, 147), (1232, 247),
              (1262, 188), (1179, 177), (1054, 160), (896, 179), (693, 82)],
}
FIG1B = {
    "lead": [(0.0, 0.0), (0.103, 0.049), (0.211, 0.059), (0.318, 0.06), (0.42, 0.08),
             (0.504, 0.066), (0.597, 0.085), (0.71, 0.061), (0.775, 0.064), (0.886, 0.04),
             (1.0, 0.0)],
    "herd": [(1.0, 0.0)] + [(0.0, 0.0)] * 10,
    "mixed": [(1.0, 0.0)] * 11,
}
FIG1C = {  # pi: (time, delivered), Mtps and Mpps
    0.0: ((1250, 169), (1.0, 0.0)), 0.005: ((2305, 343), (1.0, 0.0)),
    0.01: ((3533, 585), (1.0, 0.0)), 0.02: ((5351, 663), (0.974, 0.06)),
    0.03: ((5946, 239), (0.737, 0.138)), 0.05: ((6000, 0), (0.439, 0.091)),
}
FIG1D = {0.0: (1232, 167), 0.1: (16573, 4980), 0.2: (23288, 9061), 0.3: (29226, 19399),
         0.4: (22595, 11168), 0.5: (22069, 5701)}

ROBOT = {"interaction_distance": 1.0, "noise": 0.0}
"""The code's robot lengths (its agent radius ro = 1) and no noise, for every strategy."""
STRATEGIES = {
    "lead": {"method": "lead_herd", "strategy": "lead", "follow_motion": False},
    "herd": {"method": "collect_drive"},
    "mixed": {"method": "lead_herd", "follow_motion": False},
}


def world(strategy: str, p: float, pi: float, seed: int, contact: bool,
          limit: float, delivered: str = "stay", sets: Sequence[str] = ()) -> World:
    """The paper's trial: its field, its agents drawn in the start square, one strategy;
    ``sets``: ``--set`` overrides on top (``controller.stop_near_center=false``)."""
    raw = read_world_file(WORLD)
    rng = np.random.default_rng(seed)
    start = SHIFT + L * (2.0 / 3.0 + rng.random((N, 2)) / 3.0)
    raw["seed"] = seed
    raw["herd"].pop("count")
    raw["herd"].pop("start")
    raw["herd"]["positions"] = start.tolist()
    raw["herd"]["robots_as"] = {"mixed": {"followers": p, "switch_probability": pi}}
    raw["herd"]["model"]["delivered"] = delivered
    raw["controller"] = {**ROBOT, **STRATEGIES[strategy]}
    raw["time"]["duration"] = limit
    raw["physics"]["collisions"] = contact
    return parse_world(raw, str(WORLD), sets, base=WORLD.parent)


def run(strategy: str, p: float, pi: float, trials: int, contact: bool,
        limit: float, delivered: str, sets: Sequence[str] = ()) -> list[Outcome]:
    """``trials`` trials (seeds 7, 1007, 2007, ...); ``delivered``: a delivered cow
    ``stay``s in the herd or ``leave``s it, as the 2026 code removes it."""
    return [trial(world(strategy, p, pi, 1000 * k + 7, contact, limit, delivered, sets), limit)
            for k in range(trials)]


def fig1ab(args: argparse.Namespace) -> None:
    ps = ([round(x, 2) for x in np.arange(0.0, 1.0 + 1e-9, args.p_step)] if args.p is None
          else args.p)
    print(f"\n### Figure 1A-B: time to completion (s) and proportion delivered, 6000 s, "
          f"{args.trials} trials per cell (published: 20)\n")
    print("| p | strategy | time, herdphys | time, published | delivered, herdphys | "
          "delivered, published | herd centre in goal |"
          + (" followers (drawn) | evaders delivered |" if args.roles else ""))
    print("|---|---|---|---|---|---|---|" + ("---|---|" if args.roles else ""))
    for p in ps:
        for strategy in STRATEGIES:
            if args.only_strategy not in (None, strategy):
                continue
            start = time.perf_counter()
            out = run(strategy, p, 0.0, args.trials, args.contact, 6000.0, args.delivered,
                      args.sets)
            k = round(p * 10)
            pub_t = FIG1A[strategy][k] if abs(p * 10 - k) < 1e-9 else None
            pub_d = FIG1B[strategy][k] if abs(p * 10 - k) < 1e-9 else None
            reached = sum(o.centre_time is not None for o in out)
            print(f"| {p:g} | {strategy} | {mean_sd([o.completion for o in out])} | "
                  f"{f'{pub_t[0]} ± {pub_t[1]}' if pub_t else '-'} | "
                  f"{mean_sd([o.delivered for o in out])} | "
                  f"{f'{pub_d[0]:.3f} ± {pub_d[1]:.3f}' if pub_d else '-'} | {reached}/{len(out)} |"
                  + (f" {mean_sd([o.followers for o in out])} | "
                     f"{sum(o.evaders_delivered for o in out)} |" if args.roles else "")
                  + (f" <!-- {time.perf_counter() - start:.0f} s -->" if args.wall else ""),
                  flush=True)


def fig1c(args: argparse.Namespace) -> None:
    print(f"\n### Figure 1C: mixed, p = 0.5, against pi, 6000 s, {args.trials} trials "
          f"(published: 100)\n")
    print("| pi | time, herdphys | time, published | delivered, herdphys | "
          "delivered, published |")
    print("|---|---|---|---|---|")
    for pi, (pub_t, pub_d) in FIG1C.items():
        out = run("mixed", 0.5, pi, args.trials, args.contact, 6000.0, args.delivered,
                  args.sets)
        print(f"| {pi:g} | {mean_sd([o.completion for o in out])} | {pub_t[0]} ± {pub_t[1]} | "
              f"{mean_sd([o.delivered for o in out])} | {pub_d[0]:.3f} ± {pub_d[1]:.3f} |",
              flush=True)


def fig1d(args: argparse.Namespace) -> None:
    print(f"\n### Figure 1D: mixed, p = 0.5, against pi, no limit (here {args.d_limit:g} s), "
          f"{args.d_trials} trials (published: 50)\n")
    print("| pi | time, herdphys | completed | time, published |")
    print("|---|---|---|---|")
    for pi, pub in FIG1D.items():
        if pi not in args.d_pis:
            continue
        out = run("mixed", 0.5, pi, args.d_trials, args.contact, args.d_limit,
                  args.delivered, args.sets)
        done = sum(o.complete for o in out)
        print(f"| {pi:g} | {mean_sd([o.completion for o in out])} | {done}/{len(out)} | "
              f"{pub[0]} ± {pub[1]} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5,
                        help="trials per cell of 1A-B and 1C (published: 20 and 100)")
    parser.add_argument("--p-step", type=float, default=0.25,
                        help="the follower proportions' step (published: 0.1)")
    parser.add_argument("--p", type=float, nargs="*",
                        help="figure 1A-B: these follower proportions instead of the steps")
    parser.add_argument("--d-trials", type=int, default=3, help="trials per pi of 1D (50)")
    parser.add_argument("--d-limit", type=float, default=60000.0,
                        help="1D's time limit (s); the code's is 10^7")
    parser.add_argument("--d-pis", type=float, nargs="*", default=[0.0, 0.1, 0.3, 0.5])
    parser.add_argument("--only", choices=["1ab", "1c", "1d"])
    parser.add_argument("--contact", action="store_true", help="contact mode (bodies)")
    parser.add_argument("--wall", action="store_true", help="each row's wall time")
    parser.add_argument("--roles", action="store_true",
                        help="figure 1A-B: the share of followers drawn, and how many "
                             "evaders were delivered (all trials)")
    parser.add_argument("--set", action="append", default=[], dest="sets",
                        metavar="KEY=VALUE", help="a world key for every trial (repeatable), "
                        "e.g. controller.stop_near_center=false or time.order=simultaneous")
    parser.add_argument("--only-strategy", choices=list(STRATEGIES),
                        help="figure 1A-B: this strategy's rows alone")
    parser.add_argument("--delivered", choices=["stay", "leave"], default="stay",
                        help="a delivered cow stays in the herd (default) or leaves it, as "
                             "the 2026 code removes it (herd.model.delivered)")
    args = parser.parse_args()
    start = time.perf_counter()
    for name, part in (("1ab", fig1ab), ("1c", fig1c), ("1d", fig1d)):
        if args.only in (None, name):
            part(args)
    print(f"\n{time.perf_counter() - start:.0f} s wall")


if __name__ == "__main__":
    main()
