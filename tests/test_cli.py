"""The command line's shape: the console script, help, check and schema."""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest

from tests.conftest import PAPER_WORLD, run_cli


def test_help_lists_the_commands():
    done = run_cli("--help")
    assert done.returncode == 0
    for command in ("run", "check", "schema"):
        assert command in done.stdout


def test_schema_is_json_schema_of_a_world():
    done = run_cli("schema")
    schema = json.loads(done.stdout)
    assert {"name", "herd", "robots", "path", "danger", "controller"} <= set(schema["properties"])
    method = json.loads(run_cli("schema", "--controller", "fixed_gain").stdout)
    assert "k_L" in method["properties"]


def test_check_describes_the_world_it_validated():
    done = run_cli("check", PAPER_WORLD, "--set", "physics.collisions=true")
    assert done.returncode == 0
    assert "paper-fixed-gain: 30 cows, 5 robots, fixed_gain, contact mode, seed 0" in done.stdout


@pytest.mark.skipif(shutil.which("herdphys") is None, reason="console script not on PATH")
def test_the_console_script_is_python_dash_m_herdphys():
    done = subprocess.run(["herdphys", "check", str(PAPER_WORLD)], capture_output=True,
                          text=True)
    assert done.returncode == 0 and done.stdout.startswith("ok: ")
