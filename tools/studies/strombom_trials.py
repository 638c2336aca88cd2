"""One Strömbom-style trial, measured as the Strömbom papers measure it (docs/strombom.md).

The 2026 code (danielstrombom/Lead-Herd) removes a sheep once it is within the delivery
radius of the target, and a trial ends when none is left, or at its time limit. herdphys keeps
every cow in the world; a cow that has stood in the goal disc counts as delivered for good, and
the trial steps the world (``herdphys.Simulation``) until every cow has been delivered or the
limit is reached (a run the engine stops because a cow fled ten map sizes off the map is a
failure with the cows delivered by then). It also records when the herd centre first entered
the goal (herdphys's own ``reached_goal``).
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from herdphys import Simulation, World
from herdphys.schema.errors import SimulationError


@dataclass(frozen=True)
class Outcome:
    completion: float
    """Time (s) when the last cow was delivered; the limit if some never were (the 2026
    code's time to completion)."""
    delivered: float
    """Proportion of the herd delivered by then (the 2026 code's proportion delivered)."""
    centre_time: float | None
    """When the herd centre first entered the goal disc (herdphys's ``time_to_goal``)."""
    followers: float = 0.0
    """The share of the herd that followed the robots at the start (a mixed herd's drawn
    roles; 1 for a herd of members, 0 for one that fears them)."""
    evaders_delivered: int = 0
    """How many delivered cows were not followers at the end (for a herd that never switches,
    evaders the robot drove in)."""

    @property
    def complete(self) -> bool:
        return self.delivered >= 1.0


def trial(world: World, limit: float) -> Outcome:
    """Step ``world`` until every cow has been in its goal disc, or ``limit`` seconds."""
    assert world.goal is not None
    sim = Simulation(world)
    centre = np.asarray(world.goal.center, dtype=float)
    r2 = float(world.goal.radius) ** 2
    delivered = np.zeros(world.herd.size, dtype=bool)
    followers = float(np.mean(~sim.perception.evader)) if world.herd.size else 0.0
    steps = round(limit / world.time.dt)
    centre_time: float | None = None
    with np.errstate(all="ignore"):
        while sim.state.step < steps:
            try:
                sim.step()
            except SimulationError:      # a cow chased ten map sizes away: it is lost
                break
            gap = sim.state.cows - centre
            delivered |= gap[:, 0] ** 2 + gap[:, 1] ** 2 < r2
            if centre_time is None and sim.goal_reached:
                centre_time = sim.state.t
            if delivered.all():
                break
    share = float(delivered.mean())
    evaders = int(np.count_nonzero(delivered & sim.perception.evader))
    return Outcome(sim.state.t if share >= 1.0 else limit, share, centre_time, followers,
                   evaders)


def mean_sd(values: Sequence[float]) -> str:
    """``mean ± sd`` as the papers' error bars give it (sd over trials, n - 1)."""
    if not values:
        return "-"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    scale = 3 if max(abs(v) for v in values) <= 1.0 else 0
    return f"{statistics.fmean(values):.{scale}f} ± {sd:.{scale}f}"
