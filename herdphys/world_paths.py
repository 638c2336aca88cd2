"""Paths inside a world file are read from the world file's folder, wherever the command runs.

A world file that names ``calibration.json`` means the file beside it, so a world copied with
its files, or run from another folder, reads the same data. Loading passes, in the validation
context under :data:`FOLDERS`, a function from a controller key to the folder its relative paths
start from: the world file's folder, or the current folder for a value given with ``--set``
(typed at a shell, where a relative path means the current folder). Without that context
(validating a spec directly) paths start from the current folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

FOLDERS = "herdphys.folders"


def resolve_path(text: str, info: Any) -> Path:
    """``text`` as an absolute path; ``info`` is pydantic's ``ValidationInfo`` of the key."""
    path = Path(text).expanduser()
    if not path.is_absolute():
        folders = (info.context or {}).get(FOLDERS)
        base = folders(info.field_name) if folders is not None else Path.cwd()
        path = Path(base) / path
    return path.absolute()
