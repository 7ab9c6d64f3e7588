"""rapidadapt.gym: every registered environment passes Gymnasium's checker with no warning; a step
is the C++ loop's tick; play() drives an environment from (synthetic) key presses."""
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import rapidadapt as ra  # noqa: E402
import rapidadapt.gym as ra_gym  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402


def test_one_ranges_and_one_states_environment_per_builtin_scenario():
    ids = ra_gym.env_ids()
    assert len(ids) == len(set(ids)) == 2 * len(ra.scenario_names())
    assert "rapidadapt/PolicyStatic-v0" in ids and "rapidadapt/PreferenceCorridorDiscrete-v0" in ids
    assert all(i in gymnasium.registry for i in ids)


@pytest.mark.parametrize("env_id", ra_gym.env_ids())
def test_check_env_passes_with_no_warning(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(env_id, render_mode="rgb_array")
        check_env(env.unwrapped)
        env.close()
    assert [str(w.message) for w in caught] == []


def test_spaces():
    env = gymnasium.make("rapidadapt/PolicyStatic-v0").unwrapped
    assert env.action_space == gymnasium.spaces.Discrete(3)
    assert env.observation_space.shape == (8,) and env.observation_space.dtype == np.float32
    assert float(env.observation_space.high[0]) == 5.0
    discrete = gymnasium.make("rapidadapt/PolicyStaticDiscrete-v0").unwrapped
    world = ra.scenario("policy_static").world  # the scenario's discretizer: near, mid, far
    assert list(discrete.observation_space.nvec) == [world.discretizer.cardinality(i) for i in range(8)]
    obs, info = discrete.reset(seed=1)
    assert obs.dtype == np.int64 and obs in discrete.observation_space and info["belief"].shape == (3,)
    same = gymnasium.make("rapidadapt/PolicyStatic-v0", observation="states").unwrapped
    assert same.observation_space == discrete.observation_space
    with pytest.raises(ValueError, match="allowed are ranges, states"):
        ra_gym.RapidAdaptEnv("policy_static", observation="pixels")


def test_a_step_is_the_loops_tick_driven_by_the_action():
    """Driving with the scripted user's own commands gives the run of `rapidadapt run`, tick for tick."""
    reference = ra.scenario("policy_static", seed=5).run(20.0)
    env = gymnasium.make("rapidadapt/PolicyStatic-v0", max_episode_steps=None).unwrapped
    obs, info = env.reset(seed=5)
    np.testing.assert_array_equal(obs, reference["ranges"][0].astype(np.float32))
    reset_keys = set(info)
    total = 0.0
    for k in range(len(reference["time"])):
        obs, reward, terminated, truncated, info = env.step(int(reference["command"][k]))
        total += reward
        assert not terminated and not truncated
        assert info["time"] == reference["time"][k]
        np.testing.assert_array_equal(info["pose"], reference["pose"][k])
        np.testing.assert_array_equal(info["belief"], reference["belief"][k])
        assert info["demonstration"] == reference["demonstrated"][k] == reference["command"][k]
        assert info["intended"] == reference["intended"][k] and info["predicted"] == reference["predicted"][k]
        assert info["prior_kept"] == reference["prior_kept"][k]
        assert set(info) == reset_keys
        if k + 1 < len(reference["time"]):
            np.testing.assert_array_equal(obs, reference["ranges"][k + 1].astype(np.float32))
    assert total == len(reference["time"])  # agreeing with the user on every tick
    rewards = []
    for action in np.random.default_rng(0).integers(0, 3, 30).tolist():
        obs, reward, _, _, info = env.step(action)
        assert reward == float(action == info["intended"])
        rewards.append(reward)
    assert 0 < sum(rewards) < 30


def test_episodes_end_at_the_goal_or_the_duration():
    env = gymnasium.make("rapidadapt/PolicyStatic-v0", duration_s=1.0).unwrapped
    env.reset(seed=0)
    flags = [env.step(0)[2:4] for _ in range(20)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])
    # a preference trial driven as the user drives it reaches the goal: terminated
    env = gymnasium.make("rapidadapt/PreferenceCorridor-v0").unwrapped
    obs, info = env.reset(seed=1)
    user = env._user
    action, steps = 0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        command = user.last_decision
        action = command if command >= 0 else 0
        if terminated or truncated:
            break
    assert terminated and not truncated and steps < env.max_steps


def test_render_is_the_worlds_image():
    env = gymnasium.make("rapidadapt/PreferenceTjunction-v0", render_mode="rgb_array").unwrapped
    env.reset(seed=2)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    np.testing.assert_array_equal(frame, env._scenario.world.render(scale=env.render_scale))


PLAY = """
import os
import pygame
import gymnasium
from gymnasium.utils.play import play
import rapidadapt.gym

env = gymnasium.make("rapidadapt/PolicyStatic-v0", render_mode="rgb_array")
keys = env.unwrapped.get_keys_to_action()
assert keys[(pygame.K_LEFT,)] == 1 and keys[(ord("d"),)] == 2 and keys[(pygame.K_UP,)] == 0
actions = []

def callback(obs, next_obs, action, reward, terminated, truncated, info):
    actions.append(action)
    if len(actions) == 3:
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LEFT))
    elif len(actions) == 8:
        pygame.event.post(pygame.event.Event(pygame.KEYUP, key=pygame.K_LEFT))
    elif len(actions) == 12:
        pygame.event.post(pygame.event.Event(pygame.QUIT))

play(env, keys_to_action=keys, noop=0, fps=1000, callback=callback)
print("actions", *actions)
"""


def test_play_drives_it_with_the_keyboard():
    """gymnasium.utils.play.play with a headless display (SDL's dummy driver), in its own process
    (play sets up pygame and matplotlib globally); the callback presses and releases the left arrow."""
    pytest.importorskip("pygame")
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"}
    done = subprocess.run([sys.executable, "-c", PLAY], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    actions = [int(a) for a in done.stdout.split("actions", 1)[1].split()]
    assert len(actions) == 12 and actions[0] == 0 and 1 in actions and actions[-1] == 0
