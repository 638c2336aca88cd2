"""The Gymnasium environment: Gymnasium's own checker, seeding, episodes, frames, vectors."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import herdphys.envs  # noqa: E402
from herdphys.engine.sim import Simulation  # noqa: E402
from herdphys.envs.gym_env import HerdingEnv  # noqa: E402
from herdphys.envs.options import TERM_NAMES  # noqa: E402
from herdphys.io.loading import load_world  # noqa: E402
from herdphys.schema.errors import UsageError  # noqa: E402
from tests.conftest import minimal_world  # noqa: E402

MODES = ("paper", "contact")


def herding_world(mode: str = "paper", **sections):
    """A small world with everything an observation can hold: robots, path, goal, danger,
    fence."""
    world = minimal_world(
        map={"width": 160, "height": 100},
        time={"dt": 1.0, "duration": 120},
        physics={"collisions": mode == "contact"},
        herd={"count": 12, "start": {"center": [40, 50], "radius": 8}},
        robots={"count": 3, "start": {"center": [60, 50], "radius": 3}, "formation": "rigid"},
        path={"waypoints": [[40, 50], [140, 50]], "bound": 20},
        danger=[{"name": "D", "circle": {"center": [100, 85], "radius": 8}}],
        fences=[{"polyline": [[10, 5], [150, 5]]}],
        goal={"center": [140, 50], "radius": 10},
        controller={"method": "fixed_gain", "k_L": 3.0},
    )
    world.update(sections)
    return world


@pytest.fixture
def world_file(write_world):
    return lambda mode="paper", **sections: write_world(herding_world(mode, **sections))


def make(path, **options):
    """The current id's environment of a world file."""
    return gym.make("herdphys/Herding-v1", world=str(path), **options)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("observation", "action"), [("vector", "leader"), ("dict", "robots")])
def test_gymnasiums_env_checker_passes_without_a_warning(world_file, mode, observation,
                                                         action):
    from gymnasium.utils.env_checker import check_env

    env = make(world_file(mode), observation=observation, action=action)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def run_episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("mode", MODES)
def test_a_seeded_reset_reproduces_the_episode_bit_for_bit(world_file, mode):
    path = world_file(mode)
    actions = np.random.default_rng(1).uniform(-1, 1, (60, 2))
    a_obs, a_rew = run_episode(make(path), 7, actions)
    b_obs, b_rew = run_episode(make(path), 7, actions)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    c_obs, _ = run_episode(make(path), 8, actions)
    assert not np.array_equal(a_obs[0], c_obs[0])


def test_the_reset_seed_is_the_worlds_seed(world_file):
    path = world_file()
    env = make(path)
    env.reset(seed=5)
    sim = Simulation(load_world(path, seed=5))
    assert np.array_equal(env.unwrapped.sim.state.positions, sim.state.positions)


def test_unseeded_resets_follow_the_last_seed_and_seed_the_spaces(world_file):
    path = world_file()
    seeds = []
    samples = []
    for _ in range(2):
        env = make(path)
        _, info = env.reset(seed=3)
        run = [info["world_seed"]]
        for _ in range(2):
            run.append(env.reset()[1]["world_seed"])
        seeds.append(run)
        samples.append(env.action_space.sample())
    assert seeds[0] == seeds[1] and seeds[0][0] == 3 and len(set(seeds[0])) == 3
    assert np.array_equal(samples[0], samples[1])


def test_the_observation_is_the_documented_vector(world_file):
    env = make(world_file(), observation_scale="raw")
    obs, _ = env.reset(seed=0)
    unwrapped = env.unwrapped
    builder, state = unwrapped.builder, unwrapped.sim.state
    blocks = builder.as_dict(obs)
    leader = state.robots[0]
    center = state.cows.mean(axis=0)
    scale = builder.length_scale
    assert list(blocks) == ["herd_center", "herd_spread", "herd_velocity", "velocity",
                            "robots", "goal", "path_point", "path_tangent", "path_ahead",
                            "path_deviation", "path_progress", "danger", "fence", "time"]
    np.testing.assert_allclose(blocks["herd_center"], (center - leader) / scale, rtol=1e-6)
    np.testing.assert_allclose(blocks["robots"], ((state.robots[1:] - leader) / scale).ravel(),
                               rtol=1e-6)
    np.testing.assert_allclose(blocks["goal"], (np.array([140, 50]) - leader) / scale,
                               rtol=1e-6)
    np.testing.assert_allclose(blocks["path_tangent"], [1.0, 0.0])
    np.testing.assert_allclose(blocks["path_deviation"], abs(center[1] - 50) / 20, rtol=1e-5)
    np.testing.assert_allclose(blocks["fence"][2] * scale, leader[1] - 5 - 0.1 - 0.5,
                               rtol=1e-5)
    assert blocks["time"][0] == 0.0
    assert obs.dtype == np.float32 and obs in env.observation_space


def test_the_reward_terms_add_up_to_the_runs_metrics(world_file):
    env = make(world_file(time={"dt": 1.0, "duration": 300}))
    env.reset(seed=2)
    totals = np.zeros(len(TERM_NAMES))
    rewards = 0.0
    rng = np.random.default_rng(0)
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2))
        totals += info["reward_terms"]
        rewards += reward
        done = terminated or truncated
    metrics = env.unwrapped.last_metrics
    terms = dict(zip(TERM_NAMES, totals, strict=True))
    steps = metrics["steps"]
    assert terms["time"] == steps
    assert terms["outside"] == pytest.approx(metrics["fraction_outside_bounds"] * steps)
    assert terms["danger"] == pytest.approx(metrics["danger_cow_seconds"])
    assert terms["goal"] == float(metrics["reached_goal"])
    w = env.unwrapped.options.reward
    expected = (w.progress * terms["progress"] - w.outside * terms["outside"]
                - w.danger * terms["danger"] - w.strike * terms["strike"]
                + w.goal * terms["goal"])
    assert rewards == pytest.approx(expected)


def test_the_episode_is_truncated_at_the_worlds_duration_with_the_runs_metrics(world_file):
    env = make(world_file(time={"dt": 1.0, "duration": 25}))
    env.reset(seed=0)
    for step in range(1, 26):
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        assert truncated == (step == 25) and not terminated
    metrics = env.unwrapped.last_metrics
    assert metrics["end_reason"] == "duration" and metrics["steps"] == 25
    with pytest.raises(UsageError, match="reset"):
        env.step(np.zeros(2))


def test_the_episode_terminates_at_the_goal(world_file):
    env = make(world_file(goal={"center": [40, 50], "radius": 40}))
    env.reset(seed=0)
    _, reward, terminated, truncated, _ = env.step(np.zeros(2))
    assert terminated and not truncated
    assert env.unwrapped.last_metrics["end_reason"] == "goal"
    assert reward >= env.unwrapped.options.reward.goal - 1.0


def test_an_action_is_held_for_action_repeat_steps(world_file):
    env = make(world_file(), action_repeat=5)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, 0.0]))
    assert info["t"] == 5.0
    np.testing.assert_allclose(env.unwrapped.sim.state.commands[0], [2.0, 0.0])


def test_an_action_outside_the_box_is_clipped_and_a_nan_is_refused(world_file):
    env = make(world_file())
    env.reset(seed=0)
    env.step(np.array([5.0, -5.0]))
    np.testing.assert_allclose(env.unwrapped.sim.state.commands[0], [2.0, -2.0])
    with pytest.raises(UsageError, match="finite"):
        env.step(np.array([np.nan, 0.0]))


def test_a_bad_option_is_a_one_line_error_naming_it(world_file):
    with pytest.raises(UsageError, match=r"unknown option 'action_repet'; did you mean "
                                         r"'action_repeat'"):
        make(world_file(), action_repet=2)
    with pytest.raises(UsageError, match=r"reward\.gaol"):
        make(world_file(), reward={"gaol": 1.0})


def test_rgb_array_frames_come_from_the_renderer_at_the_asked_width(world_file):
    env = make(world_file(), render_mode="rgb_array", render_size=(320, None))
    env.reset(seed=0)
    first = env.render()
    for _ in range(30):
        env.step(np.array([1.0, 0.0]))
    later = env.render()
    assert first.shape == later.shape == (208, 320, 3) and first.dtype == np.uint8
    assert not np.array_equal(first, later)


def test_human_mode_plays_in_the_live_window(world_file):
    env = make(world_file(), render_mode="human", render_speed=1e6)
    env.reset(seed=0)
    env.step(np.zeros(2))
    assert env.unwrapped.display.live.window.frames_drawn >= 1
    env.close()


def test_async_vector_envs_give_the_same_episodes_as_one_process(world_file):
    path = str(world_file())
    fns = [lambda: gym.make("herdphys/Herding-v1", world=path) for _ in range(2)]
    actions = np.random.default_rng(0).uniform(-1, 1, (10, 2, 2))
    results = []
    for kind in (gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv):
        vec = kind(fns)
        obs, _ = vec.reset(seed=[11, 12])
        seen = [obs]
        for a in actions:
            seen.append(vec.step(a)[0])
        vec.close()
        results.append(np.array(seen))
    assert np.array_equal(results[0], results[1])


def test_a_world_object_works_as_a_file_does(world_file):
    path = world_file()
    by_object = HerdingEnv(load_world(path))
    by_file = HerdingEnv(path)
    assert np.array_equal(by_object.reset(seed=1)[0], by_file.reset(seed=1)[0])
    assert herdphys.envs.ENV_ID in gym.registry


@pytest.mark.parametrize("mode", MODES)
def test_normalized_observations_divide_each_block_by_its_natural_scale_same_reward(
        world_file, mode):
    path = world_file(mode)
    raw, norm = make(path, observation_scale="raw"), make(path)   # normalized: the default
    raw.reset(seed=3)
    norm.reset(seed=3)
    builder = norm.unwrapped.builder
    diagonal, length = np.hypot(160, 100), raw.unwrapped.builder.length_scale
    assert builder.length_scale == diagonal and builder.spread_scale == 2 * 8.0
    for _ in range(10):
        a, reward_a, *_ = raw.step(np.array([0.7, -0.3]))
        b, reward_b, *_ = norm.step(np.array([0.7, -0.3]))
        assert reward_a == reward_b
    ra, nb = raw.unwrapped.builder.as_dict(a), builder.as_dict(b)
    for name in ("herd_center", "robots", "goal", "path_point", "path_ahead", "danger"):
        np.testing.assert_allclose(nb[name], ra[name] * length / diagonal, rtol=1e-5)
    np.testing.assert_allclose(nb["herd_spread"], ra["herd_spread"] * length / 16.0, rtol=1e-5)
    np.testing.assert_allclose(nb["path_deviation"], ra["path_deviation"] / 2, rtol=1e-5)
    for name in ("velocity", "herd_velocity", "path_tangent", "path_progress", "time"):
        np.testing.assert_array_equal(nb[name], ra[name])
    assert norm.observation_space.contains(b)


def test_normalized_bounds_are_tight_and_a_far_robot_saturates_at_them(world_file):
    env = make(world_file(), observation_scale="normalized")
    low, high = env.observation_space.low, env.observation_space.high
    assert set(low.tolist()) == {-1.0, 0.0} and set(high.tolist()) == {1.0}
    env.reset(seed=0)
    for _ in range(119):
        obs, *_ = env.step(np.array([-1.0, -1.0]))    # 2 m/s away from the map, 119 s
    blocks = env.unwrapped.builder.as_dict(obs)
    assert env.observation_space.contains(obs)
    assert blocks["goal"].max() == 1.0               # the goal is more than a diagonal away
