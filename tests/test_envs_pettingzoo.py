"""The PettingZoo parallel environment: PettingZoo's API and seed tests, per-robot views."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)  # pettingzoo.test's own imports
    from pettingzoo.test import parallel_api_test, parallel_seed_test

import herdphys.envs
from tests.test_envs_gym import MODES, herding_world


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
    assert infos["robot_0"]["metrics"]["end_reason"] == "duration"


def test_rgb_array_frames(write_world):
    env = herdphys.envs.parallel_env(world=write_world(herding_world()),
                                     render_mode="rgb_array", render_size=(160, None))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (112, 160, 3) and frame.dtype == np.uint8
