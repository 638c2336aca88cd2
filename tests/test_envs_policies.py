"""Policies both ways: a controller as a policy matches its own run; a saved policy runs as a
controller and matches its own episode; the core never imports the learning libraries."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from herdphys.engine.metrics import SHIPPED
from herdphys.envs.options import parse_options
from herdphys.envs.policies import MlpPolicy
from herdphys.io.loading import load_world, parse_world, read_world_file
from herdphys.run import run_world
from tests.conftest import ROOT
from tests.test_envs_gym import MODES, herding_world

LEARNING = ("gymnasium", "pettingzoo", "torch", "stable_baselines3")


def finished_episode(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
    return info["metrics"]


def assert_same_run(metrics, result):
    for reporter in SHIPPED:
        assert metrics[reporter.name] == result.metrics[reporter.name], reporter.name
    assert metrics["danger"] == result.metrics["danger"]
    assert metrics["steps"] == result.metrics["steps"]
    assert metrics["end_reason"] == result.metrics["end_reason"]


@pytest.mark.parametrize("mode", MODES)
def test_a_controller_as_a_policy_gives_its_own_run_bit_for_bit(write_world, mode):
    gym = pytest.importorskip("gymnasium")
    import herdphys.envs  # noqa: F401
    from herdphys.envs.policies import ControllerPolicy

    path = write_world(herding_world(mode, time={"dt": 1.0, "duration": 400}))
    env = gym.make("herdphys/Herding-v0", world=str(path))
    metrics = finished_episode(env, ControllerPolicy(env), seed=9)
    result = run_world(load_world(path, seed=9))
    assert_same_run(metrics, result)
    assert np.array_equal(env.unwrapped.sim.state.cows, result.recorder.rows[-1].cows)
    assert metrics["max_path_deviation"] > 0


def test_a_controller_policy_can_be_another_method_than_the_worlds(write_world):
    gym = pytest.importorskip("gymnasium")
    import herdphys.envs  # noqa: F401
    from herdphys.envs.policies import ControllerPolicy

    raw = herding_world(time={"dt": 1.0, "duration": 200})
    path = write_world(raw)
    # The paper's field (without the map's edge bands, which on this 100 m high map turn the
    # field from the start): Method 3's leader first leaps at more than the drive's 2 m/s, and
    # the action box clips that.
    method3 = {"method": "potential_field", "edge": False}
    other = write_world({**raw, "controller": method3})
    env = gym.make("herdphys/Herding-v0", world=str(path))
    clipped = ControllerPolicy(env, method3)
    assert finished_episode(env, clipped, seed=1)["max_path_deviation"] != run_world(
        load_world(other, seed=1)).metrics["max_path_deviation"]
    assert clipped.clipped_steps > 0
    # With room in the box, the episode is Method 3's own run.
    env = gym.make("herdphys/Herding-v0", world=str(path), max_speed=8.0)
    policy = ControllerPolicy(env, method3)
    metrics = finished_episode(env, policy, seed=1)
    assert policy.clipped_steps == 0
    assert_same_run(metrics, run_world(load_world(other, seed=1)))


def random_policy(path, seed=0, std=None, **options):
    world = load_world(path)
    from herdphys.envs.observation import ObservationBuilder

    opts = parse_options(options)
    size = ObservationBuilder(world, opts).size
    rng = np.random.default_rng(seed)
    robots = world.robots.size if opts.action == "robots" else 1
    shapes = [(16, size), (16, 16), (2 * robots, 16)]
    return MlpPolicy([rng.normal(0, 0.5, s) for s in shapes],
                     [rng.normal(0, 0.1, s[0]) for s in shapes], "tanh", opts,
                     std=None if std is None else np.full(2 * robots, std))


@pytest.mark.parametrize(("mode", "std", "options"), [
    ("paper", None, {"action_repeat": 3}), ("contact", 0.7, {"action": "robots"})])
def test_a_saved_policy_runs_as_a_controller_and_gives_its_own_episode(
        write_world, tmp_path, mode, std, options):
    gym = pytest.importorskip("gymnasium")
    import herdphys.envs  # noqa: F401

    raw = herding_world(mode, time={"dt": 1.0, "duration": 300})
    path = write_world(raw)
    policy = random_policy(path, std=std, **options)
    policy.save(tmp_path / "policy.npz")
    loaded = MlpPolicy.load(tmp_path / "policy.npz")
    env = gym.make("herdphys/Herding-v0", world=str(path), **options)
    metrics = finished_episode(env, loaded, seed=3)
    learned = parse_world({**raw, "controller": {"method": "policy",
                                                 "file": str(tmp_path / "policy.npz")}},
                          str(path), seed=3)
    result = run_world(learned)
    assert_same_run(metrics, result)
    assert np.array_equal(env.unwrapped.sim.state.robots, result.recorder.rows[-1].robots)


def test_a_saved_policy_runs_from_the_command_line_without_the_learning_libraries(
        write_world, tmp_path):
    path = write_world(herding_world(time={"dt": 1.0, "duration": 50}))
    random_policy(path).save(tmp_path / "policy.npz")
    out = tmp_path / "run"
    code = textwrap.dedent(f"""
        import sys
        for name in {LEARNING!r}:
            sys.modules[name] = None          # as if the rl extra were not installed
        from herdphys.cli import main
        code = main([{str(path)!r}, "--headless", "--quiet", "--out", {str(out)!r},
                     "--set", "controller={{method: policy, file: {tmp_path / 'policy.npz'}}}"])
        assert code == 0, code
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["method"] == "policy" and metrics["steps"] == 50


@pytest.mark.parametrize("use", [
    "from herdphys.envs.gym_env import HerdingEnv",
    "herdphys.envs.parallel_env(world='worlds/crossing.yaml')",
], ids=["gymnasium env", "pettingzoo env"])
def test_the_environments_without_the_rl_extra_say_in_one_line_what_to_install(use):
    code = textwrap.dedent(f"""
        import sys
        for name in {LEARNING!r}:
            sys.modules[name] = None          # as if the rl extra were not installed
        import herdphys.envs                  # imports: the policy controller needs it
        try:
            {use}
        except ImportError as exc:
            print(exc)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "herdphys.envs needs gymnasium: pip install 'herdphys[rl]'"


def test_a_gaussian_policy_acts_with_the_mean_of_its_clipped_actions():
    from herdphys.envs.policies import clipped_gaussian_mean

    mu, std = np.array([0.3, -1.4, 4.0]), np.array([0.8, 0.9, 0.1])
    draws = np.random.default_rng(0).standard_normal((200_000, 3))
    sampled = np.clip(mu + std * draws, -1.0, 1.0).mean(axis=0)
    np.testing.assert_allclose(clipped_gaussian_mean(mu, std), sampled, atol=3e-3)
    np.testing.assert_allclose(clipped_gaussian_mean(mu, np.full(3, 1e-9)), np.clip(mu, -1, 1))


def test_a_policy_for_another_world_shape_is_a_one_line_error(write_world, tmp_path):
    path = write_world(herding_world())
    random_policy(path).save(tmp_path / "policy.npz")
    raw = read_world_file(path)
    raw["robots"] = {"count": 2, "start": {"center": [60, 50], "radius": 3}}
    raw["controller"] = {"method": "policy", "file": str(tmp_path / "policy.npz")}
    from herdphys.schema.errors import HerdphysError

    with pytest.raises(HerdphysError, match=r"takes 28 observed numbers.*gives 26"):
        run_world(parse_world(raw, "w.yaml"))


def test_a_missing_policy_file_names_the_key(write_world, tmp_path):
    from herdphys.schema.errors import WorldError

    raw = herding_world(controller={"method": "policy", "file": str(tmp_path / "nope.npz")})
    with pytest.raises(WorldError, match=r"controller\.file: .*no such policy file"):
        parse_world(raw, "w.yaml")


def test_the_core_never_imports_the_learning_libraries():
    code = textwrap.dedent("""
        import importlib, pkgutil, sys, herdphys

        def walk(package):          # pkgutil.walk_packages would import herdphys.envs itself
            for info in pkgutil.iter_modules(package.__path__, package.__name__ + "."):
                if info.name in ("herdphys.__main__", "herdphys.envs"):
                    continue
                module = importlib.import_module(info.name)
                if info.ispkg:
                    walk(module)

        walk(herdphys)
        print(" ".join(sorted({m.split(".")[0] for m in sys.modules})))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert not set(done.stdout.split()) & set(LEARNING)


def test_observations_are_normalized_by_default_and_a_policy_saved_before_keeps_raw_ones():
    assert parse_options({}).observation_scale == "normalized"
    saved_before = MlpPolicy.load(ROOT / "examples" / "policies" / "rl-bend-ppo.npz")
    assert saved_before.options.observation_scale == "raw"
