"""The simulation: one world, one seed, one random generator, a fixed step order.

Building a :class:`Simulation` places the bodies (the generator's first use), builds the map's
geometry once (:class:`~herdphys.model.mapgeometry.MapGeometry`), and then three parts chosen
from the world, each once: the regime, which builds the pymunk space and steps it
(:mod:`herdphys.engine.regime`: the paper's point masses or rigid bodies), the ground
(:mod:`herdphys.engine.ground`: terrain) and the robots' dynamics
(:mod:`herdphys.engine.dynamics`: holonomic, unicycle or a plugin's); then the herd model
(:mod:`herdphys.model.herd_models`: the paper's Schwager model or a plugin's), the controller
with its layers, and observes the start.

Each :meth:`Simulation.step`, in this order:

1. the controller (and its layers, in order) turns the state into robot velocity commands; the
   state it reads is the end of the step before, with what that step sensed (contacts, blocked
   robots, fences near each robot: :mod:`herdphys.model.state`); the commands of a controller
   that keeps its robots on the map (``keeps_robots_on_map``: the paper's methods) are then
   cut where they would send a robot beyond the map's edge
   (:func:`herdphys.model.mapedge.keep_on_map`);
2. the herd model's force on every cow (Schwager's ``F_i = (1/m) sum_j f_ij + w_i``, over
   all other cows and all robots: robots are socially integrated, cows feel them as herd
   members, unless ``herd.robots_as`` makes them threats; with the step's noise), scaled so
   that the step's substeps add ``F dt / mass`` to each velocity (a steering model, such as
   Strömbom's, sets the velocity it wants instead: :mod:`herdphys.model.herd_models`); the
   same pass measures the closest pair of cows; with ``time.order: robots_first`` the herd
   sees each robot where its command takes it this step (:meth:`Simulation.herd_forces`);
3. the ground adds the terrain's damping to the cows on it and finds each robot's share of
   its top speed;
4. the regime moves every body one ``dt``: the dynamics turns the commands into robot
   velocities (paper mode) or bounded robot forces (contact mode); forces are written to
   pymunk in bulk, and ``Space.step(dt / substeps)`` runs ``substeps`` times, forces rewritten
   before each; then the regime reads the new state back in bulk and senses: contacts,
   blocked robots, fences;
5. the metrics observe the new state (herd centre, path, danger regions, goal, contact
   events) in one compiled call, which also ends the run on a state that is not physical
   (a pen goal's or a ``goal.until: {cows: F}`` end rule is then asked of the goal,
   :mod:`herdphys.model.goal`);
   then every registered reporter that observes steps (a plugin's) sees it
   (:mod:`herdphys.engine.run_metrics`);
6. in a mixed herd that switches (``herd.robots_as: {mixed: ...}``), each cow changes its
   role with the switching probability, for the next step (:mod:`herdphys.model.perception`).

Paper mode (``physics.collisions: false``) is the paper's point-mass model; see
:mod:`herdphys.engine.physics` for why the pymunk step is its difference equation.
"""

from __future__ import annotations

import traceback
from pathlib import Path

import numpy as np

from herdphys import controllers
from herdphys.controllers.base import Context, ContractBroken, Controller, Layer
from herdphys.engine.contacts import ContactSensor
from herdphys.engine.dynamics import Dynamics, dynamics_class
from herdphys.engine.ground import Ground
from herdphys.engine.metrics import OK, observe
from herdphys.engine.physics import substep_force_scale
from herdphys.engine.regime import Regime, regime_class
from herdphys.engine.run_metrics import Metrics
from herdphys.engine.substeps import substeps
from herdphys.model import kernels
from herdphys.model.closest_pair import closest_distance
from herdphys.model.herd_models import HerdModel, build_herd_model
from herdphys.model.mapedge import keep_on_map
from herdphys.model.mapgeometry import MapGeometry
from herdphys.model.perception import Perception
from herdphys.model.placement import herd_start, robots_start
from herdphys.model.robots import Formation
from herdphys.model.state import SimState
from herdphys.schema.errors import ControllerContractError, ControllerError, SimulationError
from herdphys.schema.world import World

CONTROLLER_STREAM = 1
"""The controllers' generator is the world seed's child stream 1 (placement and the herd's
noise use the seed's own stream), so a controller drawing numbers never changes the herd."""


class Simulation:
    """A world brought to life. ``Simulation(world)`` is ready to :meth:`step`.

    ``jit``: compile the kernels with numba (True), run them as plain Python (False), or
    decide from the work the world's duration asks for (None, see :mod:`herdphys.model.kernels`).
    """

    def __init__(self, world: World, source: str = "<world>", jit: bool | None = None
                 ) -> None:
        self.world = world
        self.rng = np.random.default_rng(world.seed)
        cows0 = herd_start(world.herd, self.rng, source)
        robots0 = robots_start(world.robots)
        m, n = len(cows0), len(robots0)
        self.m, self.n = m, n
        if jit is None:
            kernels.compile_if_worth_it(world.max_steps, m + n, substeps(world))
        elif jit:
            kernels.compile_kernels()
        self.dt = world.time.dt
        self.geometry = MapGeometry.from_world(world)
        self.regime: Regime = regime_class(world)(world, cows0, robots0, self.geometry,
                                                  substeps(world))
        self.space = self.regime.space
        self.ground = Ground(world, n, self.regime.substeps)
        self._on_terrain = self.ground.has_terrain
        self.dynamics: Dynamics = dynamics_class(world.robots.dynamics)(
            world, self.regime, self.ground)
        self.state = SimState(m, n, self.geometry)
        self.regime.attach(self.state)
        self.dynamics.attach(self.state)

        model = world.herd.model
        self.theta1, self.theta2 = model.theta1, model.theta2
        self.substep_scale = substep_force_scale(model.damping, self.regime.substeps)
        """What the herd force is multiplied by so that the substeps add it whole."""
        self.perception = Perception(world)
        """How each cow perceives the robots (``herd.robots_as``): the herd model's and the
        welfare metrics'."""
        self.herd_model: HerdModel = build_herd_model(world, self.rng, self.substep_scale,
                                                      self.perception, self.regime.substeps)
        self.commands = np.zeros((n, 2))
        self.forces = np.zeros((m + n, 2))
        self._cow_forces = self.forces[:m]
        self._robots_first = world.time.order == "robots_first"
        self._robots_then = np.zeros((n, 2))

        self.formation = Formation(world.robots.formation, robots0, self.theta1, self.theta2,
                                   self.dt)
        self.context = Context(world, self.geometry, self.formation, self.regime.has_contacts,
                               np.random.default_rng(np.random.SeedSequence(
                                   world.seed, spawn_key=(CONTROLLER_STREAM,))))
        self.controller: Controller = controllers.build(world, self.context)
        self._on_map = self.controller.keeps_robots_on_map
        """Whether the robots' commands are cut at the map's edge (the paper's methods)."""
        sensor = self.sensor
        self.metrics = Metrics(world, self.state, self.controller.telemetry,
                               self.controller.telemetry_names, self.formation,
                               sensor.events if sensor is not None else None,
                               self.regime.has_contacts, self.perception,
                               type(self.herd_model).walking_speed(world))
        self.state.herd_center = self.metrics.center

        self.regime.read(self.state)
        self.dynamics.read(self.state)
        status = observe(*self.metrics.kernel_args)
        if status < OK:
            raise self.metrics.fault(status)
        self._roles_switch = self.perception.switches
        goal = self.geometry.goal
        self._goal_rule = goal if goal is not None and not goal.observed_by_kernel else None
        """The goal whose end rule (a pen, or ``goal.until: {cows: F}``) is asked after each
        step; None where the compiled observe checks it (a disc and the herd centre)."""
        self.goal_reached = False
        if status != OK or self._goal_met():
            self._reach_goal()
        # The start is observed (herd centre, who is inside which region) but not counted.
        self.metrics.start()
        self._call_controller("reset", self.controller.reset, self.state)

    @property
    def step_count(self) -> int:
        return self.state.step

    @property
    def t(self) -> float:
        return self.state.t

    def step(self) -> None:
        """Advance one ``dt`` (see the module's docs for the order). Raises SimulationError
        (a :class:`~herdphys.schema.errors.ControllerError` if the controller raised) when the run
        cannot go on."""
        state = self.state
        commands = self.commands
        commands.fill(np.nan)        # so that a command left unfilled is seen, not run as 0
        try:
            returned = self.controller.command(state, commands)  # type: ignore[func-returns-value]
        except Exception as exc:
            raise self._controller_error("command", exc) from exc
        first = commands.item(0) if len(commands) else 0.0
        if returned is not None or first != first:
            self._check_commands(returned)
        if self._on_map:
            keep_on_map(state.robots, commands, self.geometry.width, self.geometry.height,
                        self.dt)
        forces = self.forces
        metrics = self.metrics
        closest = self.herd_forces(state)
        if closest < metrics.min_cow_distance:   # Metrics.see_closest_cows, inlined: hot
            metrics.min_cow_distance = closest
        if self._on_terrain:
            self.ground.apply(state, forces)
        self.regime.advance(state, self.dynamics, self.commands, forces)
        state.step += 1
        state.t = state.step * self.dt
        status = observe(*metrics.kernel_args)
        if status != OK:
            if status < OK:
                if np.isnan(commands).any():   # the fault began as a NaN command
                    self._check_commands(None, state.step - 1)
                raise metrics.fault(status)
            self._reach_goal()
        elif self._goal_rule is not None and self._goal_met():
            self._reach_goal()
        metrics.see_herd(state.step, state.cows)
        if metrics.watchers:
            metrics.watch()
        if self._roles_switch:
            self.perception.switch()

    def herd_forces(self, state: SimState) -> float:
        """The herd model's forces for this step, and the closest cow distance. With
        ``time.order: robots_first`` the model reads each robot at its position plus its
        command times ``dt`` (where the step takes it in paper mode; the state is put back
        after), so a cow reacts to where the robot goes, not where it was."""
        if not self._robots_first:
            return self.herd_model.applied_forces(state, self._cow_forces)
        robots, then = state.robots, self._robots_then
        then[:] = robots
        robots += self.dt * self.commands
        try:
            return self.herd_model.applied_forces(state, self._cow_forces)
        finally:
            robots[:] = then

    def finish(self) -> None:
        """Include the last state in ``min_cow_distance`` (forces only saw the earlier ones)."""
        self.metrics.see_closest_cows(closest_distance(self.state.cows))

    @property
    def sensor(self) -> ContactSensor | None:
        """The contact sensor (contact mode), whose events the metrics sum."""
        return self.regime.sensor

    def _goal_met(self) -> bool:
        rule = self._goal_rule
        return rule is not None and rule.reached(self.state.cows, self.metrics.center)

    def _reach_goal(self) -> None:
        if not self.goal_reached:
            self.goal_reached = True
            self.metrics.reach_goal(self.state.t)

    def _check_commands(self, returned: object, step: int | None = None) -> None:
        """After a command that returned a value or left NaN in ``commands`` (the prefill, or
        its own arithmetic): a fault naming what ``command()`` must do."""
        name = self.world.controller.stack_name
        step = self.state.step if step is None else step
        unfilled = np.isnan(self.commands).any(axis=1)
        if returned is not None and unfilled.all():
            raise ControllerContractError(
                step, name, f"command() returned a {type(returned).__name__} but "
                "left out unfilled; it must fill out (n, 2) in place (out[:] = ...), not "
                "return it")
        if unfilled.all():
            raise ControllerContractError(
                step, name, "command() left out unfilled; it must write every "
                f"robot's velocity into out, shape {self.commands.shape}, in place")
        if unfilled.any():
            robots = ", ".join(str(i) for i in np.flatnonzero(unfilled)[:5])
            raise ControllerContractError(
                step, name, f"command() left robot {robots}'s command NaN (unfilled, or "
                "computed as NaN); it must write every robot's finite velocity into out")

    def _controller_error(self, what: str, exc: Exception) -> SimulationError:
        name = self.world.controller.stack_name
        if isinstance(exc, ContractBroken):
            return ControllerContractError(self.state.step, name, str(exc))
        layer = getattr(self.controller, "raised_in", None)
        if isinstance(layer, Layer):
            name, what = f"{name}' layer '{layer.spec.name}", "adjust"
        return ControllerError(self.state.step, name, what, exc, users_traceback(exc))

    def _call_controller(self, what: str, fn: object, *args: object) -> None:
        try:
            fn(*args)  # type: ignore[operator]
        except Exception as exc:
            raise self._controller_error(what, exc) from exc


_HERDPHYS = str(Path(__file__).resolve().parents[1])


def users_traceback(exc: BaseException) -> str:
    """The traceback of an exception a controller raised, from the first frame outside
    herdphys (the user's own code); the whole one if every frame is herdphys's."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None and str(
            Path(tb.tb_frame.f_code.co_filename).resolve()).startswith(_HERDPHYS):
        tb = tb.tb_next
    if tb is not None and str(Path(tb.tb_frame.f_code.co_filename).resolve()).startswith(
            _HERDPHYS):
        tb = exc.__traceback__
    return "".join(traceback.format_exception(type(exc), exc, tb))
