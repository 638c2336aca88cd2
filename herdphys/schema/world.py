"""The schema of a world file: every section, key, default and allowed range.

A world is immutable once validated (frozen pydantic models). Unknown keys are errors
(``extra="forbid"``) and numbers are strict (``"1.0"`` in quotes is rejected), so a typo in a
world file never silently runs the wrong experiment. The checks across sections (a point
outside the map, a method without the path it needs) are the world's own validators; the
one-line error messages are made in :mod:`herdphys.schema.messages`, and loading and ``--set``
are :mod:`herdphys.io.loading`'s.

Units are SI throughout: metres, seconds, and a unit mass (the herd model's forces are
accelerations, so mass only matters for collisions).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ModelWrapValidatorHandler,
    SerializeAsAny,
    SerializerFunctionWrapHandler,
    Strict,
    ValidationError,
    ValidationInfo,
    model_serializer,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from herdphys.schema.registries import HERD_MODELS, ROBOT_DYNAMICS, known
from herdphys.schema.wording import Loc, show

if TYPE_CHECKING:
    from herdphys.schema.fields import FieldConstants


def _interval(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool
              ) -> AfterValidator:
    """A check that a number lies in an interval, with the interval in the error message."""
    return AfterValidator(Interval(lo, hi, lo_open, hi_open))


class Interval:
    """The check behind :func:`_interval`; ``rule`` (``">= 1"``, ``"in (0, 1]"``) says what it
    allows, so a message about a value that may be one of several kinds can say so."""

    def __init__(self, lo: float | None, hi: float | None, lo_open: bool, hi_open: bool
                 ) -> None:
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        if lo is not None and hi is not None:
            self.rule = f"in {left}{_num(lo)}, {_num(hi)}{right}"
        elif lo is not None:
            self.rule = f"{'>' if lo_open else '>='} {_num(lo)}"
        else:
            assert hi is not None
            self.rule = f"{'<' if hi_open else '<='} {_num(hi)}"

    __signature__ = inspect.Signature(
        [inspect.Parameter("value", inspect.Parameter.POSITIONAL_OR_KEYWORD)])
    """``__call__``'s, given: pydantic asks each check whether it takes more than the value,
    and working that out from ``__call__`` for every number field of every spec is a noticeable
    share of start-up."""

    def __call__(self, value: float) -> float:
        lo, hi = self.lo, self.hi
        below = lo is not None and (value <= lo if self.lo_open else value < lo)
        above = hi is not None and (value >= hi if self.hi_open else value > hi)
        if below or above:
            raise ValueError(f"must be {self.rule}")
        return value


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


Number = Annotated[float, Strict()]
Positive = Annotated[float, Strict(), _interval(0, None, True, False)]
NonNegative = Annotated[float, Strict(), _interval(0, None, False, False)]
Fraction = Annotated[float, Strict(), _interval(0, 1, False, False)]
Damping = Annotated[float, Strict(), _interval(0, 1, True, False)]
MAX_COUNT = 2**63 - 1
"""Largest count or seed: a 64-bit integer, what numpy's arrays, the run
folder's files and JSON readers hold. Far beyond any memory's herd, it keeps the arithmetic
done with counts (room, memory, angles between robots) within a double."""


class AtMost:
    """A machine's limit on a number (not a rule of the model, so kinds of values are described
    without it: ``a whole number >= 1``); above it, the message names the limit."""

    def __init__(self, hi: int, what: str) -> None:
        self.hi, self.what = hi, what

    def __call__(self, value: int) -> int:
        if value > self.hi:
            raise ValueError(f"must be at most {self.hi} ({self.what})")
        return value


_COUNT_LIMIT = AfterValidator(AtMost(MAX_COUNT, "2^63 - 1, a 64-bit integer"))
Count = Annotated[int, Strict(), _interval(1, None, False, False), _COUNT_LIMIT]
CountOrZero = Annotated[int, Strict(), _interval(0, None, False, False), _COUNT_LIMIT]
MAX_COORDINATE = 1e7
"""Largest |x| or |y| of a point (m): 10 000 km, beyond any pasture, and small enough that
products of coordinates (areas, squared distances) stay finite."""
Coordinate = Annotated[float, Strict(), _interval(-MAX_COORDINATE, MAX_COORDINATE, False, False)]
Vec2 = tuple[Coordinate, Coordinate]
Extent = Annotated[float, Strict(), _interval(0, MAX_COORDINATE, True, False)]
"""A map's width or height (m): no larger than the coordinates in it may be."""
FAR_OUTSIDE = 10.0
"""Map sizes (the larger side) a body may be outside the map. A start disc reaching farther is
refused when the world is validated; a body that strays farther in a run is a fault
(:mod:`herdphys.engine.metrics`)."""
MIN_DT = 1e-6
Name = Annotated[str, Strict(), Field(min_length=1)]


class Section(BaseModel):
    """Base of every world section: frozen, unknown keys rejected, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              defer_build=True)
    """``defer_build``: a section's validator is built when first used, so the specs of
    controllers and layers a world does not use cost nothing at start-up."""


class MapSpec(Section):
    """The rectangle [0, width] x [0, height] the scenario lives in: drawn only (``edge:
    open``), or fenced all round (``edge: fence``)."""

    width: Extent = 600.0
    height: Extent = 400.0
    edge: Literal["open", "fence"] = "open"
    """``open``: the border is a line on the ground, which bodies may cross (the metrics say
    how long they spent beyond it); ``fence``: four fences of ``EDGE_THICKNESS`` stand on it,
    solid in contact mode and counted as fences everywhere (:attr:`World.all_fences`)."""

    @model_serializer(mode="wrap")
    def _edge_if_fenced(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """``edge`` only when fenced: a world with an open map resolves to the same file as
        before the key existed."""
        out: dict[str, Any] = handler(self)
        if self.edge == "open":
            out.pop("edge", None)
        return out

    @property
    def fenced(self) -> bool:
        return self.edge == "fence"


EDGE_THICKNESS = 0.2
"""m: the thickness of the fences of a fenced map's border (a fence's default); their centre
lines are the border itself."""


class TimeSpec(Section):
    """Time stepping. ``dt`` is the paper's step (its herd data was logged at 1 s)."""

    dt: Annotated[float, Strict(), _interval(MIN_DT, None, False, False)] = 1.0
    """Seconds per step, at least a microsecond (shorter steps only lose precision)."""
    duration: Positive = 30000.0
    substeps: Count | Literal["auto"] = "auto"
    """pymunk steps per ``dt``; ``auto`` is 1 in paper mode (exact) and, in contact mode, enough
    that no body can pass through a fence or another body (:func:`safe_substeps`, 8 or more)."""
    order: Literal["simultaneous", "robots_first"] = "simultaneous"
    """What the herd reacts to in a step: ``simultaneous``, the robots where the step starts (the
    controller and the herd read the same state, the seed paper's update); ``robots_first``,
    the robots where their commands take them this step (exactly where they end it in paper
    mode, for holonomic robots off terrain), as Strömbom, Hoitt and Cloud 2026's code moves
    its robot and then its sheep."""


class PhysicsSpec(Section):
    """Paper mode (``collisions: false``) or contact mode, and the contact parameters."""

    collisions: Annotated[bool, Strict()] = True
    friction: NonNegative = 0.3
    elasticity: Fraction = 0.0
    collision_slop: NonNegative = 0.01
    """Allowed overlap in metres before contacts push back (pymunk's default 0.1 suits pixels)."""
    iterations: Annotated[int, Strict(), _interval(1, None, False, False),
                          AfterValidator(AtMost(2**31 - 1, "2^31 - 1, pymunk's C int"))] = 10
    """Contact solver iterations per substep (pymunk's ``Space.iterations``, a C int)."""
    broadphase: Literal["tree", "hash"] = "tree"
    """How pymunk finds the pairs that may touch: its bounding-box tree, or a spatial hash of
    equal cells, faster for packed herds of about 10 000 bodies (docs/scale.md)."""
    hash_cell: Positive | None = None
    """Cell size of the spatial hash (m); default 1.5 diameters of the largest body."""


class DiscSpec(Section):
    """A disc to place bodies in."""

    center: Vec2
    radius: NonNegative


class HerdModelSpec(Section):
    """The herd model: ``kind`` names it, and the rest are its parameters.

    The default, ``schwager``, is the paper's model (section II.A), with the parameters below.
    Another model (a plugin's, :mod:`herdphys.model.herd_models`) subclasses this spec with
    ``kind: Literal["its_name"]`` and its own fields; a ``herd.model`` of that kind is
    validated as that subclass, through the registry (:data:`HERD_MODELS`). Every model has a
    ``damping``, with which the engine applies its force in both modes. A subclass inherits
    ``theta1``, ``theta2`` and ``noise_var`` too: its force ignores them, but the paper's
    follower robots (``robots.formation: paper``) move by the Schwager pair force, and the
    estimates of a herd's size (planning clearances) read them.
    """

    kind: Annotated[str, Strict()] = "schwager"
    damping: Damping = 0.9294
    theta1: NonNegative = 0.0225
    theta2: NonNegative = 0.0732
    noise_var: NonNegative = 0.0122

    robots_as_default: ClassVar[Literal["member", "threat"]] = "member"
    """How this model's cows perceive the robots when ``herd.robots_as`` is not given: the
    paper's cows take them as herd members."""

    def flight_zone(self) -> tuple[float, float]:
        """The default flight zone ``(radius m, strength)`` of a robot this herd fears
        (``herd.robots_as: threat``): :data:`FLIGHT_RADIUS` and :data:`FLIGHT_STRENGTH` m/s^2
        for the Schwager model; a model whose paper has its own (Strömbom's ``r_s`` and
        ``rho_s``) says so."""
        return FLIGHT_RADIUS, FLIGHT_STRENGTH

    def needs_goal(self) -> Loc | None:
        """The key of this model's that needs the world to have a goal, if one does (a herd
        whose delivered cows leave it); None by default."""
        return None

    def delivered_cows_leave(self) -> bool:
        """Whether a cow that has been inside the goal leaves the herd (stands, felt by
        none): what a controller that keeps delivered cows with it must know. False by
        default."""
        return False

    @model_validator(mode="wrap")
    @classmethod
    def _of_its_kind(cls, data: Any, handler: ModelWrapValidatorHandler[HerdModelSpec]
                     ) -> HerdModelSpec:
        """A mapping of another kind than this spec's own is validated as that kind's spec."""
        own = cls.model_fields["kind"].default
        kind = data.get("kind", own) if isinstance(data, dict) else own
        if isinstance(kind, str) and kind != own:
            try:
                spec = HERD_MODELS[known(HERD_MODELS, kind)].spec
            except ValueError as exc:
                raise ValueError(f"kind: {exc}") from None
            if spec is not cls:
                try:
                    return spec.model_validate(data)  # type: ignore[no-any-return]
                except ValidationError as exc:
                    _unknown_key_of_kind(exc, spec)
                    raise
        return handler(data)

    @model_serializer(mode="wrap")
    def _kind_if_not_schwager(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """``kind`` only for another model than the paper's: a world of the Schwager model
        resolves to the same file as before the key existed."""
        out: dict[str, Any] = handler(self)
        if type(self) is HerdModelSpec:
            out.pop("kind", None)
        return out


FLIGHT_RADIUS = 8.0
"""m: the default flight zone of a feared robot for the Schwager model's cattle. Grandin
("Behavioural principles of livestock handling", 1989) gives 1.5 to 7.6 m for feedlot cattle
and up to 30 m and more for cattle on range; 8 m is the tame end's upper bound."""
FLIGHT_STRENGTH = 0.1
"""m/s^2: the default push of a feared robot on a Schwager cow at the robot's centre (it falls
linearly to 0 at the zone's edge); with the model's damping a cow held at full push would
settle at 0.1 / (1 - 0.9294) = 1.4 m/s, a brisk walk away."""


class ThreatSpec(Section):
    """A feared robot's flight zone (Grandin): cows closer than ``radius`` to it are pushed
    away, harder the closer they are."""

    radius: Positive | None = None
    """m; default the herd model's own: 8 m for ``schwager`` (:data:`FLIGHT_RADIUS`), the
    paper's ``r_s`` for ``strombom``."""
    strength: NonNegative | None = None
    """How hard the robot pushes, in the herd model's units: for ``schwager`` the acceleration
    (m/s^2) at the robot's centre, falling linearly to 0 at ``radius`` (default 0.1,
    :data:`FLIGHT_STRENGTH`); for ``strombom`` the weight of the repulsion in the heading (the
    paper's ``rho_s``, its default)."""
    radius_sd: NonNegative | None = None
    """m: the spread of the cows' flight zones. Each cow's radius is drawn once, lognormal
    (so none is negative) with mean ``radius`` and this standard deviation, from a stream of
    the world's seed of its own; default 0, every cow's zone is ``radius``."""
    edge_push: Fraction | None = None
    """The push a cow feels just inside its zone, as a fraction of ``strength``; it rises
    linearly to ``strength`` at the robot. Default 0: the push starts from nothing at the
    zone's edge."""
    balance: Annotated[bool, Strict()] | None = None
    """``true``: the point of balance (Grandin). Each cow keeps a heading; a robot inside its
    zone behind its shoulder line pushes it forward along the heading, one in front of the
    line pushes it back and away. Default ``false``: every robot pushes straight away."""
    blind_spot: Annotated[float, Strict(), AfterValidator(Interval(0, 360, False, True))
                          ] | None = None
    """Degrees behind the cow it cannot see: a robot there causes no flight. Default
    :data:`BLIND_SPOT` with ``balance: true``, else none (a cow without a heading has no
    behind)."""

    @model_serializer(mode="wrap")
    def _given_keys(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """The cattle keys only when given: a world without them resolves to the same file
        as before they existed."""
        out: dict[str, Any] = handler(self)
        for key in CATTLE_KEYS:
            if out.get(key, 0) is None:
                out.pop(key)
        return out


CATTLE_KEYS = ("radius_sd", "edge_push", "balance", "blind_spot")
"""The flight-zone keys of cattle handling (docs/herd-models.md)."""
BLIND_SPOT = 30.0
"""Degrees: cattle see about 330 degrees round them with their heads up, with a blind spot
directly behind (C. J. C. Phillips, "Cattle Behaviour", 1993; Grandin, "Understanding Flight
Zone and Point of Balance")."""


class MixedSpec(ThreatSpec):
    """A herd of followers (to whom the robots are herd members) and evaders (to whom they are
    threats), as Strömbom, Hoitt and Cloud (2026) mix them."""

    followers: Fraction
    """The probability that a cow starts as a follower (drawn for each cow from the world's
    seed); the rest are evaders."""
    switch_probability: Fraction = 0.0
    """The probability that a cow changes its role (follower to evader or back) in a step (the
    2026 paper's pi)."""


class RobotsAsSpec(Section):
    """``herd.robots_as`` as a mapping: ``{threat: {...}}`` or ``{mixed: {...}}``."""

    threat: ThreatSpec | None = None
    mixed: MixedSpec | None = None
    described: ClassVar[str] = ("{threat: {radius, strength, radius_sd, edge_push, balance, "
                                "blind_spot}} or {mixed: {followers, switch_probability} and "
                                "the threat's keys}")
    check_speaks: ClassVar[bool] = True
    """A mapping that fails :meth:`_one` gets that check's words, not the union's list of
    what ``robots_as`` may be (:mod:`herdphys.schema.messages`)."""

    @model_validator(mode="after")
    def _one(self) -> RobotsAsSpec:
        if self.threat is not None and self.mixed is not None:
            raise ValueError("give one of threat or mixed, not both")
        if self.threat is None and self.mixed is None:
            raise ValueError("give one of threat ({threat: {radius: .., strength: ..}}) or "
                             "mixed ({mixed: {followers: p, switch_probability: pi}})")
        return self

    @model_serializer(mode="wrap")
    def _given(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return {k: v for k, v in handler(self).items() if v is not None}

    @property
    def zone(self) -> ThreatSpec:
        """The flight zone's parameters (the threat's, or the mixed herd's evaders')."""
        zone = self.threat if self.threat is not None else self.mixed
        assert zone is not None
        return zone


def _unknown_key_of_kind(exc: ValidationError, spec: type[BaseModel]) -> None:
    """An unknown key of a registered kind's spec as a message naming that spec's keys (the
    messages of the world's schema know only the base spec's)."""
    from difflib import get_close_matches  # only for a message: not at every start

    for error in exc.errors(include_url=False):
        if error["type"] == "extra_forbidden" and len(error["loc"]) == 1:
            key = str(error["loc"][0])
            close = get_close_matches(key, list(spec.model_fields), n=1, cutoff=0.6)
            hint = (f" (did you mean '{close[0]}'?)" if close else
                    f"; known keys here: {', '.join(spec.model_fields)}")
            raise ValueError(f"unknown key '{key}'{hint}") from None


class ApproximationSpec(Section):
    """Accuracy of ``herd.interaction: approximate`` (see :mod:`herdphys.model.farfield`)."""

    theta: Annotated[float, Strict(), _interval(0, 1, True, True)] = 0.6
    """Largest ratio of a cow group's radius to its distance for the group to count as far;
    smaller is more accurate and slower (the force error falls about as theta cubed)."""


class HerdSpec(Section):
    """The cows: how many and where they start, their body size, and their model."""

    count: Count | None = None
    positions: list[Vec2] | None = None
    start: DiscSpec | None = None
    spacing: NonNegative | None = None
    """Smallest centre distance when placing cows at random; default twice the radius."""
    radius: Positive = 0.75
    mass: Positive = 1.0
    model: SerializeAsAny[HerdModelSpec] = HerdModelSpec()
    """The herd model (``kind``, default the paper's ``schwager``) and its parameters."""
    interaction: Literal["exact", "approximate"] = "exact"
    """How the Schwager model sums its pair forces: ``exact``, every pair, as the paper writes
    it (bit-exact in paper mode); ``approximate``, far cows in groups, with an error set by
    ``approximation.theta``, for large herds. Other models ignore it."""
    approximation: ApproximationSpec = ApproximationSpec()
    robots_as: Literal["member", "threat"] | RobotsAsSpec | None = None
    """How the cows perceive the robots: ``member``, as herd members (the paper's socially
    integrated robots: the Schwager sum runs over them); ``threat``, as a danger with a flight
    zone (``{threat: {radius, strength}}`` sets it; not herd members); ``{mixed: {followers:
    p, switch_probability: pi}}``, each cow one or the other. Default the herd model's own:
    ``member`` for ``schwager``, ``threat`` for ``strombom`` (docs/herd-models.md)."""

    @model_validator(mode="after")
    def _placement(self) -> HerdSpec:
        _check_placement(self.count, self.positions, self.start, minimum=1)
        return self

    @model_serializer(mode="wrap")
    def _without_default_perception(self, handler: SerializerFunctionWrapHandler
                                    ) -> dict[str, Any]:
        """``robots_as`` only when given: a world that does not say resolves to the same file
        as before the key existed."""
        out: dict[str, Any] = handler(self)
        if self.robots_as is None:
            out.pop("robots_as", None)
        return out

    @property
    def perception(self) -> Literal["member", "threat"] | RobotsAsSpec:
        """``robots_as``, or the herd model's default when not given."""
        if self.robots_as is None:
            return self.model.robots_as_default
        return self.robots_as

    @property
    def size(self) -> int:
        return len(self.positions) if self.positions is not None else int(self.count or 0)


class DriveSpec(Section):
    """Limits of a robot's drive in contact mode (paper mode robots are ideal integrators)."""

    max_speed: Positive = 2.0
    max_accel: Positive = 0.5


class UnicycleSpec(Section):
    """A robot with a heading, a top speed, a turn rate and acceleration limits
    (``robots.dynamics: unicycle``; see :mod:`herdphys.model.unicycle` and docs/robots.md).

    Angles are radians, counter-clockwise from the x axis (east)."""

    max_speed: Positive = 2.0
    """Top forward speed (m/s); terrain scales it down (``terrain[].speed_factor``)."""
    max_reverse_speed: NonNegative = 0.0
    """Top reverse speed (m/s). 0 (the default): the robot drives forward only and turns on
    the spot toward a command behind it; above 0 it backs toward a command more than 135
    degrees behind its heading, for as long as the command stays there."""
    max_turn_rate: Positive = 0.5
    """Largest turn rate (rad/s)."""
    max_accel: Positive = 0.5
    """Largest change of forward speed (m/s^2)."""
    max_turn_accel: Positive = 0.5
    """Largest change of turn rate (rad/s^2)."""
    tolerance: NonNegative = 0.01
    """A command that would move the robot less than this (m) in a step is not followed: the
    robot holds (a real one does not resolve millimetres; without it a unicycle beside its
    goal would turn on the spot for ever)."""
    grip: Positive = 5.0
    """Contact mode: the largest sideways acceleration (m/s^2) the wheels hold before the
    robot slides (a cow or a fence pushing it sideways)."""
    shape: Literal["circle", "box"] = "circle"
    """The footprint in contact mode: a circle of ``robots.radius`` or a box of ``length``
    (along the heading) by ``width``."""
    length: Positive | None = None
    width: Positive | None = None
    heading: Number | list[Number] = 0.0
    """Starting heading (rad): one for every robot, or a list with one per robot."""

    @model_validator(mode="after")
    def _footprint(self) -> UnicycleSpec:
        if self.shape == "box" and (self.length is None or self.width is None):
            missing = "length" if self.length is None else "width"
            raise ValueError(f"{missing}: a box needs a length and a width (m)")
        if self.shape == "circle" and (self.length is not None or self.width is not None):
            given = "length" if self.length is not None else "width"
            raise ValueError(f"{given}: only a box has a length and width (a circle robot "
                             "has robots.radius)")
        return self

    def headings(self, count: int) -> list[float]:
        """Every robot's starting heading (rad)."""
        if isinstance(self.heading, list):
            return [float(h) for h in self.heading]
        return [float(self.heading)] * count


def _registered_dynamics(name: str) -> str:
    return known(ROBOT_DYNAMICS, name)


class RobotsSpec(Section):
    """The robots: the first is the overall leader, the others follow it in a formation."""

    count: CountOrZero | None = None
    positions: list[Vec2] | None = None
    start: DiscSpec | None = None
    """Leader at the centre, followers evenly on the circle of this radius around it."""
    radius: Positive = 0.5
    mass: Positive = 1.0
    formation: Literal["paper", "rigid"] = "rigid"
    drive: DriveSpec = DriveSpec()
    dynamics: Annotated[str, Strict(), AfterValidator(_registered_dynamics)] = "holonomic"
    """How a robot moves on its command (:mod:`herdphys.engine.dynamics`, a registered name):
    ``holonomic``, the paper's robots (paper mode: velocity is the command; contact mode:
    ``drive``); ``unicycle``, a heading and ``unicycle``'s limits, commands tracked."""
    unicycle: UnicycleSpec = UnicycleSpec()

    @model_validator(mode="after")
    def _placement(self) -> RobotsSpec:
        _check_placement(self.count, self.positions, self.start, minimum=0)
        _check_robots_apart(self)
        return self

    @property
    def size(self) -> int:
        return len(self.positions) if self.positions is not None else int(self.count or 0)



def _check_robots_apart(spec: RobotsSpec) -> None:
    """Robots start no closer than their size, as cows do: two robots at one point feel the
    herd model's pair force ``theta2 / r`` without bound."""
    size = 2.0 * spec.radius
    if spec.positions is not None:
        points = spec.positions
        for i in range(len(points)):
            for j in range(i):
                gap = math.dist(points[i], points[j])
                if gap < size:
                    raise ValueError(f"positions: entries {j} and {i} are {gap:g} m apart; "
                                     f"robots of radius {spec.radius:g} m need {size:g} m")
        return
    count = int(spec.count or 0)
    if count < 2 or spec.start is None:
        return
    followers = count - 1
    needed = size if followers == 1 else max(size, spec.radius / math.sin(math.pi / followers))
    if spec.start.radius < needed * (1.0 - 1e-9):
        raise ValueError(f"start.radius: {spec.start.radius:g} m puts {count} robots of radius "
                         f"{spec.radius:g} m closer than their size; it needs at least "
                         f"{needed:.4g} m")


def _check_placement(
    count: int | None, positions: list[Any] | None, start: DiscSpec | None, minimum: int
) -> None:
    if positions is not None:
        if len(positions) < minimum:
            raise ValueError(f"positions: needs at least {minimum} entry")
        if count is not None and count != len(positions):
            raise ValueError(f"count: is {count} but positions has {len(positions)} entries")
        return
    if count is None:
        raise ValueError("give count (with start) or positions")
    if start is None and count > 0:
        raise ValueError("start: required with count (a disc {center, radius})")


MIN_SEGMENT = 1e-6
"""Shortest stretch of path (m): closer waypoints are one point (and a zero-length segment has
no direction to follow)."""


PlanMethod = Literal["visibility", "rrt_star"]
SAMPLING: dict[str, bool] = {"visibility": False, "rrt_star": True}
"""Whether each plan method samples (and so takes ``iterations``)."""


class PlanSpec(Section):
    """How to plan the path from the herd's start centre to the goal centre (see
    :mod:`herdphys.planning` and docs/planning.md for the defaults' reasoning)."""

    method: PlanMethod = "visibility"
    """``visibility``: the shortest path around the inflated obstacles; ``rrt_star``: OMPL's
    sampling-based RRT* (the ``planning`` extra: OMPL 2)."""
    clearance: NonNegative | None = None
    """Least distance (m) from the path to any danger region and to the map's edge; default the
    bound plus 1.5 times the herd's expected radius."""
    fence_clearance: NonNegative | None = None
    """Least distance (m) from the path to a fence's side, in contact mode; default
    ``clearance``."""
    turn_radius: NonNegative | None = None
    """Corners are rounded to arcs of at least this radius (m) where clearance allows; default
    the bound."""
    iterations: Count | None = None
    """``rrt_star`` only: planner iterations (default 5000); a count, not a time, so a seed
    gives the same path on any machine."""

    @model_validator(mode="after")
    def _iterations_for_sampling(self) -> PlanSpec:
        if self.iterations is not None and not self.samples:
            raise ValueError("iterations: only method rrt_star takes iterations")
        return self

    @property
    def samples(self) -> bool:
        """Whether the planner samples (RRT*): it then takes ``iterations``."""
        return SAMPLING[self.method]


class PlannedSpec(Section):
    """How planned waypoints were made: written by the planner so that a rerun needs no planning
    and a reader sees where the path came from. Not read by the simulation."""

    plan: PlanSpec
    """The plan with every default resolved."""
    herd_radius: NonNegative
    """The herd's expected radius (m) the default clearance used."""
    clearance: NonNegative | None = None
    """Measured least distance (m) from the path to a danger region (none without regions)."""
    fence_clearance: NonNegative | None = None
    """Measured least distance (m) from the path to a fence's side (contact mode with fences)."""
    edge_clearance: NonNegative | None = None
    """Measured least distance (m) from the path to the map's edge (none in worlds planned
    before the edge kept a clearance)."""
    length: NonNegative
    tightest_turn: NonNegative | None = None
    """Smallest turn radius (m) along the path; none for a straight path."""


class PathSpec(Section):
    """The path the herd should follow and the bound ``d`` either side of it: ``waypoints``
    drawn by hand, or a ``plan`` that the loader turns into waypoints."""

    waypoints: list[Vec2] = []
    """At least two points; empty (or left out) when a ``plan`` makes them."""
    plan: PlanSpec | None = None
    planned: PlannedSpec | None = None
    bound: Positive

    @model_validator(mode="after")
    def _distinct(self) -> PathSpec:
        if bool(self.waypoints) == (self.plan is not None):
            raise ValueError("give exactly one of waypoints or plan")
        if len(self.waypoints) == 1:
            raise ValueError("waypoints: needs at least 2 entries, got 1")
        if self.planned is not None and self.plan is not None:
            raise ValueError("planned: records a finished plan and goes with waypoints, "
                             "not with plan")
        for i in range(1, len(self.waypoints)):
            if math.dist(self.waypoints[i], self.waypoints[i - 1]) < MIN_SEGMENT:
                raise ValueError(f"waypoints: entries {i - 1} and {i} are the same point "
                                 f"(less than {MIN_SEGMENT:g} m apart)")
        return self


class CircleSpec(Section):
    center: Vec2
    radius: Positive


class DangerSpec(Section):
    """A region the herd should avoid: a circle or a polygon."""

    name: Name
    circle: CircleSpec | None = None
    polygon: Annotated[list[Vec2], Field(min_length=3)] | None = None
    influence: Positive | None = None
    """Method 3's influence radius r_i, measured from the region's centre; default its size."""
    k_obst: Positive | None = None
    """Method 3's repulsion constant for this region; default the controller's ``k_obst``."""

    @model_validator(mode="after")
    def _one_shape(self) -> DangerSpec:
        if (self.circle is None) == (self.polygon is None):
            raise ValueError("give exactly one of circle or polygon")
        if self.polygon is not None:
            problem = _outline_problem(self.polygon)
            if problem is not None:
                raise ValueError(f"polygon: {problem}")
        return self


def _outline_problem(points: list[tuple[float, float]]) -> str | None:
    """What makes a polygon no region's outline (repeated vertices, crossing edges, no
    area), or None."""
    for i in range(len(points)):
        j = (i + 1) % len(points)
        if math.dist(points[i], points[j]) < MIN_SEGMENT:
            return (f"vertices {min(i, j)} and {max(i, j)} are the same point (less than "
                    f"{MIN_SEGMENT:g} m apart)")
    crossing = _first_crossing(points)
    if crossing is not None:
        return (f"edges {crossing[0]} and {crossing[1]} cross; a region's outline must not "
                "cross itself")
    if abs(_signed_area(points)) < MIN_SEGMENT**2:
        return "its vertices lie on one line; a region needs an area"
    return None


def _signed_area(points: list[tuple[float, float]]) -> float:
    n = len(points)
    return 0.5 * sum(points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]
                     for i in range(n))


def _first_crossing(points: list[tuple[float, float]]) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges of a closed polygon that intersect, if any."""

    def orient(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    n = len(points)
    edges = [(points[i], points[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue                         # the two edges that meet at vertex 0
            (a, b), (c, d) = edges[i], edges[j]
            if (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0):
                return i, j
    return None


class TerrainSpec(Section):
    """Ground that slows what crosses it (mud, a slope): a circle or a polygon.

    Where regions overlap, the slowest applies. See docs/robots.md for the model."""

    name: Name
    circle: CircleSpec | None = None
    polygon: Annotated[list[Vec2], Field(min_length=3)] | None = None
    speed_factor: Annotated[float, Strict(), _interval(0, 1, True, False)]
    """Inside, a robot's top speed is this share of its own (``robots.unicycle.max_speed``,
    or ``robots.drive.max_speed`` for holonomic robots, which have no cap elsewhere in paper
    mode)."""
    cow_speed_factor: Annotated[float, Strict(), _interval(0, 1, True, False)] = 1.0
    """Inside, the herd drifts at this share of its speed outside: a cow's velocity damping
    ``a`` becomes ``1 - (1 - a) / cow_speed_factor`` (1: cows do not feel the terrain)."""

    @model_validator(mode="after")
    def _one_shape(self) -> TerrainSpec:
        if (self.circle is None) == (self.polygon is None):
            raise ValueError("give exactly one of circle or polygon")
        if self.polygon is not None:
            crossing = _first_crossing(self.polygon)
            if crossing is not None:
                raise ValueError(f"polygon: edges {crossing[0]} and {crossing[1]} cross; "
                                 "a region's outline must not cross itself")
        return self


class FenceSpec(Section):
    """A fence: an open polyline or a closed polygon; solid in contact mode."""

    polyline: Annotated[list[Vec2], Field(min_length=2)] | None = None
    polygon: Annotated[list[Vec2], Field(min_length=3)] | None = None
    thickness: Positive = 0.2

    @model_validator(mode="after")
    def _one_shape(self) -> FenceSpec:
        if (self.polyline is None) == (self.polygon is None):
            raise ValueError("give exactly one of polyline or polygon")
        return self

    @property
    def points(self) -> list[tuple[float, float]]:
        """The fence as a polyline (a polygon is closed back to its first point)."""
        if self.polygon is not None:
            return [*self.polygon, self.polygon[0]]
        assert self.polyline is not None
        return list(self.polyline)


class UntilCows(Section):
    """``goal.until: {cows: F}``: the run ends when this share of the cows is inside the goal."""

    cows: Annotated[float, Strict(), _interval(0, 1, True, False)]
    described: ClassVar[str] = "{cows: F}, F in (0, 1]"
    """What an error message says this kind of value is."""


class GoalSpec(Section):
    """Point B: a disc (``center``, ``radius``) or a pen (``polygon``, its inside), and the
    rule that ends the run (``until``).

    A polygon goal's ``center`` is the point controllers and planning aim at (a pen has no
    centre of its own); left out, it is the polygon's centroid, or, for a pen shaped so that
    its centroid is outside it, the middle of the widest stretch inside it along the centroid's
    line (:func:`representative_point`). Given, it must lie inside the polygon."""

    model_config = ConfigDict(json_schema_extra={"required": []})
    """A pen's ``center`` may be left out (:meth:`_aim_inside`), which the JSON Schema says."""

    center: Vec2
    radius: Positive | None = None
    """The disc's radius (m); a polygon goal has none."""
    polygon: Annotated[list[Vec2], Field(min_length=3)] | None = None
    """The pen whose inside is the goal, instead of a disc."""
    until: Literal["center"] | UntilCows = "center"
    """When the run ends: ``center``, when the herd centre is inside the goal (the default,
    as before the key existed), or ``{cows: F}``, when that share of the cows is."""

    @model_validator(mode="before")
    @classmethod
    def _aim_inside(cls, data: Any) -> Any:
        """A polygon goal without ``center`` aims at its representative point (computed here
        so that the resolved world file says where controllers aim)."""
        if isinstance(data, dict) and "center" not in data and data.get("polygon") is not None:
            points = _points_or_none(data["polygon"])
            ok = points is not None and len(points) >= 3 and _outline_problem(points) is None
            # A polygon that is wrong gets a stand-in, so that only its own problem is said.
            return {**data, "center": representative_point(points) if ok and points else (0, 0)}
        return data

    @model_validator(mode="after")
    def _one_shape(self) -> GoalSpec:
        if (self.radius is None) == (self.polygon is None):
            raise ValueError("give radius (a disc about center) or polygon (a pen)"
                             + (", not both" if self.polygon is not None else ""))
        if self.polygon is not None:
            problem = _outline_problem(self.polygon)
            if problem is not None:
                raise ValueError(f"polygon: {problem}")
            if not inside_polygon(self.polygon, self.center):
                x, y = self.center
                raise ValueError(f"center: ({x:g}, {y:g}) is outside the polygon; a polygon "
                                 "goal's center is the point controllers aim at (leave it out "
                                 "for the polygon's own)")
        return self

    @model_serializer(mode="wrap")
    def _given(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Only the keys in use: a disc goal with today's end rule resolves to the same file
        as before ``polygon`` and ``until`` existed."""
        out: dict[str, Any] = handler(self)
        for key, unset in (("radius", None), ("polygon", None), ("until", "center")):
            if out.get(key) == unset:
                out.pop(key, None)
        return out

    @property
    def until_cows(self) -> float | None:
        """The share of the cows inside the goal that ends the run, or None (the herd centre
        inside ends it)."""
        return None if self.until == "center" else self.until.cows


def _points_or_none(raw: Any) -> list[tuple[float, float]] | None:
    """A raw polygon as points, or None if it is not a list of number pairs (then the field's
    own checks say what is wrong)."""
    if not isinstance(raw, (list, tuple)):
        return None
    points = []
    for p in raw:
        if (not isinstance(p, (list, tuple)) or len(p) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in p)):
            return None
        points.append((float(p[0]), float(p[1])))
    return points


def inside_polygon(points: list[tuple[float, float]], p: tuple[float, float]) -> bool:
    """Even-odd rule, as the compiled metrics count a point inside a region."""
    x, y = p
    inside = False
    j = len(points) - 1
    for i in range(len(points)):
        (xi, yi), (xj, yj) = points[i], points[j]
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


def representative_point(points: list[tuple[float, float]]) -> tuple[float, float]:
    """A point inside a simple polygon to aim at: its area centroid when that is inside,
    else the middle of the widest stretch inside the polygon along the centroid's horizontal
    line (an L- or U-shaped pen's centroid can lie outside it)."""
    n = len(points)
    area = _signed_area(points)
    cx = cy = 0.0
    for i in range(n):
        (x0, y0), (x1, y1) = points[i], points[(i + 1) % n]
        cross = x0 * y1 - x1 * y0
        cx += (x0 + x1) * cross
        cy += (y0 + y1) * cross
    cx, cy = cx / (6.0 * area), cy / (6.0 * area)
    if inside_polygon(points, (cx, cy)):
        return (cx, cy)
    crossings = sorted(
        x0 + (cy - y0) * (x1 - x0) / (y1 - y0)
        for (x0, y0), (x1, y1) in ((points[i], points[(i + 1) % n]) for i in range(n))
        if (y0 > cy) != (y1 > cy))
    stretches = [(crossings[k + 1] - crossings[k], k) for k in range(0, len(crossings) - 1, 2)]
    _, k = max(stretches)
    return (0.5 * (crossings[k] + crossings[k + 1]), cy)


class CowSubset(Section):
    """Some of the cows, for a recording that must fit in memory: every ``every``-th cow
    (cows 0, k, 2k, ...) or the ``first`` N (cows 0 to N - 1). Exactly one of the two."""

    every: Count | None = None
    first: Count | None = None
    described: ClassVar[str] = "{every: k} or {first: N}"
    """What an error message says this kind of value is."""

    @model_validator(mode="after")
    def _one(self) -> CowSubset:
        if (self.every is None) == (self.first is None):
            raise ValueError("give one of every (every k-th cow) or first (the first N cows)"
                             + (", not both" if self.every is not None else ""))
        return self

    @model_serializer(mode="wrap")
    def _given(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """The one key given (a resolved world file reads ``{every: 10}``)."""
        return {k: v for k, v in handler(self).items() if v is not None}

    def ids(self, m: int) -> range:
        """The recorded cows of a herd of ``m``, in order."""
        if self.every is not None:
            return range(0, m, self.every)
        assert self.first is not None
        return range(min(self.first, m))


class OutputSpec(Section):
    record_every: Count = 10
    record_cows: Literal["all"] | CowSubset = "all"
    """Which cows each recorded row holds: ``all``, ``{every: k}`` or ``{first: N}``. Only the
    recording is thinned: the simulation, its metrics and the herd centre use every cow."""

    @model_serializer(mode="wrap")
    def _without_all(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """``record_cows`` only when it is a subset: a world recording every cow resolves to
        the same file as before the key existed."""
        out: dict[str, Any] = handler(self)
        if self.record_cows == "all":
            out.pop("record_cows", None)
        return out

    def recorded_cows(self, m: int) -> range:
        """The ids of the cows a run of ``m`` cows records, in order."""
        return range(m) if self.record_cows == "all" else self.record_cows.ids(m)


class MetricsSpec(Section):
    """Thresholds of the contact metrics (see :mod:`herdphys.engine.metrics`)."""

    strike_speed: NonNegative = 0.3
    """A robot-cow contact that begins with the robot moving toward the cow faster than this
    (m/s, along the line of their centres) is a strike."""
    blocked_ratio: Fraction = 0.5
    """A robot achieving less than this share of its drive's free velocity is blocked."""
    blocked_min_speed: NonNegative = 0.05
    """Below this free speed (m/s) a robot is not asking to move, so it is never blocked."""
    running_speed: Positive | None = None
    """A cow faster than this (m/s) is running (``cow_running_seconds``); default three times
    the herd model's walking speed (docs/welfare.md): 1.27 m/s for the paper's Schwager
    cows, 3 m/s for Strömbom's sheep at the paper's 1 m a step."""

    @model_serializer(mode="wrap")
    def _without_derived(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """``running_speed`` only when given (a world resolves as before the key existed)."""
        out: dict[str, Any] = handler(self)
        if self.running_speed is None:
            out.pop("running_speed", None)
        return out


class LayerSpec(Section):
    """Base of every collision-aware layer's parameters; ``name`` names the layer."""

    name: str


class ControllerSpec(Section):
    """Base of every controller's parameters; ``method`` names the controller.

    ``collision_aware`` lists layers (by name, or ``{name: ..., parameters}``) applied in order
    to the method's robot commands; see :mod:`herdphys.controllers.layers`.
    """

    method: str
    collision_aware: list[SerializeAsAny[LayerSpec]] = []
    needs_path: ClassVar[bool] = False
    needs_robots: ClassVar[bool] = False
    needs_goal: ClassVar[bool] = False
    label: ClassVar[str] = ""
    """How figures and frames name the method (default: its ``method`` name)."""

    def world_warnings(self, world: World) -> list[str]:
        """Things about this world that run but are probably not what the user meant."""
        return []

    def field_constants(self) -> FieldConstants | None:
        """The potential field's constants when the method navigates by one (Method 3 and its
        subclasses), so drawings show the field the leader follows; None otherwise."""
        return None

    @property
    def title(self) -> str:
        """The method's label with its layers, e.g. ``Method 1 · fixed gain + gentle``."""
        base = self.label or self.method
        return " + ".join([base, *(layer.name for layer in self.collision_aware)])

    @property
    def stack_name(self) -> str:
        """The method's name with its layers, e.g. ``fixed_gain + gentle``."""
        return " + ".join([self.method, *(layer.name for layer in self.collision_aware)])


SECTIONS_ONLY = "herdphys.sections_only"
"""Validation context key: when true, :class:`World` checks each section alone and not the
sections against each other (the loader's stand-in for a controller that is wrong)."""


MODE_HAS_CONTACTS = {"paper": False, "contact": True}
"""The regimes by name, as a command's ``--mode`` or a file's ``mode:`` gives them: whether
bodies touch (``physics.collisions``)."""


class World(Section):
    """A whole world file, validated. Build a simulation from it with ``Simulation(world)``."""

    name: Name
    seed: CountOrZero = 0
    map: MapSpec = MapSpec()
    time: TimeSpec = TimeSpec()
    physics: PhysicsSpec = PhysicsSpec()
    herd: HerdSpec
    robots: RobotsSpec = RobotsSpec(count=0)
    path: PathSpec | None = None
    danger: list[DangerSpec] = []
    terrain: list[TerrainSpec] = []
    fences: list[FenceSpec] = []
    goal: GoalSpec | None = None
    controller: SerializeAsAny[ControllerSpec]
    metrics: MetricsSpec = MetricsSpec()
    output: OutputSpec = OutputSpec()
    plugins: list[Name] = []
    """Python files (relative to the world file) or modules that register controllers or
    layers; imported, and named on screen, before the controller is read."""

    @model_validator(mode="after")
    def _sections_agree(self, info: ValidationInfo) -> World:
        """The checks across sections, once each section is valid on its own; every problem
        found is reported at its own key (skipped with the context key :data:`SECTIONS_ONLY`)."""
        if info.context and info.context.get(SECTIONS_ONLY):
            return self
        found = [*_controller_needs(self), *_herd_model_needs(self),
                 *_points_outside_map(self), *_danger_names(self), *_recorded_cows(self),
                 *_robots_and_terrain(self)]
        if found:
            raise ValidationError.from_exception_data(type(self).__name__, [
                InitErrorDetails(type=PydanticCustomError("across_sections", "{message}",
                                                          {"message": message}),
                                 loc=loc, input=None)
                for loc, message in found])
        return self

    @property
    def all_fences(self) -> list[FenceSpec]:
        """The world's fences and, on a fenced map (``map.edge: fence``), the four of its
        border after them (bottom, right, top, left), so that fence ``k`` of ``world.fences``
        keeps its index. Everything that builds, measures or avoids fences reads this."""
        if not self.map.fenced:
            return list(self.fences)
        return [*self.fences, *edge_fences(self.map.width, self.map.height)]

    @property
    def has_contacts(self) -> bool:
        """Whether bodies touch: contact mode (``physics.collisions: true``), where contacts,
        blocked robots and the contact metrics exist. Paper mode's point masses never touch."""
        return self.physics.collisions

    @property
    def enforces_fences(self) -> bool:
        """Whether fences stop bodies (contact mode); in paper mode they are drawn only."""
        return self.physics.collisions

    @property
    def mode(self) -> str:
        """The regime's name, for people and file names: ``contact`` or ``paper``. Code asks
        :attr:`has_contacts` or :attr:`enforces_fences` instead."""
        return "contact" if self.has_contacts else "paper"

    @property
    def max_steps(self) -> int:
        return max(1, round(self.time.duration / self.time.dt))


def edge_fences(width: float, height: float) -> list[FenceSpec]:
    """The four fences on the border of a ``width`` x ``height`` map: bottom, right, top,
    left, each a segment of :data:`EDGE_THICKNESS`."""
    corners = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
    return [FenceSpec(polyline=[corners[k], corners[(k + 1) % 4]], thickness=EDGE_THICKNESS)
            for k in range(4)]


def _herd_model_needs(world: World) -> Iterator[tuple[Loc, str]]:
    key = world.herd.model.needs_goal()
    if key is not None and world.goal is None:
        yield ("herd", "model", *key), "needs a goal (add a goal section)"


def _controller_needs(world: World) -> Iterator[tuple[Loc, str]]:
    spec = world.controller
    method = spec.method
    if spec.needs_path and world.path is None:
        yield ("controller", "method"), f"{method} needs a path (add a path section)"
    if spec.needs_goal and world.goal is None:
        yield ("controller", "method"), f"{method} needs a goal (add a goal section)"
    if spec.needs_robots and world.robots.size == 0:
        yield ("robots", "count"), f"controller {method} needs at least one robot"


def _points_outside_map(world: World) -> Iterator[tuple[Loc, str]]:
    width, height = world.map.width, world.map.height
    points: list[tuple[Loc, tuple[float, float]]] = []
    if world.herd.start is not None:
        points.append((("herd", "start", "center"), world.herd.start.center))
    points += [(("herd", "positions", i), p) for i, p in enumerate(world.herd.positions or [])]
    if world.robots.start is not None and world.robots.size:
        points.append((("robots", "start", "center"), world.robots.start.center))
    points += [(("robots", "positions", i), p)
               for i, p in enumerate(world.robots.positions or [])]
    if world.path is not None:
        points += [(("path", "waypoints", i), p) for i, p in enumerate(world.path.waypoints)]
    if world.goal is not None:
        if world.goal.polygon is None:   # a pen's center is inside it: its corners say
            points.append((("goal", "center"), world.goal.center))
        points += [(("goal", "polygon", i), p) for i, p in enumerate(world.goal.polygon or [])]
    for loc, (x, y) in points:
        if not (0.0 <= x <= width and 0.0 <= y <= height):
            yield loc, f"({x:g}, {y:g}) is outside the {width:g} x {height:g} map"
    if world.map.fenced:
        yield from _across_the_fence(world)
    # A start disc about a centre in the map keeps every body it places within ``far`` of it.
    far = FAR_OUTSIDE * max(width, height)
    herd, robots = world.herd, world.robots
    for section, disc, bodies in (
            ("herd", herd.start if herd.positions is None else None, "cows"),
            ("robots", robots.start if robots.positions is None and robots.size > 1 else None,
             "robots")):   # a lone robot stands at the centre
        if disc is not None and disc.radius > far:
            yield ((section, "start", "radius"),
                   f"{disc.radius:g} m places {bodies} more than {FAR_OUTSIDE:g} map sizes "
                   f"({far:g} m) outside the {width:g} x {height:g} map; it may be at most "
                   f"{far:g} m")


def _across_the_fence(world: World) -> Iterator[tuple[Loc, str]]:
    """On a fenced map, every body starts wholly inside the fence: a start disc (the bodies'
    centres) and the bodies on it clear the border, as do the bodies given by position."""
    width, height = world.map.width, world.map.height
    half = EDGE_THICKNESS / 2.0
    herd, robots = world.herd, world.robots
    places: list[tuple[Loc, tuple[float, float], float, str]] = []
    if herd.positions is None and herd.start is not None:
        places.append((("herd", "start", "radius"), herd.start.center, herd.start.radius, "cows"))
    places += [(("herd", "positions", i), p, 0.0, "a cow")
               for i, p in enumerate(herd.positions or [])]
    if robots.positions is None and robots.start is not None and robots.size:
        reach = robots.start.radius if robots.size > 1 else 0.0
        places.append((("robots", "start", "radius"), robots.start.center, reach, "robots"))
    places += [(("robots", "positions", i), p, 0.0, "a robot")
               for i, p in enumerate(robots.positions or [])]
    for loc, (x, y), reach, bodies in places:
        body = herd.radius if bodies in ("cows", "a cow") else robots.radius
        gap = min(x, width - x, y, height - y) - reach - body - half
        if 0.0 <= x <= width and 0.0 <= y <= height and gap < 0.0:
            where = f"a disc of {reach:g} m about ({x:g}, {y:g})" if reach else f"({x:g}, {y:g})"
            yield loc, (f"{where} puts {bodies} across the fenced border of the {width:g} x "
                        f"{height:g} map (map.edge: fence); keep them {-gap:.3g} m farther in")


def _danger_names(world: World) -> Iterator[tuple[Loc, str]]:
    seen: dict[str, int] = {}
    for i, region in enumerate(world.danger):
        if region.name in seen:
            yield (("danger", i, "name"),
                   f"{show(region.name)} is already the name of danger[{seen[region.name]}]")
        seen[region.name] = i


def _recorded_cows(world: World) -> Iterator[tuple[Loc, str]]:
    subset = world.output.record_cows
    if subset != "all" and subset.first is not None and subset.first > world.herd.size:
        yield (("output", "record_cows", "first"),
               f"{subset.first} is more than the herd's {world.herd.size} cows")


def _robots_and_terrain(world: World) -> Iterator[tuple[Loc, str]]:
    """A unicycle's per-robot headings match the robots; terrain names are unique and its
    slowing of cows leaves a damping in [0, 1)."""
    heading = world.robots.unicycle.heading
    if isinstance(heading, list) and len(heading) != world.robots.size:
        yield (("robots", "unicycle", "heading"),
               f"has {len(heading)} entries for {world.robots.size} robots (give one number "
               "for all, or one per robot)")
    damping = world.herd.model.damping
    seen: dict[str, int] = {}
    for i, region in enumerate(world.terrain):
        if region.name in seen:
            yield (("terrain", i, "name"),
                   f"{show(region.name)} is already the name of terrain[{seen[region.name]}]")
        seen[region.name] = i
        if region.cow_speed_factor < 1.0 and region.cow_speed_factor <= 1.0 - damping:
            yield (("terrain", i, "cow_speed_factor"),
                   f"must be > 1 - herd.model.damping = {1.0 - damping:.4g} (slower would need "
                   "a negative damping)")
