"""The PettingZoo environments: PettingZoo's whole test set, per-robot views, agents' keys."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)  # pettingzoo.test's own imports
    from pettingzoo.test import (
        api_test,
        max_cycles_test,
        parallel_api_test,
        parallel_seed_test,
        render_test,
        seed_test,
        state_test,
    )

import herdphys.envs
from herdphys.envs.pettingzoo_env import HerdingParallelEnv
from herdphys.io.loading import load_world
from herdphys.schema.errors import UsageError
from tests.test_envs_gym import MODES, herding_world


def test_pettingzoos_module_tests_pass_on_the_package_with_the_papers_world():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)      # PettingZoo's tests warn, not fail
        max_cycles_test(herdphys.envs)
        state_test(herdphys.envs.env(max_cycles=12), herdphys.envs.parallel_env(max_cycles=12))
        api_test(herdphys.envs.env(max_cycles=30), num_cycles=40)
        seed_test(lambda: herdphys.envs.env(max_cycles=20), num_cycles=30)
        render_test(lambda render_mode=None: herdphys.envs.env(max_cycles=3,
                                                               render_mode=render_mode))
        parallel_api_test(herdphys.envs.parallel_env(max_cycles=30), num_cycles=40)
    par = herdphys.envs.parallel_env()
    assert par.episode.base_world == load_world("worlds/paper-fixed-gain.yaml")
    assert isinstance(herdphys.envs.env().unwrapped, HerdingParallelEnv)


@pytest.mark.parametrize("mode", MODES)
def test_the_state_is_every_bodys_position_and_velocity_within_the_state_space(write_world,
                                                                                mode):
    env = herdphys.envs.parallel_env(world=write_world(herding_world(mode)))
    env.reset(seed=1)
    for _ in range(5):
        env.step({a: np.ones(2) for a in env.agents})
    state = env.state()
    assert np.array_equal(state, env.sim.state.kinematics.reshape(-1))
    assert env.state_space.contains(state) and env.state_space.shape == (2 * 15 * 2,)
    low, high = env.state_space.low.reshape(2, 15, 2), env.state_space.high.reshape(2, 15, 2)
    assert (low[0] < 0).all() and (high[0, :, 0] > 160).all() and (high[0, :, 1] > 100).all()
    assert np.isfinite(low).all() and np.isfinite(high).all()


def test_an_agent_missing_from_the_actions_is_an_error_naming_it_unless_zero_is_asked(
        write_world):
    path = write_world(herding_world())
    env = herdphys.envs.parallel_env(world=path)
    env.reset(seed=0)
    with pytest.raises(UsageError, match=r"'robot_1'.*missing_agents: zero"):
        env.step({"robot_0": np.ones(2), "robot_2": np.ones(2)})
    lenient = herdphys.envs.parallel_env(world=path, missing_agents="zero")
    lenient.reset(seed=0)
    lenient.step({"robot_0": np.ones(2), "robot_2": np.ones(2)})
    np.testing.assert_array_equal(lenient.sim.state.commands[1], [0.0, 0.0])


@pytest.mark.parametrize("missing", ["error", "zero"])
def test_an_unknown_agent_is_always_an_error_naming_it(write_world, missing):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()), missing_agents=missing)
    env.reset(seed=0)
    actions = {a: np.zeros(2) for a in env.agents}
    with pytest.raises(UsageError, match="unknown agent 'robot_9'"):
        env.step({**actions, "robot_9": np.zeros(2)})


@pytest.mark.parametrize("mode", MODES)
def test_pettingzoos_parallel_api_and_seed_tests_pass(write_world, mode):
    path = write_world(herding_world(mode, time={"dt": 1.0, "duration": 150}))
    parallel_api_test(herdphys.envs.parallel_env(world=path), num_cycles=200)
    parallel_seed_test(lambda: herdphys.envs.parallel_env(world=path), num_cycles=50)


def test_each_robot_is_an_agent_that_sees_from_where_it_stands(write_world):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()))
    observations, _ = env.reset(seed=4)
    assert env.agents == ["robot_0", "robot_1", "robot_2"]
    state = env.sim.state
    center = state.cows.mean(axis=0)
    scale = env.builder.length_scale
    for i, agent in enumerate(env.agents):
        blocks = env.builder.as_dict(observations[agent])
        np.testing.assert_allclose(blocks["herd_center"], (center - state.robots[i]) / scale,
                                   rtol=1e-6)
        others = np.delete(state.robots, i, axis=0) - state.robots[i]
        np.testing.assert_allclose(blocks["robots"], (others / scale).ravel(), rtol=1e-6)


def test_each_agent_commands_its_own_robot_and_all_share_the_reward(write_world):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()))
    env.reset(seed=0)
    actions = {"robot_0": np.array([1.0, 0.0]), "robot_1": np.array([0.0, 0.5]),
               "robot_2": np.array([-0.25, 0.0])}
    _, rewards, _, _, _ = env.step(actions)
    np.testing.assert_allclose(env.sim.state.commands, [[2.0, 0.0], [0.0, 1.0], [-0.5, 0.0]])
    assert len(set(rewards.values())) == 1


def test_all_agents_leave_together_at_the_duration_with_the_runs_metrics(write_world):
    env = herdphys.envs.parallel_env(world=write_world(herding_world(
        time={"dt": 1.0, "duration": 5})))
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminations, truncations, infos = env.step(
            {a: np.zeros(2) for a in env.agents})
    assert all(truncations.values()) and not any(terminations.values())
    assert env.agents == []
    assert env.last_metrics["end_reason"] == "duration" and env.last_metrics["steps"] == 5
    env.reset(seed=1)                          # kept through the next reset (an autoreset)
    assert env.last_metrics["end_reason"] == "duration" and "metrics" not in infos["robot_0"]


def test_rgb_array_frames(write_world):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()),
                                     render_mode="rgb_array", render_size=(160, None))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (112, 160, 3) and frame.dtype == np.uint8
