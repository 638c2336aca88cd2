"""A metric plugin: the largest speed any cow reached in the run (m/s).

    python -m herdphys worlds/paper-fixed-gain.yaml --headless \\
        --plugin examples/plugins/max_cow_speed.py

or name the file in a world's ``plugins:``. ``metrics.json`` (and each sweep's rows) then has
``max_cow_speed``. See docs/controllers.md, "Metrics".
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.engine.metrics import MetricState, Reporter, register_metric
from herdphys.model.kernels import njit


@njit(cache=True)
def fastest_squared(velocities: np.ndarray) -> float:
    """The largest squared speed of the bodies whose velocities are given, (k, 2)."""
    top = 0.0
    for i in range(velocities.shape[0]):
        vx = velocities[i, 0]
        vy = velocities[i, 1]
        top = max(top, vx * vx + vy * vy)
    return top


@register_metric
class MaxCowSpeed(Reporter):
    """The largest speed of any cow in any state of the run, the start included."""

    name = "max_cow_speed"
    unit = "m/s"
    meaning = "the largest speed of any cow in any step (m/s)"

    def reset(self, state: MetricState) -> None:
        self.top_squared = 0.0
        self.observe(state)

    def observe(self, state: MetricState) -> None:
        fastest = fastest_squared(state.cow_velocities)   # (m, 2) m/s, a view: never written
        self.top_squared = max(self.top_squared, fastest)   # one square root, at the end

    def result(self) -> float:
        return math.sqrt(self.top_squared)
