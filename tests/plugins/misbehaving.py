"""Test plugin: controllers that break the interface's rules, one way each."""

import random
from typing import Literal

from herdphys import Controller, ControllerSpec, register
from herdphys.schema.world import NonNegative


class ExplodeSpec(ControllerSpec):
    method: Literal["explode"] = "explode"
    at_step: NonNegative = 5


class Explode(Controller):
    def leader_velocity(self, state):
        if state.step >= self.spec.at_step:
            raise ZeroDivisionError("the user's own bug")
        return (0.1, 0.0)


class ScribbleSpec(ControllerSpec):
    method: Literal["scribble"] = "scribble"


class Scribble(Controller):
    def leader_velocity(self, state):
        state.positions[0, 0] += 1.0          # writes into the state it is given
        return (0.0, 0.0)


class NotANumberSpec(ControllerSpec):
    method: Literal["not_a_number"] = "not_a_number"


class NotANumber(Controller):
    def leader_velocity(self, state):
        return (float("nan"), 0.0) if state.step > 3 else (0.1, 0.0)


class UnseededSpec(ControllerSpec):
    method: Literal["unseeded"] = "unseeded"


class Unseeded(Controller):
    def leader_velocity(self, state):
        return (random.random(), 0.0)         # not from the run's seed


class LongWaySpec(ControllerSpec):
    method: Literal["long_way"] = "long_way"


class LongWay(Controller):
    def leader_velocity(self, state):
        return (0.1, 0.0)

    def way_on(self, state):
        return (3.0, 0.0)                     # not a unit vector


register(ExplodeSpec, Explode)
register(ScribbleSpec, Scribble)
register(NotANumberSpec, NotANumber)
register(UnseededSpec, Unseeded)
register(LongWaySpec, LongWay)
