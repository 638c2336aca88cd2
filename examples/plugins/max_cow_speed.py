"""A metric plugin: the largest speed any cow reached in the run (m/s).

    python -m herdphys worlds/paper-fixed-gain.yaml --headless \
        --plugin examples/plugins/max_cow_speed.py

or name the file in a world's ``plugins:``. ``metrics.json`` (and each sweep's rows) then has
``max_cow_speed``. See docs/controllers.md, "Metrics".
"""

from __future__ import annotations

import math

from herdphys.engine.metrics import MetricState, Reporter, register_metric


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
        v = state.cow_velocities            # (m, 2), m/s: a view, never written
        fastest = float((v * v).sum(axis=1).max(initial=0.0))
        self.top_squared = max(self.top_squared, fastest)   # one square root, at the end

    def result(self) -> float:
        return math.sqrt(self.top_squared)
