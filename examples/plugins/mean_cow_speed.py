"""A metric plugin: the cows' mean speed over the run (m/s), every cow and step alike.

    python -m herdphys worlds/paper-fixed-gain.yaml --headless \\
        --plugin examples/plugins/mean_cow_speed.py

or name the file in a world's ``plugins:``. ``metrics.json`` (and each sweep's rows) then has
``mean_cow_speed``. See docs/controllers.md, "Metrics".
"""

from __future__ import annotations

import math

import numpy as np

from herdphys import MetricState, Reporter, njit, register_metric


@njit(cache=True)
def speed_sum(velocities: np.ndarray) -> float:
    """The sum of the speeds of the bodies whose velocities are given, (k, 2)."""
    total = 0.0
    for i in range(velocities.shape[0]):
        vx = velocities[i, 0]
        vy = velocities[i, 1]
        total += math.sqrt(vx * vx + vy * vy)
    return total


@register_metric
class MeanCowSpeed(Reporter):
    """The mean speed of the cows over the run's steps (the start state is not a step)."""

    name = "mean_cow_speed"
    unit = "m/s"
    label = "mean cow speed"
    meaning = "the cows' mean speed over every step"
    # better: left None, as neither way is better (a calm herd is slow, a herd on its way not)

    def reset(self, state: MetricState) -> None:
        self.total = 0.0
        self.samples = 0

    def observe(self, state: MetricState) -> None:
        velocities = state.cow_velocities   # (m, 2) m/s, a view: never written
        self.total += speed_sum(velocities)
        self.samples += velocities.shape[0]

    def result(self) -> float | None:
        return self.total / self.samples if self.samples else None
