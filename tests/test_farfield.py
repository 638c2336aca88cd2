"""The approximate herd force: close to the exact one, exact where it must be."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from herdphys.engine.sim import Simulation
from herdphys.io.loading import parse_world
from herdphys.model import herd, kernels
from herdphys.model.farfield import FarFieldForces
from herdphys.model.herd import herd_forces
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from tests.conftest import ROOT, minimal_world

THETA1, THETA2 = 0.0225, 0.0732


@pytest.fixture(autouse=True, scope="module")
def compiled_kernels() -> None:
    """Herds of thousands: compiled, as any run of them is."""
    kernels.compile_kernels()
DEFAULT_THETA = 0.6
GOLDEN = math.pi * (3.0 - math.sqrt(5.0))


def sunflower(m: int, radius: float, center: tuple[float, float] = (0.0, 0.0),
              power: float = 0.5) -> np.ndarray:
    """m points spread evenly over a disc (power 0.5), or crowded to its centre (power > 0.5)."""
    k = np.arange(m)
    r = radius * ((k + 0.5) / m) ** power
    return np.c_[center[0] + r * np.cos(k * GOLDEN), center[1] + r * np.sin(k * GOLDEN)]


LAYOUTS = {
    "even disc": sunflower(3000, 120.0),
    "crowded centre": sunflower(3000, 60.0, power=1.5),
    "two herds apart": np.r_[sunflower(1500, 40.0), sunflower(1500, 40.0, (400.0, 50.0))],
    "long file": np.c_[np.linspace(0.0, 2000.0, 2000), 3.0 * np.sin(np.arange(2000.0))],
}
ROBOTS = np.array([[130.0, 0.0], [133.0, 2.0], [127.0, -2.0]])


def forces(kernel, cows: np.ndarray, robots: np.ndarray = ROBOTS) -> tuple[np.ndarray, float]:
    cows = np.ascontiguousarray(cows)
    out = np.zeros_like(cows)
    closest = kernel(cows, robots, THETA1, THETA2, np.zeros_like(cows), 0.0, 1.0, out)
    return out, closest


def relative_errors(cows: np.ndarray, theta: float) -> tuple[float, float]:
    """(RMS, worst) of |F_approx - F_exact| over the RMS of |F_exact|."""
    exact, _ = forces(herd_forces, cows)
    approx, _ = forces(FarFieldForces(len(cows), theta), cows)
    error = np.hypot(*(approx - exact).T)
    scale = math.sqrt(float(np.mean(np.sum(exact * exact, axis=1))))
    return math.sqrt(float(np.mean(error * error))) / scale, float(error.max()) / scale


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_at_the_default_theta_the_force_is_within_two_tenths_of_a_percent_rms(name):
    rms, worst = relative_errors(LAYOUTS[name], DEFAULT_THETA)
    assert rms < 2e-3
    assert worst < 1e-2


def test_the_error_falls_as_theta_falls():
    cows = LAYOUTS["even disc"]
    errors = [relative_errors(cows, theta)[0] for theta in (0.8, 0.5, 0.3, 0.15)]
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < errors[0] / 50


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_the_closest_cow_distance_is_the_exact_one(name):
    _, exact = forces(herd_forces, LAYOUTS[name])
    _, approx = forces(FarFieldForces(len(LAYOUTS[name]), 0.9), LAYOUTS[name])
    assert approx == exact


def test_the_closest_pair_is_found_across_leaves_and_when_cows_coincide():
    cows = sunflower(2000, 100.0)
    cows[1500] = cows[700] + [1e-3, -2e-3]         # far apart in the herd's order
    _, closest = forces(FarFieldForces(2000, 0.9), cows)
    assert closest == forces(herd_forces, cows)[1]
    assert closest == pytest.approx(math.hypot(1e-3, 2e-3), rel=1e-6)
    cows[1500] = cows[700]
    assert forces(FarFieldForces(2000, 0.9), cows)[1] == 0.0
    assert forces(FarFieldForces(1, 0.5), cows[:1])[1] == math.inf

    # A pair astride the tree's first split (the middle of the herd's extent) sits in two
    # leaves whose other cows are far: it must still be compared pair by pair.
    cows = np.r_[sunflower(2000, 50.0, (50.0, 50.0)), [[49.9999, 20.0], [50.0001, 20.0]]]
    _, closest = forces(FarFieldForces(len(cows), 0.9), cows)
    assert closest == forces(herd_forces, cows)[1] == pytest.approx(2e-4, rel=1e-6)


def test_the_closest_distance_is_exact_even_with_one_cow_a_leaf_and_a_loose_theta():
    """Single-cow leaves would be accepted as far nodes right next to their neighbour, were it
    not for the rule that a far node is farther than the closest pair inside any leaf."""
    for seed in range(20):
        cows = np.random.default_rng(seed).random((64, 2)) * 100.0
        _, closest = forces(FarFieldForces(64, 0.9, leaf_size=1), cows)
        assert closest == forces(herd_forces, cows)[1]


def test_robots_pull_exactly():
    cows = LAYOUTS["even disc"]
    kernel = FarFieldForces(len(cows), DEFAULT_THETA)
    with_robots, _ = forces(kernel, cows)
    without, _ = forces(kernel, cows, np.zeros((0, 2)))
    exact_with, _ = forces(herd_forces, cows)
    exact_without, _ = forces(herd_forces, cows, np.zeros((0, 2)))
    np.testing.assert_allclose(with_robots - without, exact_with - exact_without,
                               rtol=0, atol=1e-15)


def test_far_cows_are_never_dropped_the_whole_herd_pulls():
    """One cow 5 km from a herd of 3000: the pull is the count times theta1, over m."""
    cows = np.r_[sunflower(3000, 50.0), [[5000.0, 0.0]]]
    approx, _ = forces(FarFieldForces(len(cows), DEFAULT_THETA), cows, np.zeros((0, 2)))
    exact, _ = forces(herd_forces, cows, np.zeros((0, 2)))
    assert approx[-1, 0] == pytest.approx(exact[-1, 0], rel=1e-9)
    assert approx[-1, 0] == pytest.approx(-3000 * (THETA1 - THETA2 / 5000.0) / 3001, rel=1e-3)


def test_threads_give_the_same_bits_as_one_thread():
    cows = LAYOUTS["crowded centre"]
    serial, _ = forces(FarFieldForces(len(cows), DEFAULT_THETA, parallel=False), cows)
    threaded, _ = forces(FarFieldForces(len(cows), DEFAULT_THETA, parallel=True), cows)
    assert np.array_equal(serial, threaded)


def herd_world(interaction: str, cows: int = 400, steps: int = 60) -> dict:
    return minimal_world(
        map={"width": 400, "height": 400},
        time={"dt": 1.0, "duration": steps},
        herd={"count": cows, "start": {"center": [200, 200], "radius": 40},
              "interaction": interaction},
        robots={"count": 3, "start": {"center": [250, 200], "radius": 3}},
    )


def kernel_of(world: dict) -> object:
    """The kernel the world's Schwager model sums its pair forces with."""
    return Simulation(parse_world(world, "w")).herd_model.kernel


def test_the_exact_kernel_is_the_default_and_the_approximate_one_is_chosen_by_the_world():
    assert kernel_of(herd_world("exact")) is herd.herd_forces     # the module's, compiled or not
    default = herd_world("exact")
    del default["herd"]["interaction"]
    assert kernel_of(default) is herd.herd_forces
    chosen = herd_world("approximate")
    chosen["herd"]["approximation"] = {"theta": 0.3}
    kernel = kernel_of(chosen)
    assert isinstance(kernel, FarFieldForces) and kernel.theta == 0.3


def test_an_approximate_run_follows_the_exact_one_closely():
    runs = [run_world(parse_world(herd_world(kind), "w"), record=True).recorder.arrays()
            for kind in ("exact", "approximate")]
    drift = np.hypot(*(runs[0]["herd_center"] - runs[1]["herd_center"]).T)
    assert drift.max() < 1e-3
    assert 0 < np.abs(runs[0]["cows"] - runs[1]["cows"]).max() < 1e-2


@pytest.mark.parametrize(("key", "value", "message"), [
    ("interaction", "fast", "herd.interaction: must be one of 'exact' or 'approximate'"),
    ("approximation", {"theta": 1.0}, "herd.approximation.theta: must be in (0, 1)"),
    ("approximation", {"theta": 0.5, "leaf": 4},
     "herd.approximation.leaf: unknown key 'leaf'"),
])
def test_bad_interaction_settings_are_one_line_errors(key, value, message):
    world = herd_world("approximate")
    world["herd"][key] = value
    with pytest.raises(WorldError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_world(world, "w.yaml")


RUN = """
import sys, numpy as np
from herdphys.model import kernels
from herdphys.io.loading import load_world
from herdphys.run import run_world
world = load_world("worlds/paper-fixed-gain.yaml", ["herd.count=300", "time.duration=4",
                                                     "herd.interaction=approximate"])
arrays = run_world(world, record=True).recorder.arrays()
assert kernels.compiled() == (sys.argv[2] == "always")
np.savez(sys.argv[1], cows=arrays["cows"], cow_velocities=arrays["cow_velocities"])
"""


def test_the_approximate_kernel_gives_the_same_bits_compiled_or_as_plain_python(tmp_path):
    got = {}
    for jit in ("never", "always"):
        path = tmp_path / f"{jit}.npz"
        done = subprocess.run([sys.executable, "-c", RUN, str(path), jit], cwd=ROOT,
                              env={"HERDPHYS_JIT": jit, "PATH": ""}, capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        with np.load(path) as data:
            got[jit] = {k: data[k] for k in data.files}
    for key in ("cows", "cow_velocities"):
        assert np.array_equal(got["never"][key], got["always"][key]), key
