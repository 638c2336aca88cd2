"""The one check of an ``--out`` folder, before anything runs, and its creation.

Every command that writes a folder (``run``, ``sweep``, ``compare``, ``calibrate``,
``paper``) refuses a file, and a non-empty folder unless ``--force`` or it holds the file
that marks it as the command's own (``sweep.json``, ``compare.json``: a folder to resume). It
lives here, beside the run folder, since the run folder is the lowest layer that writes one.
"""

from __future__ import annotations

from pathlib import Path

from herdphys.schema.errors import UsageError


def check_out_folder(path: Path, force: bool, marker: str | None = None) -> bool:
    """Refuse ``path`` unless it is missing, empty, ``force`` is given or it holds
    ``marker``; returns whether it holds ``marker`` (the caller then checks it is its own)."""
    if path.exists() and not path.is_dir():
        raise UsageError(f"--out {path}: exists and is not a folder")
    held = marker is not None and (path / marker).exists()
    if force or held or not path.is_dir() or not any(path.iterdir()):
        return held
    if marker is None:
        raise UsageError(f"--out {path}: folder is not empty (use --force to overwrite)")
    raise UsageError(f"--out {path}: folder is not empty and holds no {marker} (use --force "
                     "to write into it)")


def refuse_fewer_seeds(path: Path, held: int, asked: int, kind: str) -> None:
    """Refuse to resume a folder of ``held`` seeds per run with ``asked`` fewer: the runs of the
    seeds left out would be dropped (``kind``: ``sweep``, ``comparison``)."""
    if held > asked:
        raise UsageError(f"--out {path} holds a {kind} of {held} seeds; --seeds {asked} would "
                         f"drop runs (give --seeds {held} or more, or --force to start over)")


def make_out_folder(path: Path) -> None:
    """Create the folder (and its parents), one line naming it if that fails."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {path}: cannot create folder: {exc.strerror}") from None
