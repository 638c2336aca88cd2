"""Write tools/dev-constraints.txt: the exact versions of the test, lint and type tools.

CI and the README's second command install the dev extra with ``-c tools/dev-constraints.txt``,
so a new release of mypy or of a stub package cannot break a clone of a revision that passed.
Only the tools are pinned (those the dev extra names, and what they alone need): every package
that herdphys itself needs (numpy included) is left out of the file, so ``pip install ".[dev]"``
keeps the versions that ``pip install .`` chose.

Refresh (one command, in the project's venv):

    pip install --upgrade ".[dev]" && python tools/dev/lock_dev_tools.py
"""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tools" / "dev-constraints.txt"


def _name(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _closure(requirements: list[str]) -> set[str]:
    """Every installed distribution that ``requirements`` need (with their extras), themselves
    included."""
    seen: set[tuple[str, str]] = set()
    names: set[str] = set()
    todo = [Requirement(r) for r in requirements]
    while todo:
        req = todo.pop()
        name = _name(req.name)
        for extra in ["", *sorted(req.extras)]:
            if (name, extra) in seen:
                continue
            seen.add((name, extra))
            try:
                dist = metadata.distribution(name)
            except metadata.PackageNotFoundError:
                continue
            names.add(name)
            for sub in dist.requires or []:
                needed = Requirement(sub)
                if needed.marker is None or needed.marker.evaluate({"extra": extra}):
                    todo.append(needed)
    return names


def main() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    dev = project["optional-dependencies"]["dev"]
    tools = [r for r in dev if _name(Requirement(r).name) != "herdphys"]
    runtime = list(project["dependencies"])
    for extra in ("cluster", "planning", "rl"):
        runtime += project["optional-dependencies"][extra]
    named = {_name(Requirement(r).name) for r in tools}     # listed in dev: always pinned
    pinned = sorted((_closure(tools) - _closure(runtime)) | named)
    lines = [f"{name}=={metadata.version(name)}" for name in pinned]
    OUT.write_text("# The dev tools' exact versions; refresh: python tools/dev/lock_dev_tools.py\n"
                   + "\n".join(lines) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(lines)} pins")


if __name__ == "__main__":
    main()
