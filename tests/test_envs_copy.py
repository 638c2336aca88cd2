"""Copies of environments (deepcopy, pickle) continue bit for bit, at any point of an episode."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import herdphys.envs  # noqa: E402
from herdphys.schema.errors import UsageError  # noqa: E402
from tests.test_envs_gym import MODES, herding_world, make  # noqa: E402

ACTIONS = np.random.default_rng(3).uniform(-1, 1, (40, 2))


def fingerprint(env):
    """Everything a continuation depends on that can be read from outside."""
    sim = env.unwrapped.sim
    return (sim.state.kinematics.copy(), sim.state.t, sim.rng.bit_generator.state,
            sim.context.rng.bit_generator.state, env.unwrapped.np_random.bit_generator.state,
            env.unwrapped.episode.terms.copy())


def assert_same(a, b):
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y)
        else:
            assert x == y


def rollout(env, actions):
    out = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, list(info["reward_terms"])))
        if terminated or truncated:
            break
    return out


def assert_same_rollouts(a, b):
    assert len(a) == len(b)
    for (oa, *ra), (ob, *rb) in zip(a, b, strict=True):
        assert np.array_equal(oa, ob) and ra == rb


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("clone", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))],
                         ids=["deepcopy", "pickle"])
def test_a_copy_after_reset_and_ten_steps_continues_bit_for_bit(write_world, mode, clone):
    env = make(write_world(herding_world(mode)))
    env.reset(seed=5)
    rollout(env, ACTIONS[:10])
    twin = clone(env)
    assert_same(fingerprint(twin), fingerprint(env))
    assert_same_rollouts(rollout(twin, ACTIONS[10:]), rollout(env, ACTIONS[10:]))
    assert_same(fingerprint(twin), fingerprint(env))


@pytest.mark.parametrize("mode", MODES)
def test_a_copy_taken_at_any_step_finishes_the_episode_as_the_original(write_world, mode):
    env = make(write_world(herding_world(mode, time={"dt": 1.0, "duration": 12})))
    env.reset(seed=2)
    copies = []
    for a in ACTIONS[:12]:
        copies.append(copy.deepcopy(env))
        env.step(a)
    end = fingerprint(env)
    for k, twin in enumerate(copies):
        rollout(twin, ACTIONS[k:12])
        assert_same(fingerprint(twin), end)
        assert twin.unwrapped.episode.done


def test_a_copy_of_an_ended_episode_has_ended_and_a_new_one_can_begin(write_world):
    env = make(write_world(herding_world(time={"dt": 1.0, "duration": 3})))
    env.reset(seed=0)
    rollout(env, ACTIONS[:3])
    twin = copy.deepcopy(env)
    with pytest.raises(UsageError, match="call reset"):
        twin.step(ACTIONS[0])
    assert np.array_equal(twin.reset(seed=9)[0], env.reset(seed=9)[0])


def test_an_env_never_reset_copies_and_an_unseeded_reset_follows_the_originals_generator(
        write_world):
    env = make(write_world(herding_world()))
    twin = copy.deepcopy(env)
    env.reset(seed=1)
    env.step(ACTIONS[0])
    twin = copy.deepcopy(env)
    assert twin.reset()[1]["world_seed"] == env.reset()[1]["world_seed"]


@pytest.mark.parametrize("mode", MODES)
def test_a_pickled_parallel_env_continues_bit_for_bit(write_world, mode):
    env = herdphys.envs.parallel_env(world=write_world(herding_world(mode)))
    env.reset(seed=3)
    actions = [{a: ACTIONS[k] for a in env.possible_agents} for k in range(20)]
    for act in actions[:7]:
        env.step(act)
    twin = pickle.loads(pickle.dumps(env))
    for act in actions[7:]:
        a, b = env.step(act), twin.step(act)
        for agent in env.possible_agents:
            assert np.array_equal(a[0][agent], b[0][agent]) and a[1][agent] == b[1][agent]
    assert np.array_equal(env.state(), twin.state())


def test_supersuits_concat_vec_envs_clones_an_env_that_was_reset(write_world):
    ss = pytest.importorskip("supersuit")
    par = herdphys.envs.parallel_env(world=write_world(herding_world()))
    par.reset(seed=0)
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(par), 2, num_cpus=0,
                                base_class="gymnasium")
    obs, _ = vec.reset(seed=4)
    assert obs.shape == (2 * 3, par.builder.size)
    for _ in range(3):
        obs, rewards, _, _, _ = vec.step(np.zeros((vec.num_envs, 2)))
    assert np.isfinite(obs).all() and rewards.shape == (6,)
