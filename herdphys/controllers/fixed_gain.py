"""Method 1, the fixed-gain controller (section IV of the paper).

    u = k_L / |p_L - p_f| * T(p_L)

The leader runs along the path, faster the closer the herd centre ``p_f`` is, so it settles
where its speed matches the herd's: about ``k_L / v_n`` metres ahead, ``v_n`` being the herd's
approach speed. The distance is floored at ``min_distance`` so the command stays finite when
the herd reaches the leader.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Literal

from herdphys.controllers.base import Context, Controller, register
from herdphys.controllers.tracking import PathFollower
from herdphys.schema.rows import Telemetry
from herdphys.schema.world import ControllerSpec, Positive

if TYPE_CHECKING:
    import numpy as np

    from herdphys.model.state import SimState


class FixedGainSpec(ControllerSpec):
    method: Literal["fixed_gain"] = "fixed_gain"
    k_L: Positive = 3.0
    """Gain (m^2/s): the leader's speed times its distance from the herd centre."""
    min_distance: Positive = 1.0
    """Floor on |p_L - p_f| (m) in the speed law."""
    track_window: Positive = 20.0
    """How far ahead along the path (m) the leader's place is searched each step."""

    needs_path: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "Method 1 · fixed gain"


class PathSpeedController(Controller):
    """Shared by Methods 1 and 2: the speed law ``gain / |p_L - p_f|`` along the path."""

    keeps_robots_on_map = True

    telemetry_names: tuple[str, ...] = (Telemetry("gain", label="k_L", tex="gain $k_L$",
                                                  digits=2, stands_for="k_L"),)

    def __init__(self, spec: FixedGainSpec, context: Context) -> None:
        super().__init__(spec, context)
        path = context.geometry.path
        assert path is not None, "needs_path: the world is checked to have one"
        self.path = path
        self.follower = PathFollower(path.points, path.cum, spec.track_window)
        self.min_distance = spec.min_distance

    def reset(self, state: SimState) -> None:
        leader = state.robots[0]
        self.follower.reset(float(leader[0]), float(leader[1]))

    def gain(self, state: SimState) -> float:
        raise NotImplementedError

    def way_on(self, state: SimState) -> np.ndarray | None:
        """The path's direction at the leader's tracked place, until the path's end."""
        s = self.follower.s
        if s >= self.path.length:
            return None
        return self.path.tangent_at(s)

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        gain = self.gain(state)
        self.telemetry[0] = gain
        return self.follower.speed_law(state.robots, state.herd_center, gain, self.min_distance,
                                       self.dt)


class FixedGain(PathSpeedController):
    def gain(self, state: SimState) -> float:
        return float(self.spec.k_L)


register(FixedGainSpec, FixedGain)
