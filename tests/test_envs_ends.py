"""Where episodes end (``max_cycles``) and what a step after the end does (``after_end``)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

import herdphys.envs
from herdphys.schema.errors import UsageError
from tests.test_envs_gym import herding_world, make

STILL = np.zeros(2)


def test_max_cycles_truncates_after_that_many_steps_and_the_run_is_stopped(write_world):
    env = make(write_world(herding_world()), max_cycles=4, action_repeat=3)
    env.reset(seed=0)
    ends = [env.step(STILL)[3] for _ in range(4)]
    assert ends == [False, False, False, True]
    info = env.unwrapped.metrics()
    assert info["end_reason"] == "stopped" and env.unwrapped.sim.state.step == 12


def test_without_max_cycles_the_worlds_duration_ends_the_episode(write_world):
    env = make(write_world(herding_world(time={"dt": 1.0, "duration": 3})))
    env.reset(seed=0)
    *_, truncated, _ = [env.step(STILL) for _ in range(3)][-1]
    assert truncated and env.unwrapped.last_metrics["end_reason"] == "duration"


def ended(env):
    env.reset(seed=1)
    while True:
        obs, _, terminated, truncated, info = env.step(STILL)
        if terminated or truncated:
            return obs, terminated, truncated, info


def test_a_step_after_the_end_is_an_error_by_default(write_world):
    env = make(write_world(herding_world()), max_cycles=2)
    ended(env)
    with pytest.raises(UsageError, match="after_end: noop or reset"):
        env.step(STILL)
    fresh = make(write_world(herding_world()), after_end="noop")
    with pytest.raises(UsageError, match="never began"):
        fresh.step(STILL)


def test_after_end_noop_repeats_the_last_observation_with_no_reward(write_world):
    env = make(write_world(herding_world()), max_cycles=2, after_end="noop")
    obs, terminated, truncated, _ = ended(env)
    t = env.unwrapped.sim.state.t
    again, reward, terminated2, truncated2, info2 = env.step(np.ones(2))
    assert np.array_equal(again, obs) and reward == 0.0
    assert (terminated2, truncated2) == (terminated, truncated)
    assert env.unwrapped.sim.state.t == t and not any(info2["reward_terms"])


def test_after_end_reset_starts_the_next_episode_as_an_unseeded_reset_would(write_world):
    path = write_world(herding_world())
    env = make(path, max_cycles=2, after_end="reset")
    twin = make(path, max_cycles=2)
    ended(env)
    ended(twin)
    obs, reward, terminated, truncated, info = env.step(np.ones(2))
    expected, expected_info = twin.reset()
    assert np.array_equal(obs, expected) and info["world_seed"] == expected_info["world_seed"]
    assert (reward, terminated, truncated) == (0.0, False, False)
    assert env.unwrapped.sim.state.step == 0


@pytest.mark.parametrize("after_end", ["noop", "reset"])
def test_a_parallel_env_after_the_end(write_world, after_end):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()), max_cycles=2,
                                     after_end=after_end)
    env.reset(seed=0)
    for _ in range(2):
        env.step({a: STILL for a in env.agents})
    assert env.agents == []
    observations, rewards, terminations, truncations, _ = env.step({})
    if after_end == "noop":
        assert observations == rewards == terminations == truncations == {}
        assert env.agents == []
    else:
        assert env.agents == env.possible_agents and set(observations) == set(env.agents)
        assert not any(terminations.values()) and not any(truncations.values())
    with pytest.raises(UsageError, match="unknown agent"):
        env.step({"cow_0": STILL})


def test_supersuits_black_death_pipeline_runs_episodes_end_to_end(write_world):
    """SuperSuit 3.11's black_death never reports the end (its check is ``terminations &
    truncations``): with ``after_end: noop`` the step after reports it, and the vector env
    resets."""
    ss = pytest.importorskip("supersuit")
    par = herdphys.envs.parallel_env(world=write_world(herding_world()), max_cycles=3,
                                     after_end="noop")
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(ss.black_death_v3(par)), 2,
                                num_cpus=0, base_class="gymnasium")
    vec.reset(seed=1)
    ends = []
    for _ in range(12):
        _, _, terminations, truncations, _ = vec.step(np.zeros((vec.num_envs, 2)))
        ends.append(bool((terminations | truncations).all()))
    assert sum(ends) >= 2
