"""A registry: names a world file may use, a duplicate refused with where the first came from,
lazy ``module:attr`` entries imported only when first asked for, and "did you mean"."""

from __future__ import annotations

import sys

import pytest

from herdphys.schema.registry import RegistrationError, Registry


class SpecA: ...


class BuildA: ...


class BuildB: ...


def test_a_name_registers_once_and_again_with_the_same_pair_is_a_no_op() -> None:
    table: Registry[type, type] = Registry("widget")
    table.add("a", SpecA, BuildA)
    table.add("a", SpecA, BuildA)
    found = table.get("a")
    assert found is not None and found.build is BuildA and found.origin.endswith(".py")


def test_a_duplicate_name_names_where_the_first_came_from() -> None:
    table: Registry[type, type] = Registry("widget")
    table.add("a", SpecA, BuildA)
    with pytest.raises(RegistrationError, match=r"widget 'a' is already registered \(by .*"
                                                r"test_registry\.py\)"):
        table.add("a", SpecA, BuildB)


def test_a_lazy_entry_imports_its_module_only_when_asked_for() -> None:
    sys.modules.pop("tests.plugins.lazy_target", None)
    table: Registry[type, type] = Registry("widget")
    table.add_lazy("late", "tests.plugins.lazy_target:Spec", "tests.plugins.lazy_target:Build")
    assert "late" in table and table.names() == ["late"]
    assert "tests.plugins.lazy_target" not in sys.modules
    found = table.get("late")
    assert found is not None and found.build.__name__ == "Build"
    assert "tests.plugins.lazy_target" in sys.modules


def test_an_unknown_name_suggests_the_closest_known_one() -> None:
    table: Registry[type, type] = Registry("herd model")
    table.add("schwager", SpecA, BuildA)
    assert table.get("schwagr") is None
    assert table.unknown("schwagr") == ("unknown herd model 'schwagr'; did you mean "
                                        "'schwager'? (known: schwager)")


def test_a_missing_name_asks_the_hook_for_installed_packages() -> None:
    table: Registry[type, type] = Registry("widget")
    calls: list[int] = []

    def load() -> None:
        calls.append(1)
        table.add("from_entry_point", SpecA, BuildA)

    table.on_missing = load
    assert table.get("from_entry_point") is not None
    assert table.get("from_entry_point") is not None
    assert calls == [1]
