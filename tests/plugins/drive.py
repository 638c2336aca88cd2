"""Test plugin: every robot drives at one fixed velocity (what a blocked robot needs)."""

from typing import Literal

from herdphys.controllers import Controller, register
from herdphys.schema.world import ControllerSpec, Vec2


class DriveSpec(ControllerSpec):
    method: Literal["drive"] = "drive"
    velocity: Vec2 = (1.0, 0.0)


class Drive(Controller):
    def command(self, state, out):
        out[:] = self.spec.velocity


register(DriveSpec, Drive)
