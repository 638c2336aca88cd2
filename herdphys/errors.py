"""The errors herdphys raises on purpose.

Every error a user can cause is a :class:`HerdphysError`; the command line turns it into one line
on stderr and an exit code, so nothing a user does by mistake ends in a traceback.
"""

from __future__ import annotations


class HerdphysError(Exception):
    """Root of the errors the command line reports as one line."""

    exit_code = 2


class UsageError(HerdphysError):
    """A bad command-line argument or an output folder that may not be written."""


class WorldError(HerdphysError):
    """A world file that cannot be loaded: names the file and the dotted key path."""

    def __init__(self, source: str, key: str | None, message: str) -> None:
        self.source = source
        self.key = key
        self.message = message
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {message}")


class SimulationError(HerdphysError):
    """The simulation reached a state it cannot go on from (such as a non-finite position)."""

    exit_code = 1

    def __init__(self, step: int, message: str) -> None:
        self.step = step
        self.message = message
        super().__init__(f"simulation fault at step {step}: {message}")


class ControllerError(SimulationError):
    """A controller or layer raised during a run: a fault, reported with its traceback (the
    code that raised is usually the user's own)."""

    def __init__(self, step: int, controller: str, during: str, error: BaseException,
                 traceback_text: str) -> None:
        self.controller = controller
        self.during = during
        self.error = error
        self.traceback_text = traceback_text
        super().__init__(step, f"controller '{controller}' raised in {during}(): "
                               f"{type(error).__name__}: {error}")
