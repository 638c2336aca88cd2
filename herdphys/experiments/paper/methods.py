"""The paper's three controllers as setups on its map: which world file, which overrides.

One list, shared by ``herdphys paper`` (its study table) and
``tools/studies/methods_table.py``, so the two compare the same runs. World files are named
relative to the folder of the worlds that ship with herdphys (:func:`worlds_folder`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from herdphys.schema.errors import UsageError
from herdphys.schema.paths import shipped_worlds
from herdphys.schema.world import MODE_HAS_CONTACTS

FIXED_GAIN = "paper-fixed-gain.yaml"
ADAPTIVE_GAIN = "paper-adaptive-gain.yaml"
FIELD_A = "paper-potential-field.yaml"
FIELD_WEST = "paper-potential-field-west.yaml"
FENCED_LANE = "paper-fenced-lane.yaml"
CALIBRATION = "calibration.yaml"
PAPER_WORLDS = (FIXED_GAIN, ADAPTIVE_GAIN, FIELD_A, FIELD_WEST, FENCED_LANE, CALIBRATION)
MODES = ("paper", "contact")


@dataclass(frozen=True)
class Setup:
    """A labelled world file with overrides: one row of a methods table."""

    label: str
    world: str
    overrides: tuple[str, ...] = ()


METHODS = (
    Setup("Method 1, k_L = 3", FIXED_GAIN),
    Setup("Method 1, k_L = 10", FIXED_GAIN, ("controller.k_L=10",)),
    Setup("Method 2, alpha = 10", ADAPTIVE_GAIN),
    Setup("Method 3, from A", FIELD_A),
    Setup("Method 3, from west", FIELD_WEST),
)
SWEEP_GAINS = (3, 5, 8, 10, 15, 20)


def sweep_setups(gains: tuple[float, ...] = SWEEP_GAINS) -> list[Setup]:
    """Method 1 at each k_L, then Method 2 at each alpha (the same numbers)."""
    rows = [Setup(f"Method 1, k_L = {k:g}", FIXED_GAIN, (f"controller.k_L={k:g}",))
            for k in gains]
    rows += [Setup(f"Method 2, alpha = {a:g}", ADAPTIVE_GAIN, (f"controller.alpha={a:g}",))
             for a in gains]
    return rows


def collisions_override(mode: str) -> str:
    """The ``--set`` that puts a world in ``mode`` (paper: point masses; contact: bodies)."""
    if mode not in MODES:
        raise ValueError(f"mode {mode!r}: expected one of {MODES}")
    return f"physics.collisions={'true' if MODE_HAS_CONTACTS[mode] else 'false'}"


def with_mode(setup: Setup, mode: str) -> Setup:
    """The setup in one mode, its label saying which."""
    return Setup(f"{setup.label} ({mode})", setup.world,
                 (*setup.overrides, collisions_override(mode)))


def worlds_folder(given: str | Path | None = None, names: tuple[str, ...] | None = None
                  ) -> Path:
    """The folder of the paper's world files (or of ``names``): ``given``, else the worlds
    that ship with herdphys (the repository's ``worlds/``, installed as ``herdphys.worlds``),
    from any folder.

    A folder without the paper's worlds is a one-line usage error.
    """
    names = names or PAPER_WORLDS
    if given is None:
        folder = shipped_worlds()
        missing = [name for name in names if not (folder / name).is_file()]
        if missing:
            raise UsageError(f"the paper's world files are not installed ({folder} has no "
                             f"{missing[0]}); reinstall herdphys, or give --worlds DIR")
        return folder
    folder = Path(given)
    missing = [name for name in names if not (folder / name).is_file()]
    if missing:
        raise UsageError(f"--worlds {folder}: no {missing[0]} there (the paper's world files "
                         "are in the repository's worlds/ folder)")
    return folder
