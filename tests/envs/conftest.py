import warnings

import pytest

import dt_drake.envs  # noqa: F401  (registers the ids)

warnings.filterwarnings("ignore", message=".*half spaces are not currently supported.*")


@pytest.fixture(scope="module")
def gap_env():
    import gymnasium as gym

    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=0.3)
    yield env
    env.close()


@pytest.fixture(scope="module")
def flat_env():
    import gymnasium as gym

    env = gym.make("dt_drake/FlatTerrain-v0", episode__duration=0.3)
    yield env
    env.close()
