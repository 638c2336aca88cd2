"""check-controller: a controller conforms, or the check it fails is named."""

from __future__ import annotations

import pytest

from herdphys.io import plugins
from herdphys.run.conformance import check_controller
from herdphys.schema.errors import UsageError
from tests.conftest import ROOT, run_cli

MISBEHAVING = ROOT / "tests" / "plugins" / "misbehaving.py"
plugins.load(str(MISBEHAVING))


@pytest.mark.parametrize("name", ["fixed_gain", "potential_field", "gentle"])
def test_the_shipped_controllers_and_layers_conform_in_both_modes(name):
    report = check_controller(name, steps=60)
    assert report.conforms, report.lines()
    assert [o.mode for o in report.outcomes] == ["paper", "contact"]
    for outcome in report.outcomes:
        assert outcome.passed == ["builds", "commands", "state untouched", "deterministic"]
        assert outcome.us_per_call is not None and outcome.us_per_call > 0


@pytest.mark.parametrize(("name", "check", "says"), [
    ("scribble", "state untouched", "writes into the state"),
    ("not_a_number", "commands", "robot 0 got (nan, "),
    ("unseeded", "deterministic", "first differs at step"),
    ("explode", "commands", "ZeroDivisionError"),
    ("long_way", "commands", "way_on() gave (3.0, 0.0) at step 0"),
])
def test_a_controller_that_breaks_a_rule_fails_that_check_by_name(name, check, says):
    report = check_controller(name, steps=30)
    assert not report.conforms
    failed = report.outcomes[0].failed
    assert failed is not None and failed[0] == check and says in failed[1], failed


def test_the_command_exits_1_naming_the_check_and_2_for_an_unknown_name():
    done = run_cli("check-controller", "scribble", "--steps", "20", "--plugin", MISBEHAVING)
    assert done.returncode == 1
    assert "FAIL paper mode: state untouched" in done.stdout
    assert done.stdout.rstrip().endswith("does not conform")
    unknown = run_cli("check-controller", "nope")
    assert unknown.returncode == 2 and unknown.stderr.startswith("error: check-controller nope")
    with pytest.raises(UsageError):
        check_controller("nope")


@pytest.mark.parametrize(("layers", "unknown", "meant"), [
    ("[gentle]", "[gentle]", "gentle"),          # the world file's list form
    ("gentle,sldie", "sldie", "slide"),
], ids=["a list", "a typo"])
def test_layers_that_name_no_layer_are_a_usage_error_naming_the_flag(layers, unknown, meant):
    done = run_cli("check-controller", "fixed_gain", "--layers", layers, "--steps", "5")
    assert done.returncode == 2 and not done.stdout
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"error: --layers {layers}: '{unknown}' is not a layer "
                           f"(did you mean '{meant}'?)")
    assert "give layer names separated by commas, e.g. --layers gentle,slide" in line
