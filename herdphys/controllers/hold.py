"""``hold``: every robot stays where it started (the paper's calibration setup, section V.A)."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from herdphys.controllers.base import Controller, register
from herdphys.schema.world import ControllerSpec

if TYPE_CHECKING:
    from herdphys.model.state import SimState


class HoldSpec(ControllerSpec):
    method: Literal["hold"] = "hold"
    label: ClassVar[str] = "robots held still"


class Hold(Controller):
    """Commands zero velocity to every robot, whatever the formation."""

    keeps_robots_on_map = True

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        return 0.0, 0.0

    def command(self, state: SimState, out: np.ndarray) -> None:
        out[:] = 0.0


register(HoldSpec, Hold)
