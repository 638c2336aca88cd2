"""A metric plugin with a bug: it raises in observe() at step 3."""

from herdphys.engine.metrics import Reporter, register_metric


@register_metric
class Faulty(Reporter):
    name = "faulty"

    def observe(self, state):
        if state.step == 3:
            raise ValueError("the user's own bug")

    def result(self):
        return 0
