"""Kernels run as plain Python until a run is long enough to compile them; both give the same
bits, and importing herdphys (or checking a world) never imports numba."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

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


def test_a_kernel_defined_where_there_is_no_file_compiles_without_a_cache():
    code = ("from herdphys.model import kernels\nkernels.compile_kernels()\n"
            "@kernels.njit(cache=True)\ndef twice(x):\n    return 2 * x\nprint(twice(21))")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "42"
