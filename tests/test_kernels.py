"""Kernels run as plain Python until a run is long enough to compile them; both give the same
bits, and importing herdphys (or checking a world) never imports numba."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from herdphys.run.contract import Timing
from tests.conftest import ROOT

RUN = """
import sys, numpy as np
from herdphys.model import kernels
from herdphys.io.loading import load_world
from herdphys.run import run_world
out = {}
for mode in ("false", "true"):
    world = load_world("worlds/gate.yaml", ["time.duration=60", f"physics.collisions={mode}",
                                            "controller.collision_aware=[unblock, slide, gentle]"])
    arrays = run_world(world, record=True).recorder.arrays()
    out.update({f"{mode}-{k}": v for k, v in arrays.items()})
assert kernels.compiled() == (sys.argv[2] == "always"), kernels.compiled()
np.savez(sys.argv[1], **out)
"""


def run_with(jit: str, path: str) -> dict[str, np.ndarray]:
    env = {"HERDPHYS_JIT": jit, "PATH": "", "SDL_VIDEODRIVER": "dummy"}
    done = subprocess.run([sys.executable, "-c", RUN, path, jit], cwd=ROOT, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def test_plain_python_kernels_and_compiled_ones_give_the_same_bits(tmp_path):
    interpreted = run_with("never", str(tmp_path / "python.npz"))
    compiled = run_with("always", str(tmp_path / "numba.npz"))
    assert interpreted.keys() == compiled.keys()
    for key, value in interpreted.items():
        assert np.array_equal(value, compiled[key], equal_nan=value.dtype.kind == "f"), key


def test_checking_a_world_does_not_import_numba():
    code = ("import sys; from herdphys.cli import main; main(['check', "
            "'worlds/paper-fixed-gain.yaml']); print('numba' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("False")


COMPILE_IN_A_PIPE = """
from herdphys.model import kernels
kernels.compile_kernels()
assert kernels.compile_seconds() == 0.0
@kernels.njit(cache=True)
def twice(x):
    return 2 * x
print(twice(21), kernels.compile_seconds() > 0)
"""


def test_a_kernel_defined_where_there_is_no_file_compiles_and_says_so_on_stderr_in_a_pipe():
    done = subprocess.run([sys.executable, "-c", COMPILE_IN_A_PIPE], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["42", "True"]
    assert done.stderr.count("compiling kernels once") == 1


LATE_KERNEL = '''
from typing import Literal

from herdphys.controllers import Controller, register
from herdphys.model.kernels import njit
from herdphys.schema.world import ControllerSpec


@njit(cache=True)
def still(x):
    return 0.0 * x


class LateSpec(ControllerSpec):
    method: Literal["late"] = "late"


class Late(Controller):
    """Stands still; its kernel is first called at step 5, so numba compiles mid-run."""

    def leader_velocity(self, state):
        if state.step == 5:
            still(1.0)
        return (0.0, 0.0)


register(LateSpec, Late)
'''


def test_a_run_whose_kernels_compile_mid_run_says_so_and_leaves_it_out_of_its_speed(tmp_path):
    plugin = tmp_path / "late.py"          # a fresh folder: the kernel's cache is empty
    plugin.write_text(LATE_KERNEL)
    env = {**os.environ, "HERDPHYS_JIT": "always"}
    done = subprocess.run(
        [sys.executable, "-m", "herdphys", "worlds/paper-fixed-gain.yaml", "--headless",
         "--plugin", str(plugin), "--set", "controller={method: late}", "--set",
         "time.duration=20", "--out", str(tmp_path / "run")],
        cwd=ROOT, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "compiling kernels once" in done.stderr
    speed = next(line for line in done.stdout.splitlines() if line.startswith("speed"))
    assert "of it compiling kernels, not counted in the speed" in speed


def test_the_speed_leaves_out_the_compiling_after_the_first_step():
    timing = Timing(wall=10.0, seconds_after_first=9.0, steps_after_first=99, compiling=8.5,
                    compiling_after_first=8.0)
    assert timing.steps_per_second(100) == 99.0
    assert Timing(wall=4.0, compiling=3.0).steps_per_second(6) == 6.0
    assert Timing(wall=4.0).steps_per_second(6) == 1.5
