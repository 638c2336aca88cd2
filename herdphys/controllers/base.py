"""The controller interface, the collision-aware layer interface, and their registries.

A **controller** turns the state into every robot's velocity command, each step. Most decide
only the overall leader's velocity (:meth:`Controller.leader_velocity`) and let the formation
move the followers; one that wants all robots overrides :meth:`Controller.command`. A **layer**
(:class:`Layer`) adjusts the commands of whatever method it is stacked on
(``controller.collision_aware: [gentle, ...]`` in a world file), in order.

Both are built once per run with a :class:`Context` (the world, the map's built geometry, the
formation, whether bodies touch) and may keep state between steps. Each step they read the
:class:`~herdphys.model.state.SimState` (positions, velocities, contacts, commands and achieved
velocities, fences near each robot); they must not write into it.

To add one, subclass the spec (its parameters, with ``method: Literal["name"]`` or
``name: Literal["name"]``) and the class, and register them; a name registered twice is an
error::

    class WanderSpec(ControllerSpec):
        method: Literal["wander"] = "wander"
        speed: Positive = 0.1

    class Wander(Controller):
        def leader_velocity(self, state):
            return (self.spec.speed, 0.0)

    register(WanderSpec, Wander)

World files can then say ``controller: {method: wander, speed: 0.2}``; see docs/controllers.md
for plugins (files, modules and installed packages).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, get_args

import numpy as np

from herdphys.schema.registry import RegistrationError, Registry
from herdphys.schema.rows import Telemetry
from herdphys.schema.world import ControllerSpec, LayerSpec, World

if TYPE_CHECKING:
    from herdphys.model.mapgeometry import MapGeometry
    from herdphys.model.robots import Formation
    from herdphys.model.state import SimState


@dataclass(frozen=True)
class Context:
    """What a controller or layer is built with."""

    world: World
    geometry: MapGeometry
    """The map's built geometry (path, regions, fences, goal): the simulation's own."""
    formation: Formation
    """How followers move when only the leader is commanded, and where their slots are."""
    has_contacts: bool
    """Whether bodies touch (contact mode): contacts and blocked robots can occur."""
    rng: np.random.Generator
    """The controllers' own random generator, derived from the world's seed (never use
    Python's or numpy's global one: a run must repeat bit for bit)."""

    @property
    def dt(self) -> float:
        return self.world.time.dt


class _Built:
    """What controllers and layers share: built once with a :class:`Context`, with telemetry."""

    telemetry_names: tuple[str, ...] = ()
    """The per-step values, in the order of ``self.telemetry``: names, or :class:`Telemetry`
    declarations with a unit and labels."""

    def __init__(self, spec: Any, context: Context) -> None:
        self.spec = spec
        self.context = context
        self.world = context.world
        self.geometry = context.geometry
        self.formation = context.formation
        self.dt = context.dt
        self.telemetry = np.zeros(len(self.telemetry_names))

    def reset(self, state: SimState) -> None:
        """Called once with the initial state, before the first step."""


class Controller(_Built):
    """Turns the state into every robot's velocity command (see the module's docs).

    ``telemetry_names`` lists per-step values (the gain, say) the controller writes into
    ``self.telemetry`` each step; they are recorded in the trajectory and averaged in the
    metrics as ``mean_<name>``. Declare each as a :class:`~herdphys.schema.rows.Telemetry`
    (``Telemetry("s_min", unit="m")``) to give it a unit and labels, which the frame's panel
    and the plots show; a plain name has none.
    """

    keeps_robots_on_map: bool = False
    """Whether the simulation cuts this controller's commands (after its layers) so that no
    robot is sent beyond the map's edge (:func:`herdphys.model.mapedge.keep_on_map`). The
    paper's three methods and ``hold`` do, and ``collect_drive`` and ``lead_herd`` with their
    ``edge`` on (their aims keep the herd off the edge, so a robot held on the map does not
    lose it: docs/shepherding.md); a plugin's commands are its own unless it says so. Read once,
    when the simulation is built."""

    def way_on(self, state: SimState) -> np.ndarray | None:
        """The unit direction in which the method leads the herd on from the leader's place
        this step, or None where it has none (a method that chooses afresh each step where
        to go, or a way that has ended). Layers read it to lead on ahead of cows that walk
        after the leader (``unblock``'s ``keep_ahead``); Methods 1 and 2 give their path's
        direction at the leader, Method 3 its field's direction at the herd centre."""
        return None

    def leader_velocity(self, state: SimState) -> tuple[float, float]:
        """The leader's velocity command for this step (m/s)."""
        raise NotImplementedError(f"{type(self).__name__} must define leader_velocity or "
                                  "command")

    def command(self, state: SimState, out: np.ndarray) -> None:
        """Every robot's velocity command into ``out`` (n, 2): the leader's, then the
        formation's. Override it to command all robots yourself: fill ``out`` in place (it
        holds NaN until you do; a command left NaN is a fault)."""
        velocity = self.leader_velocity(state)
        try:
            ux, uy = velocity
            ux, uy = float(ux), float(uy)
        except (TypeError, ValueError):
            raise ContractBroken(f"leader_velocity() must return two numbers (vx, vy) in m/s; "
                                 f"it returned {_what_it_is(velocity)}") from None
        self.formation.commands(state.robots, ux, uy, out)


class ContractBroken(Exception):
    """A controller or layer broke the interface without raising itself (a velocity of the
    wrong shape): the engine reports it as a fault that says what was expected."""


def _what_it_is(value: Any) -> str:
    """How a message names a value that is not two numbers."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, list | tuple):
        kind = type(value).__name__
        return repr(value) if len(value) == 2 else f"a {kind} of {len(value)} values"
    return f"a {type(value).__name__}"


class Layer(_Built):
    """A collision-aware layer: adjusts, in place, the commands of the method below it.

    Like a controller it is built with a :class:`Context`, may keep state, and may expose
    ``telemetry_names`` (recorded as ``<layer name>_<value name>``).
    """

    method: Controller | None = None
    """The method the layer is stacked on, set when the stack is built: what it declares
    (:meth:`Controller.way_on`) is the layer's to read; its commands arrive in ``adjust``."""

    goes_last: ClassVar[str] = ""
    """Why the layer belongs after every layer without this mark, if it does: what a layer
    after it could undo (``gentle``: no layer after it can speed a robot toward a cow). A
    stack that puts another layer after it runs as given, with a warning from ``check`` and
    the run (:func:`layer_order_warning`)."""

    def adjust(self, state: SimState, commands: np.ndarray) -> None:
        """Change ``commands`` (n, 2), the robot commands of the layers and method below."""
        raise NotImplementedError(f"{type(self).__name__} must define adjust(state, commands)")


class Layered(Controller):
    """A method with layers on top: the method commands, then each layer adjusts, in order."""

    def __init__(self, base: Controller, layers: list[Layer], context: Context) -> None:
        self.telemetry_names = (*base.telemetry_names, *(
            Telemetry.of(name).renamed(f"{layer.spec.name}_{name}")
            for layer in layers for name in layer.telemetry_names))
        super().__init__(base.spec, context)
        self.base = base
        self.layers = layers
        for layer in layers:
            layer.method = base
        self.keeps_robots_on_map = base.keeps_robots_on_map  # type: ignore[misc]
        self.raised_in: Layer | None = None
        """The layer whose ``adjust`` raised, if one did."""
        self._slices: list[tuple[slice, np.ndarray]] = []
        start = 0
        parts: list[Controller | Layer] = [base, *layers]
        for part in parts:
            stop = start + len(part.telemetry)
            self._slices.append((slice(start, stop), part.telemetry))
            start = stop

    def reset(self, state: SimState) -> None:
        self.base.reset(state)
        for layer in self.layers:
            layer.reset(state)

    def way_on(self, state: SimState) -> np.ndarray | None:
        return self.base.way_on(state)

    def command(self, state: SimState, out: np.ndarray) -> None:
        self.base.command(state, out)
        for layer in self.layers:
            try:
                layer.adjust(state, out)
            except Exception:
                self.raised_in = layer   # so the fault names the layer, not the stack
                raise
        for where, values in self._slices:
            self.telemetry[where] = values


CONTROLLERS: Registry[type[ControllerSpec], type[Controller]] = Registry("controller")
"""Every controller method by name. herdphys's own are registered by ``module:Class`` strings
and imported when a world first names them, so a world pays only for the methods it uses."""
LAYERS: Registry[type[LayerSpec], type[Layer]] = Registry("layer")
"""Every collision-aware layer by name, registered like :data:`CONTROLLERS`."""

DEFAULT_METHOD = "hold"
"""The method of a world without a controller section (or without ``controller.method``)."""

# herdphys's own, imported on first use (each module also registers itself when imported).
CONTROLLERS.add_lazy("hold", "herdphys.controllers.hold:HoldSpec",
                     "herdphys.controllers.hold:Hold")
CONTROLLERS.add_lazy("fixed_gain", "herdphys.controllers.fixed_gain:FixedGainSpec",
                     "herdphys.controllers.fixed_gain:FixedGain")
CONTROLLERS.add_lazy("adaptive_gain", "herdphys.controllers.adaptive_gain:AdaptiveGainSpec",
                     "herdphys.controllers.adaptive_gain:AdaptiveGain")
CONTROLLERS.add_lazy("potential_field", "herdphys.controllers.potential_field:PotentialFieldSpec",
                     "herdphys.controllers.potential_field:PotentialField")
CONTROLLERS.add_lazy("collect_drive", "herdphys.controllers.collect_drive:CollectDriveSpec",
                     "herdphys.controllers.collect_drive:CollectDrive")
CONTROLLERS.add_lazy("lead_herd", "herdphys.controllers.lead_herd:LeadHerdSpec",
                     "herdphys.controllers.lead_herd:LeadHerd")
CONTROLLERS.add_lazy("stockman", "herdphys.controllers.stockman:StockmanSpec",
                     "herdphys.controllers.stockman:Stockman")
LAYERS.add_lazy("gentle", "herdphys.controllers.layers.gentle:GentleSpec",
                "herdphys.controllers.layers.gentle:Gentle")
LAYERS.add_lazy("unblock", "herdphys.controllers.layers.unblock:UnblockSpec",
                "herdphys.controllers.layers.unblock:Unblock")
LAYERS.add_lazy("slide", "herdphys.controllers.layers.slide:SlideSpec",
                "herdphys.controllers.layers.slide:Slide")


def layer_order_warning(names: Sequence[str]) -> str | None:
    """A warning for a stack of layers (by name, in order) in which a layer that declares it
    ``goes_last`` has a layer without that mark after it, with the order that keeps the rest
    as given; None when the order is as the layers ask (or a name is unknown: validation
    says so)."""
    found = [LAYERS.get(name) for name in names]
    if any(reg is None for reg in found):
        return None
    last = [bool(reg.build.goes_last) for reg in found if reg is not None]
    early = next((i for i, mark in enumerate(last) if mark and not all(last[i:])), None)
    if early is None:
        return None
    reason = found[early].build.goes_last  # type: ignore[union-attr]
    better = [n for n, mark in zip(names, last, strict=True) if not mark] + \
             [n for n, mark in zip(names, last, strict=True) if mark]
    return (f"controller.collision_aware: [{', '.join(names)}]: {names[early]} goes last, so "
            f"that {reason} (the layers run in the order given); [{', '.join(better)}] puts it "
            "there")


def _register(table: Registry[Any, Any], field: str, spec: type[ControllerSpec] | type[LayerSpec],
              build: type) -> None:
    annotation = spec.model_fields[field].annotation
    names = get_args(annotation)
    if len(names) != 1 or not isinstance(names[0], str):
        raise RegistrationError(f"{spec.__name__}.{field} must be Literal['<name>'] to register "
                                f"it as a {table.kind}")
    table.add(names[0], spec, build)


def register(spec: type[ControllerSpec], controller: type[Controller]) -> None:
    """Make ``spec``'s method name usable as ``controller.method`` in world files. A class
    that defines neither ``leader_velocity`` nor ``command`` is refused here, not at step 0."""
    if not (isinstance(controller, type) and issubclass(controller, Controller)):
        raise RegistrationError(f"{controller!r} must subclass Controller to register it as a "
                                "controller")
    if (controller.leader_velocity is Controller.leader_velocity
            and controller.command is Controller.command):
        raise RegistrationError(f"{controller.__name__} defines neither leader_velocity(state) "
                                "nor command(state, out); a controller needs one of them")
    _register(CONTROLLERS, "method", spec, controller)


def register_layer(spec: type[LayerSpec], layer: type[Layer]) -> None:
    """Make ``spec``'s name usable in ``controller.collision_aware`` in world files. A class
    without ``adjust`` is refused here."""
    if not (isinstance(layer, type) and issubclass(layer, Layer)):
        raise RegistrationError(f"{layer!r} must subclass Layer to register it as a layer")
    if layer.adjust is Layer.adjust:
        raise RegistrationError(f"{layer.__name__} does not define adjust(state, commands); "
                                "a layer needs it")
    _register(LAYERS, "name", spec, layer)


def method_label(method: str) -> str:
    """How tables and figures name the method registered as ``method`` (its spec's
    :attr:`~herdphys.schema.world.ControllerSpec.label`, else the name itself)."""
    return CONTROLLERS[method].spec.label or method


def build_controller(world: World, context: Context) -> Controller:
    """The world's controller with its layers, ready for :meth:`Controller.reset`."""
    spec = world.controller
    base: Controller = CONTROLLERS[spec.method].build(spec, context)
    if not spec.collision_aware:
        return base
    layers = [LAYERS[layer.name].build(layer, context) for layer in spec.collision_aware]
    return Layered(base, layers, context)
