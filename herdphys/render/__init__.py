"""Pictures of runs: frames, videos, the live window and the paper's figures.

Everything here draws from recorded arrays (a run folder's ``trajectory.npz`` or the rows a
running simulation hands its observers) and the resolved world, never from the pymunk space, so
a saved run renders to the same frames as the run that made it. The simulation core never
imports this package's drawing modules; this ``__init__`` and :mod:`herdphys.render.options`
import neither pygame nor matplotlib, so the ``run`` command can take rendering options cheaply.
"""

from __future__ import annotations

import os


def use_dummy_drivers() -> None:
    """Make SDL draw into nothing (no display, no sound card): call before importing pygame."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
