"""experiments/ is three rooms (batch, compare, paper); the modules' old paths keep working."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from herdphys.experiments import MOVED

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENTS = ROOT / "herdphys" / "experiments"


def test_at_most_three_modules_stand_at_the_top_of_experiments():
    top = sorted(p.name for p in EXPERIMENTS.glob("*.py"))
    rooms = sorted(p.name for p in EXPERIMENTS.iterdir() if (p / "__init__.py").exists())
    assert len(top) <= 3, top
    assert rooms == ["batch", "compare", "paper"]


def test_every_old_module_path_warns_once_and_is_the_module_at_its_new_path():
    code = f"""
import importlib, warnings
moved = {dict(MOVED)!r}
for old, new in moved.items():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(old)
        again = importlib.import_module(old)
    assert [w.category for w in caught] == [DeprecationWarning], (old, caught)
    assert new in str(caught[0].message), caught[0].message
    assert module is again is importlib.import_module(new), old
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import herdphys.experiments.sweep
    import herdphys.experiments.stats as _stats
from herdphys.experiments.batch import stats
assert caught == [] and _stats is stats
"""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_an_old_module_path_warns_on_the_line_that_imports_it():
    code = """
import warnings
warnings.simplefilter("always")
with warnings.catch_warnings(record=True) as caught:
    import herdphys.experiments.compare_plan
assert [w.category for w in caught] == [DeprecationWarning], caught
assert (caught[0].filename, caught[0].lineno) == ("<string>", 5), caught[0]
"""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


@pytest.mark.parametrize("old, name, new", [
    ("herdphys.experiments.compare", "run_compare", "herdphys.experiments.compare.run"),
    ("herdphys.experiments.paper", "plan_paper", "herdphys.experiments.paper.run"),
])
def test_the_old_compare_and_paper_modules_names_are_answered_by_their_rooms(old, name, new):
    code = f"""
import importlib, warnings
warnings.simplefilter("always")
with warnings.catch_warnings(record=True) as caught:
    from {old} import {name}
    from {old} import {name} as again
assert [w.category for w in caught] == [DeprecationWarning], caught
assert caught[0].filename == "<string>", caught[0].filename
assert {name} is again is getattr(importlib.import_module({new!r}), {name!r})
"""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_a_name_no_old_module_had_is_no_attribute_of_a_room():
    import herdphys.experiments.compare as room

    with pytest.raises(AttributeError):
        room.no_such_name  # noqa: B018
