"""gymnasium's and SB3's env checkers on both registered ids (defaults: the paper's values)."""

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from dt_drake.envs import ENV_IDS


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_checkers_pass(env_id):
    env = gym.make(env_id, episode__duration=0.5)
    with warnings.catch_warnings():
        # The observation Box is unbounded on purpose (velocities, distances): that is a warning.
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum).*")
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_spaces():
    gap = gym.make("dt_drake/GapCrossing-v0")
    flat = gym.make("dt_drake/FlatTerrain-v0")
    assert gap.action_space.shape == (12,) and flat.action_space.shape == (8,)
    assert (gap.action_space.low == -1).all() and (gap.action_space.high == 1).all()
    # blind (70 with a 12-action) + all-feet distances (8); flat: blind with an 8-action
    assert gap.observation_space.shape == (78,)
    assert flat.observation_space.shape == (66,)
    obs, _ = gap.reset(seed=1)
    assert obs.dtype == gap.observation_space.dtype and gap.observation_space.contains(obs)
