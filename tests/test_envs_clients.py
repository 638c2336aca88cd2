"""What learning libraries rely on when they load the environments (TorchRL, Tianshou,
stable-baselines3; docs/rl.md says what each was seen to do): a ``TypeError`` for an unknown
keyword, infos of one layout with numeric leaves, the metrics after the end, the ids in a
spawned worker, and v1's float32 action box."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import warnings
from importlib.metadata import entry_points

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import herdphys.envs  # noqa: E402
from herdphys.envs.episode import seed_parts  # noqa: E402
from herdphys.envs.options import TERM_NAMES  # noqa: E402
from herdphys.io.loading import load_world  # noqa: E402
from herdphys.schema.errors import UsageError  # noqa: E402
from tests.conftest import ROOT  # noqa: E402
from tests.test_envs_gym import MODES, herding_world  # noqa: E402

V0, V1 = herdphys.envs.ENV_ID, herdphys.envs.ENV_ID_V1


def make(env_id, path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)   # v0 is older than v1, as said
        return gym.make(env_id, world=str(path), **options)


@pytest.mark.parametrize("env_id", [V0, V1])
def test_an_unknown_keyword_is_a_type_error_in_pythons_words_and_a_usage_error(
        write_world, env_id):
    # TorchRL's GymEnv passes frameskip= and drops it on exactly this TypeError.
    with pytest.raises(TypeError, match=r"__init__\(\) got an unexpected keyword argument "
                                        r"'frameskip' \(herdphys env: unknown option") as caught:
        make(env_id, write_world(herding_world()), frameskip=4)
    assert isinstance(caught.value, UsageError)
    with pytest.raises(UsageError, match=r"^HerdingParallelEnv\.__init__\(\) got an unexpected "
                                         r"keyword argument 'max_cycle'.*'max_cycles'"):
        herdphys.envs.parallel_env(world=write_world(herding_world()), max_cycle=4)


def numeric_layout(info):
    """Each key's numpy dtype kind and shape: what a buffer types from the first info."""
    layout = {}
    for key, value in info.items():
        leaf = np.asarray(value)
        assert leaf.dtype.kind in "fi", (key, value)              # no None, str, dict
        assert np.isfinite(leaf).all(), (key, value)              # no NaN placeholders
        layout[key] = (leaf.dtype, leaf.shape)
    return layout


def episode_infos(env, seed, actions):
    _, info = env.reset(seed=seed)
    infos = [info]
    for action in actions:
        *_, terminated, truncated, info = env.step(action)
        infos.append(info)
        if terminated or truncated:
            return infos
    raise AssertionError("the episode did not end")


@pytest.mark.parametrize("mode", MODES)
def test_v1_infos_have_the_resets_keys_numeric_leaves_and_the_metrics_stay_after_the_end(
        write_world, mode):
    path = write_world(herding_world(mode, time={"dt": 1.0, "duration": 30}))
    env = make(V1, path, max_cycles=12)
    seed = 2**40 + 12345                       # beyond float32's and 32-bit integers' reach
    infos = episode_infos(env, seed, np.random.default_rng(0).uniform(-1, 1, (20, 2)))
    layout = numeric_layout(infos[0])
    assert list(layout) == ["t", "world_seed", "world_seed_parts", "reward_terms"]
    assert layout["world_seed"] == (np.dtype(np.int64), ())
    assert layout["reward_terms"] == (np.dtype(np.float64), (len(TERM_NAMES),))
    for info in infos[1:]:
        assert numeric_layout(info) == layout
        assert info["world_seed"] == seed and info["world_seed_parts"].tolist() == \
            seed_parts(seed).tolist()
    p = infos[-1]["world_seed_parts"].astype(np.float32)        # as TorchRL stores it
    assert (int(p[0]) << 48) + (int(p[1]) << 24) + int(p[2]) == seed
    assert [i["t"] for i in infos] == [float(k) for k in range(13)]
    ended = env.unwrapped.last_metrics
    assert ended["end_reason"] == "stopped" and ended["steps"] == 12 and ended["seed"] == seed
    env.reset(seed=1)                           # an autoreset keeps the ended episode's
    assert env.unwrapped.last_metrics is ended


def test_v1_is_v0s_episode_and_its_last_metrics_are_what_v0s_last_info_carries(write_world):
    # (v0's are the run's metrics.json: test_envs_policies checks them against run_world.)
    path = write_world(herding_world(time={"dt": 1.0, "duration": 20}))
    actions = np.random.default_rng(1).uniform(-1, 1, (25, 2))
    runs = []
    for env_id in (V1, V0):
        env = make(env_id, path)
        assert env.unwrapped.last_metrics is None
        obs, _ = env.reset(seed=4)
        seen, rewards = [obs], []
        for action in actions:
            obs, reward, terminated, truncated, info = env.step(action)
            seen.append(obs)
            rewards.append(reward)
            if terminated or truncated:
                break
        runs.append((np.array(seen), rewards, env.unwrapped.last_metrics, info))
    (obs1, rewards1, metrics1, _), (obs0, rewards0, metrics0, info0) = runs
    assert np.array_equal(obs1, obs0) and rewards1 == rewards0 and len(rewards0) == 20
    assert metrics1 == metrics0 == info0["metrics"] and metrics0["end_reason"] == "duration"


def test_v0_keeps_its_infos_and_adds_the_fixed_keys_to_every_one(write_world):
    env = make(V0, write_world(herding_world(time={"dt": 1.0, "duration": 6})))
    infos = episode_infos(env, 3, np.zeros((10, 2)))
    first = infos[0]
    assert first == {"t": 0.0, "world_seed": 3, "reward_terms": [0.0] * len(TERM_NAMES)}
    assert type(first["world_seed"]) is int and type(first["reward_terms"]) is list
    for info in infos[1:-1]:
        assert set(info) == set(first)
    assert set(infos[-1]) == {*first, "metrics"}
    assert infos[-1]["metrics"] == env.unwrapped.last_metrics
    assert infos[-1]["metrics"]["end_reason"] == "duration"


def test_every_agents_info_has_the_resets_keys_with_numeric_leaves(write_world):
    par = herdphys.envs.parallel_env(world=write_world(herding_world()), max_cycles=4)
    _, infos = par.reset(seed=2**32 + 1)
    layout = numeric_layout(infos["robot_0"])
    assert list(infos) == par.possible_agents
    seen = [infos]
    while par.agents:
        *_, infos = par.step({a: np.ones(2) for a in par.agents})
        seen.append(infos)
    assert len(seen) == 5
    for infos in seen:
        assert list(infos) == par.possible_agents
        assert all(numeric_layout(info) == layout for info in infos.values())
        assert all(info["world_seed"] == 2**32 + 1 for info in infos.values())
    assert par.last_metrics["end_reason"] == "stopped" and par.last_metrics["steps"] == 4


def test_v1_says_float32_actions_v0_float64_and_gymnasiums_checker_passes_both_silently(
        write_world):
    from gymnasium.utils.env_checker import check_env

    path = write_world(herding_world())
    v0, v1 = make(V0, path), make(V1, path, action="robots")
    assert v0.action_space.dtype == np.float64
    assert v1.action_space.dtype == np.float32 and v1.action_space.shape == (6,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(v1.unwrapped)
        check_env(v0.unwrapped)               # (Gymnasium's checker takes float64 as well)
    # A float64 command still passes through v1 bit for bit (a controller as a policy).
    v1.reset(seed=0)
    command = np.array([0.1, -0.3, 0.7, 0.2, -0.9, 0.4])
    v1.step(command)
    assert np.array_equal(v1.unwrapped.sim.state.commands.ravel(), command * 2.0)


def test_both_ids_run_the_papers_world_without_a_world():
    paper = load_world(herdphys.envs.DEFAULT_WORLD)
    for env_id in (V0, V1):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            env = gym.make(env_id)
        assert env.unwrapped.episode.base_world == paper


def test_the_gymnasium_entry_point_registers_both_ids_and_twice_is_silent():
    from gymnasium.envs.registration import namespace

    (plugin,) = [e for e in entry_points(group="gymnasium.envs") if e.name == "herdphys"]
    assert plugin.value == "herdphys.envs:register"
    specs = {i: gym.registry.pop(i) for i in (V0, V1)}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for _ in range(2):                 # as a plugin loader does, then an import again
                with namespace(plugin.name):
                    plugin.load()()
                herdphys.envs.register()
        for env_id, spec in specs.items():
            assert gym.registry[env_id].entry_point == spec.entry_point
    finally:
        gym.registry.update(specs)


SPAWNED = """
    import multiprocessing
    import os
    import sys

    if os.environ["IMPORT_AT_TOP"] == "1":
        import herdphys.envs  # at the top, as a training script has it

    def make(env_id):
        imported = "herdphys.envs" in sys.modules
        import gymnasium
        env = gymnasium.make(env_id, world=sys.argv[1])
        _, info = env.reset(seed=5)
        return imported, type(env.unwrapped).__name__, str(env.action_space.dtype), \
            int(info["world_seed"])

    if __name__ == "__main__":
        for top, env_id in (("1", "herdphys/Herding-v1"),
                            ("0", "herdphys.envs:herdphys/Herding-v1")):
            os.environ["IMPORT_AT_TOP"] = top       # what the spawned worker's main runs
            with multiprocessing.get_context("spawn").Pool(1) as pool:
                print(pool.apply(make, (env_id,)))
"""


def test_a_spawned_worker_knows_the_id_or_imports_it_from_the_module_form(tmp_path,
                                                                            write_world):
    # SB3's SubprocVecEnv and TorchRL's ParallelEnv build their envs in spawned workers,
    # which run the main script's top again (Gymnasium 1.x reads no entry points).
    script = tmp_path / "train.py"
    script.write_text(textwrap.dedent(SPAWNED))
    out = subprocess.run([sys.executable, str(script), str(write_world(herding_world()))],
                         capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "IMPORT_AT_TOP": "0"})
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == [str((True, "HerdingEnvV1", "float32", 5)),
                                           str((False, "HerdingEnvV1", "float32", 5))]
