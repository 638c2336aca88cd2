"""The run contract: how a run ended, and the ``metrics.json`` it reports.

One place for both, used by the command line's run (:func:`herdphys.run.run_world`) and by the
learning environments (:class:`herdphys.envs.episode.Episode`), so that an episode's
``info["metrics"]`` and a run folder's ``metrics.json`` never disagree.

``end_reason``, first that holds: ``fault`` (a simulation fault), ``interrupted`` (Ctrl-C),
``stopped`` (an observer such as the live window asked to stop, even at the step the herd
reached the goal), ``goal`` (the goal's end rule was met: by default the herd centre entered
the goal, ``goal.until``), ``duration`` (the run reached
``time.duration``), else ``running`` (an episode not over yet). ``complete`` is true for
``goal`` and ``duration`` only.

``metrics.json``: the run's header (world, method, mode, seed, cows, robots), every metric in
order (:meth:`herdphys.engine.run_metrics.Metrics.results`), the loop's timing (a run of the
command line; an environment's episode has none), then ``complete``, ``end_reason``, ``error``
and ``herdphys_version``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from herdphys.engine.sim import Simulation
from herdphys.schema.errors import SimulationError
from herdphys.schema.version import __version__

FAULT = "fault"
INTERRUPTED = "interrupted"
STOPPED = "stopped"
GOAL = "goal"
DURATION = "duration"
RUNNING = "running"
COMPLETE = frozenset({GOAL, DURATION})
"""The end reasons of a finished run."""


def end_reason(sim: Simulation, error: SimulationError | None = None,
               interrupted: bool = False, stopped: bool = False) -> str:
    """How the run of ``sim`` ended, or that it has not (see the module's docs)."""
    if error is not None:
        return FAULT
    if interrupted:
        return INTERRUPTED
    if stopped:
        return STOPPED
    if sim.goal_reached:
        return GOAL
    if sim.state.step >= sim.world.max_steps:
        return DURATION
    return RUNNING


@dataclass(frozen=True)
class Timing:
    """The loop's wall time, the part after its first step (which loads the compiled kernels),
    and the seconds numba spent compiling in the loop (a cold cache: the first run after an
    install). ``steps_per_second`` is measured on the part after the first step when it has
    steps, less the compiling in that part: the speed of the run, not of the compiler."""

    wall: float
    seconds_after_first: float = 0.0
    steps_after_first: int = 0
    compiling: float = 0.0
    compiling_after_first: float = 0.0

    def steps_per_second(self, steps: int) -> float | None:
        seconds, counted = ((self.seconds_after_first - self.compiling_after_first,
                             self.steps_after_first)
                            if self.steps_after_first > 0 else (self.wall - self.compiling, steps))
        return counted / seconds if seconds > 0 else None


def run_metrics(sim: Simulation, reason: str, error: SimulationError | None = None,
                timing: Timing | None = None) -> dict[str, Any]:
    """``metrics.json`` of the run of ``sim``, ended for ``reason`` (see the module's docs)."""
    world = sim.world
    out: dict[str, Any] = {
        "world": world.name,
        "method": world.controller.method,
        "mode": world.mode,
        "seed": world.seed,
        "cows": sim.m,
        "robots": sim.n,
        **sim.metrics.results(),
    }
    if timing is not None:
        out["wall_time_s"] = timing.wall
        out["steps_per_second"] = timing.steps_per_second(sim.state.step)
    out["complete"] = reason in COMPLETE
    out["end_reason"] = reason
    out["error"] = str(error) if error else None
    out["herdphys_version"] = __version__
    return out
