"""Method 2, the adaptive-gain controller (section V of the paper).

    u = k_L(s_min) / |p_L - p_f| * T(p_L),        k_L(s_min) = alpha * s_min / d

The leader runs along the path like Method 1's, but its gain shrinks as the predicted herd
trajectory nears the bounds: ``s_min`` (see :mod:`herdphys.model.prediction`) is the smallest
distance from the ray ``p_f + p_f' t, t in [0, horizon]`` to the bounds, clipped to ``[0, d]``.
On a straight stretch the ray stays near the path, ``s_min ~ d`` and ``k_L ~ alpha``; past a
turn the herd heads across the inside of the corner toward the leader, the ray nears the bound,
and the leader slows (stops, at ``s_min = 0``) until the herd has come round.

Decisions where the paper is silent:

* ``p_f'`` needs the leader's velocity ``p_L'``, which is what the gain decides: the gain is
  therefore the self-consistent one, ``k = alpha * s_min(k) / d`` with ``p_L' = k / |p_L - p_f|
  T(p_L)`` in the prediction (found by bisection to 0.1% of alpha; see
  :func:`herdphys.model.prediction.adaptive_gain`). Feeding in last step's measured velocity instead
  makes a paper-mode leader chatter: moving, its long predicted ray leaves the bounds and it
  stops; stopped, the ray is short and it moves again, every other step.
* The ray is followed for ``horizon`` seconds. The paper's ray has no end, but an endless
  straight ray leaves any tube that bends, which would stop the leader for good at the first
  turn. The default, ``auto``, is ``d / v_n``: the time the herd takes, at its approach speed,
  to cross the band from the path to a bound (966 s on the paper map with five robots), so the
  prediction looks ahead as far as a herd can stray. A longer horizon makes the leader slow
  earlier and more often (safer, less scouting); see docs/methods.md for the trade-off.
* ``v_n`` comes from ``prediction``: ``{slope, intercept}`` (the paper's fit by default), or
  the path of a ``calibration.json`` written by ``herdphys calibrate``, read when the world is
  loaded (a relative path is taken from the world file's folder, or from the current folder
  when given with ``--set``); the resolved world records the numbers and the file's absolute
  path. ``n`` is the world's number of robots.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import Field, Strict, ValidationError, ValidationInfo, field_validator

from herdphys.controllers.base import Context, register
from herdphys.controllers.fixed_gain import PathSpeedController
from herdphys.model.geometry import tangent_at
from herdphys.model.prediction import PAPER_INTERCEPT, PAPER_SLOPE, adaptive_gain, approach_speed
from herdphys.schema.paths import resolve_path
from herdphys.schema.rows import Telemetry
from herdphys.schema.world import ControllerSpec, Number, Positive, Section

if TYPE_CHECKING:
    from herdphys.model.state import SimState


class PredictionSpec(Section):
    """The herd's approach speed ``v_n = slope * n + intercept`` (m/s) for n leaders."""

    slope: Number = PAPER_SLOPE
    intercept: Number = PAPER_INTERCEPT
    calibration: Annotated[str, Strict()] | None = None
    """The calibration.json the numbers were read from (a record; not read again)."""

    @field_validator("intercept")
    @classmethod
    def _follows(cls, intercept: float, info: Any) -> float:
        slope = info.data.get("slope", PAPER_SLOPE)
        if slope <= 0.0 or slope + intercept <= 0.0:
            raise ValueError(
                f"predicts the herd does not follow (v_1 = {slope + intercept:g} m/s, slope "
                f"{slope:g}); need slope > 0 and slope + intercept > 0")
        return intercept


def read_calibration(path: str) -> PredictionSpec:
    """The fit of a ``calibration.json``; ValueError (one line) if it cannot be used."""
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except FileNotFoundError:
        raise ValueError(f"calibration file '{path}' does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"calibration file '{path}' is a folder") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read calibration file '{path}': {exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"calibration file '{path}' is not JSON ({exc.msg}, line {exc.lineno})"
                         ) from None
    if not isinstance(data, dict):
        raise ValueError(f"calibration file '{path}' holds no slope and intercept")
    values = []
    for key in ("slope", "intercept"):
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value):
            raise ValueError(f"calibration file '{path}' has no numeric '{key}'")
        values.append(float(value))
    try:
        return PredictionSpec(slope=values[0], intercept=values[1], calibration=path)
    except ValidationError as exc:
        message = exc.errors(include_url=False)[0]["msg"].removeprefix("Value error, ")
        raise ValueError(f"calibration file '{path}' {message}") from None


class AdaptiveGainSpec(ControllerSpec):
    method: Literal["adaptive_gain"] = "adaptive_gain"
    alpha: Positive = 10.0
    """Largest gain (m^2/s), reached when the predicted herd stays a full ``d`` from the bounds."""
    horizon: Positive | Literal["auto"] = "auto"
    """How far ahead (s) the herd's predicted ray ``p_f + p_f' t`` is followed; ``auto`` is
    ``d / v_n``."""
    prediction: Annotated[PredictionSpec, Field(default_factory=PredictionSpec)]
    """``{slope, intercept}`` of ``v_n``, or the path of a calibration.json."""
    min_distance: Positive = 1.0
    """Floor on |p_L - p_f| (m) in the speed law."""
    track_window: Positive = 20.0
    """How far ahead along the path (m) the leader's place is searched each step."""

    needs_path: ClassVar[bool] = True
    needs_robots: ClassVar[bool] = True
    label: ClassVar[str] = "Method 2 · adaptive gain"

    @field_validator("prediction", mode="before")
    @classmethod
    def _from_file(cls, value: Any, info: ValidationInfo) -> Any:
        if isinstance(value, str):
            return read_calibration(str(resolve_path(value, info)))
        return value


class AdaptiveGain(PathSpeedController):
    """Method 1's speed law with the gain ``alpha * s_min / d``."""

    telemetry_names = (Telemetry("gain", label="k_L(s_min)", tex="$k_L(s_{\\min})$", digits=2,
                                 stands_for="k_L"),
                       Telemetry("s_min", unit="m", label="s_min", tex="$s_{\\min}$",
                                 bound=True))

    def __init__(self, spec: AdaptiveGainSpec, context: Context) -> None:
        super().__init__(spec, context)  # type: ignore[arg-type]
        self.alpha = float(spec.alpha)
        self.bound = self.path.bound
        self.v_n = approach_speed(spec.prediction.slope, spec.prediction.intercept,
                                  context.world.robots.size)
        self.horizon = (self.bound / self.v_n if spec.horizon == "auto"
                        else float(spec.horizon))

    def gain(self, state: SimState) -> float:
        path = self.path
        s_leader = self.follower.s
        if s_leader >= path.length:
            tx, ty = 0.0, 0.0  # the leader has stopped at the path's end
        else:
            tx, ty = tangent_at(path.points, path.cum, s_leader)
        k, s = adaptive_gain(path.points, self.bound, self.alpha, self.horizon, self.v_n,
                             state.robots[0], state.herd_center, tx, ty, self.min_distance,
                             1e-3 * self.alpha)
        self.telemetry[1] = s
        return k


register(AdaptiveGainSpec, AdaptiveGain)
