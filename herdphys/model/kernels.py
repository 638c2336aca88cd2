"""Compiled kernels that cost nothing until a run needs them.

Every hot loop of herdphys is a plain Python function over numpy arrays, decorated with
:func:`njit`. Importing herdphys never imports numba: a kernel runs as plain Python (the same
operations in the same order, so the same bits) until :func:`compile_kernels` is called. That
imports numba, wraps every kernel in ``numba.njit(cache=True)`` and rebinds the kernels' names in
every herdphys module that holds one, so that compiled kernels call compiled kernels.

Why: numba costs a good part of a second before the first compiled step (importing it,
setting up its compiler, loading the first cached kernel), more than numpy, pymunk and yaml
take to import. ``check`` and short runs never need it; a long run gains far more than it pays
(what each command pays at start-up: docs/speed.md, "Start-up", from
tools/benchmarks/bench_startup.py).
:func:`compile_if_worth_it` decides from the work a run will do (see ``INTERPRETED_BUDGET``).
``HERDPHYS_JIT=always`` or ``never`` overrides the choice (tests and benchmarks).
"""

from __future__ import annotations

import functools
import os
import sys
import time
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])

INTERPRETED_BUDGET = 0.25
"""Seconds of plain-Python kernel work a run may cost before compiling pays (numba's start-up,
above, costs more than that, and compiled kernels then run far faster)."""
PAIR_COST = 1.5e-6
"""Seconds a plain-Python kernel spends per body pair per step (herd force, measured)."""
STEP_COST = 2e-4
"""Seconds of plain-Python kernel work per step besides the pairs (measured, 30 cows)."""

_registry: list[LazyKernel] = []
_compiled = False


class LazyKernel:
    """A kernel: its Python function until :func:`compile_kernels`, then numba's dispatcher."""

    def __init__(self, fn: Callable[..., Any], parallel: bool = False) -> None:
        functools.update_wrapper(self, fn)
        self.py_func = fn
        self.parallel = parallel
        self._call: Callable[..., Any] = fn

    def __call__(self, *args: Any) -> Any:
        return self._call(*args)

    def _compile(self, numba: Any) -> Any:
        try:
            dispatcher = numba.njit(cache=True, parallel=self.parallel)(self.py_func)
        except RuntimeError:   # no file to cache it beside (python -c): compiled per process
            dispatcher = numba.njit(parallel=self.parallel)(self.py_func)
        self._call = dispatcher
        return dispatcher


def prange(*args: int) -> range:
    """``range`` in plain Python; in a ``parallel`` kernel, once compiled, numba's ``prange``
    (the name is rebound like the kernels' own)."""
    return range(*args)


_plain_prange = prange


def njit(cache: bool = True, parallel: bool = False) -> Callable[[F], F]:
    """``@njit(cache=True)``: a kernel compiled by numba once :func:`compile_kernels` ran;
    ``parallel=True`` compiles its ``prange`` loops to run on numba's threads."""

    def wrap(fn: F) -> F:
        kernel = LazyKernel(fn, parallel)
        _registry.append(kernel)
        if _compiled:
            # A module imported after the switch (a plugin, a mode's variant): bind numba's
            # dispatcher, so that its kernels calling each other are compiled calls.
            import numba

            return kernel._compile(numba)  # type: ignore[no-any-return]
        return kernel  # type: ignore[return-value]

    return wrap


def compiled() -> bool:
    """Whether the kernels are numba's (True) or plain Python (False)."""
    return _compiled


COLD_COMPILE_SECONDS = 30
"""About how long numba takes to compile the kernels a run uses when its cache is empty (a
fresh install): 30 s for check-controller on a 2-core machine; later runs load them from the
cache in well under a second."""


class CompileNotice:
    """Says once, on stderr, that numba is compiling: the first run after an install pauses
    for about a minute, and a silent pause looks like a hang, in a terminal or in a log file
    alike. numba signals ``numba:compile`` only on a cache miss, so a warm cache says nothing."""

    def __init__(self, stream: Any = None) -> None:
        self.stream = stream
        self.said = False

    def say(self) -> None:
        if self.said:
            return
        self.said = True
        stream = self.stream if self.stream is not None else sys.stderr
        stream.write(f"compiling kernels once (about {COLD_COMPILE_SECONDS} s; later runs "
                     "load them from the cache)\n")
        stream.flush()


class CompileClock:
    """The seconds numba has spent compiling in this process, so that a run's speed can leave
    them out. A kernel that calls another compiles the callee inside its own compile: only the
    outermost compile is timed."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._depth = 0
        self._since = 0.0

    def start(self) -> None:
        if self._depth == 0:
            self._since = time.perf_counter()
        self._depth += 1

    def end(self) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._since


_clock = CompileClock()


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels so far (0 until numba compiles)."""
    return _clock.seconds


def _listen_for_compiles(notice: CompileNotice, clock: CompileClock) -> None:
    from numba.core import event

    class Listener(event.Listener):   # type: ignore[misc]
        def on_start(self, data: Any) -> None:
            clock.start()
            notice.say()

        def on_end(self, data: Any) -> None:
            clock.end()

    event.register("numba:compile", Listener())


def compile_kernels() -> None:
    """Import numba and swap every kernel for its compiled dispatcher (once per process)."""
    global _compiled
    if _compiled:
        return
    import numba

    _listen_for_compiles(CompileNotice(), _clock)

    swap: dict[int, Any] = {id(k): k._compile(numba) for k in _registry}
    plain_prange = _plain_prange
    # Wherever a kernel's name is bound (its own module, and modules that imported it), bind
    # the dispatcher: numba resolves a callee from the caller's module globals.
    for module in list(sys.modules.values()):
        namespace = getattr(module, "__dict__", None)
        if not isinstance(namespace, dict):
            continue
        for attr, value in list(namespace.items()):
            if type(value) is LazyKernel and id(value) in swap:
                namespace[attr] = swap[id(value)]
            elif value is plain_prange:
                namespace[attr] = numba.prange
    _compiled = True


def compile_if_worth_it(steps: int, bodies: int, substeps: int = 1) -> None:
    """Compile the kernels unless a run of ``steps`` steps with ``bodies`` bodies would cost
    less than ``INTERPRETED_BUDGET`` seconds in plain Python."""
    choice = os.environ.get("HERDPHYS_JIT", "auto")
    if choice == "never":
        return
    work = steps * (STEP_COST * substeps + PAIR_COST * bodies * bodies / 2.0)
    if choice == "always" or work > INTERPRETED_BUDGET:
        compile_kernels()
