"""Running a world to its end: the loop and the run folder.

A run ends when the goal's end rule is met (``end_reason: goal``: by default the herd centre
entered the goal; ``goal.until: {cows: F}``, that share of the cows is in it), at ``time.duration``
(``duration``), on Ctrl-C (``interrupted``), when an observer such as the live window asks to
stop (``stopped``), or on a simulation fault (``fault``). In every case the run folder gets what
was recorded; ``complete`` is true only for the first two. :mod:`herdphys.run.contract` decides
which and writes the metrics' header, for this loop and the learning environments alike.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from herdphys.engine.sim import Simulation
from herdphys.io.loading import dump_world
from herdphys.io.record import Recorder, atomic_write_text, prepare_run_folder, write_json
from herdphys.model import kernels
from herdphys.run.contract import Timing, end_reason, run_metrics
from herdphys.schema.errors import SimulationError
from herdphys.schema.rows import Row
from herdphys.schema.world import World

Observer = Callable[[Row, Simulation], bool | None]
"""Called with each recorded row; returning False stops the run (``end_reason: stopped``)."""


@dataclass
class RunResult:
    metrics: dict[str, Any]
    out: Path | None
    error: SimulationError | None = None
    interrupted: bool = False
    recorder: Recorder | None = field(default=None, repr=False)
    timing: Timing | None = None

    @property
    def exit_code(self) -> int:
        if self.error is not None:
            return 1
        return 130 if self.interrupted else 0


def run_world(
    world: World,
    source: str = "<world>",
    out: Path | None = None,
    force: bool = False,
    record: bool = True,
    observers: Sequence[Observer] = (),
    progress: Callable[[int], None] | None = None,
    simulation: Simulation | None = None,
) -> RunResult:
    """Run ``world`` to its end; write the run folder if ``out`` is given.

    ``record=False`` skips the trajectory (metrics only, for sweeps). ``progress`` is called
    with the number of steps done, every few hundred steps. ``simulation`` is the world's
    simulation, if it is built already (to wrap its controller, say).
    """
    # Building may still reject the world (say, a crowded start).
    sim = simulation if simulation is not None else Simulation(world, source)
    if out is not None:
        prepare_run_folder(out, force)
        atomic_write_text(out / "world.yaml", dump_world(world))
    recorder = Recorder(sim) if (record or observers) else None
    max_steps = world.max_steps
    every = world.output.record_every
    error: SimulationError | None = None
    interrupted = stopped = False

    def notify() -> bool:
        assert recorder is not None
        row = recorder.record()
        return all(obs(row, sim) is not False for obs in observers)

    start, compiled_before = time.perf_counter(), kernels.compile_seconds()
    warm: tuple[float, int, float] | None = None
    """When the first step ended, at which step, and the compiling done by then: the first
    step pays for loading the compiled kernels, which steps_per_second leaves out, as it leaves
    out any compiling after it."""
    try:
        # A state that stops being physical is the step's own check to judge (a fault, one
        # line); numpy's float warnings on the way there would print lines of their own, and
        # only when the kernels run as plain Python (compiled, they never warn).
        with np.errstate(all="ignore"):
            stopped = recorder is not None and not notify()
            step = sim.step
            while not stopped and not sim.goal_reached and sim.state.step < max_steps:
                step()
                n = sim.state.step
                if warm is None:
                    warm = (time.perf_counter(), n, kernels.compile_seconds())
                if recorder is not None and n % every == 0 and not notify():
                    stopped = True
                if progress is not None and n % 256 == 0:
                    progress(n)
    except KeyboardInterrupt:
        interrupted = True
    except SimulationError as exc:
        error = exc
    end, compiling = time.perf_counter(), kernels.compile_seconds() - compiled_before
    timing = (Timing(end - start, end - warm[0], sim.state.step - warm[1], compiling,
                     compiling + compiled_before - warm[2])
              if warm is not None else Timing(end - start, compiling=compiling))
    if progress is not None:
        progress(sim.state.step)

    if error is None:
        sim.finish()
    if recorder is not None and error is None and recorder.last_step != sim.state.step:
        row = recorder.record()
        for obs in observers:
            obs(row, sim)
    metrics = run_metrics(sim, end_reason(sim, error, interrupted, stopped), error, timing)
    if out is not None:
        if recorder is not None:
            recorder.save(out / "trajectory.npz")
            recorder.save_events(out / "events.npz")
        write_json(out / "metrics.json", metrics)
    return RunResult(metrics, out, error, interrupted, recorder, timing)
