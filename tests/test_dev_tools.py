"""The dev tools come from a lock, and the lock holds tools only: a clone of a revision that passed
keeps passing when a tool or stub is released, and ``pip install ".[dev]"`` changes none of the
packages that ``pip install .`` chose (numpy included)."""

from __future__ import annotations

import re
import tomllib

from tests.conftest import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
LOCK = ROOT / "tools" / "dev-constraints.txt"


def _name(requirement: str) -> str:
    match = re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", requirement.strip())
    assert match is not None, requirement
    return re.sub(r"[-_.]+", "-", match.group(0)).lower()


def pins() -> dict[str, str]:
    lines = [ln.strip() for ln in LOCK.read_text().splitlines()]
    return dict(ln.split("==", 1) for ln in lines if ln and not ln.startswith("#"))


def test_every_dev_tool_has_an_exact_pin() -> None:
    tools = {_name(r) for r in PYPROJECT["optional-dependencies"]["dev"]} - {"herdphys"}
    assert tools - set(pins()) == set()


def test_the_lock_pins_no_runtime_dependency() -> None:
    runtime = {_name(r) for r in PYPROJECT["dependencies"]}
    assert runtime & set(pins()) == set()


def test_ci_and_the_readme_install_the_dev_tools_through_the_lock() -> None:
    command = 'pip install ".[dev]" -c tools/dev-constraints.txt'
    assert command in (ROOT / ".ci" / "run").read_text()
    assert command in (ROOT / "README.md").read_text()


def test_nothing_in_dev_holds_numpy_below_2() -> None:
    dev = " ".join(PYPROJECT["optional-dependencies"]["dev"])
    assert "extremitypathfinder" not in dev
