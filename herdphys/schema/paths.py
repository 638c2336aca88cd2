"""Where world files and the paths inside them are found, wherever the command runs.

The ready-made worlds ship in the package (``herdphys.worlds``, the repository's ``worlds/``
folder): :func:`shipped_worlds` finds them, and :func:`find_world` lets a command given
``worlds/paper-fixed-gain.yaml`` (as the docs write it) use the shipped one when the current
folder has no such file.

Paths inside a world file are read from the world file's folder.

A world file that names ``calibration.json`` means the file beside it, so a world copied with
its files, or run from another folder, reads the same data. Loading passes, in the validation
context under :data:`FOLDERS`, a function from a controller key to the folder its relative paths
start from: the world file's folder, or the current folder for a value given with ``--set``
(typed at a shell, where a relative path means the current folder). Without that context
(validating a spec directly) paths start from the current folder.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from typing import Any

FOLDERS = "herdphys.folders"
SHIPPED_PREFIXES = ("", ".", "worlds")
"""The folders a world argument may name for a shipped world to stand in for a missing file."""


def shipped_worlds() -> Path:
    """The folder of the worlds that ship with herdphys (the repository's ``worlds/``)."""
    try:
        folder = importlib.resources.files("herdphys.worlds")
    except ModuleNotFoundError:   # a source tree on sys.path, not installed
        return Path(__file__).resolve().parents[2] / "worlds"
    if isinstance(folder, Path):
        return folder
    return Path(str(folder))      # a zipped install has no folder: the lookups then fail


def find_world(path: str) -> str:
    """``path`` if it exists; else, for ``worlds/NAME.yaml`` or ``NAME.yaml``, the shipped world
    of that name if there is one; else ``path`` (whose reading then says it is missing)."""
    given = Path(path)
    if given.exists() or str(given.parent) not in SHIPPED_PREFIXES:
        return path
    shipped = shipped_worlds() / given.name
    return str(shipped) if shipped.is_file() else path


def missing_world_hint(path: str) -> str:
    """`` (did you mean 'worlds/gate.yaml'?)`` for a world file that is not there: the
    nearest name among the YAML files of its folder and, where the folder may name a shipped
    world (``worlds/NAME.yaml``, ``NAME.yaml``), the shipped worlds; empty when none is near."""
    from difflib import get_close_matches  # only for a message: not at every start

    given = Path(path)
    names: set[str] = set()
    with_suffix = ("*.yaml", "*.yml")
    if given.parent.is_dir():
        names.update(p.name for pattern in with_suffix for p in given.parent.glob(pattern))
    if str(given.parent) in SHIPPED_PREFIXES:
        names.update(p.name for p in shipped_worlds().glob("*.yaml"))
    stems = {Path(name).stem: name for name in sorted(names, reverse=True)}
    close = get_close_matches(given.stem, sorted(stems), n=1, cutoff=0.6)  # not the suffix
    return f" (did you mean '{given.with_name(stems[close[0]])}'?)" if close else ""


def resolve_path(text: str, info: Any) -> Path:
    """``text`` as an absolute path; ``info`` is pydantic's ``ValidationInfo`` of the key."""
    path = Path(text).expanduser()
    if not path.is_absolute():
        folders = (info.context or {}).get(FOLDERS)
        base = folders(info.field_name) if folders is not None else Path.cwd()
        path = Path(base) / path
    return path.absolute()
