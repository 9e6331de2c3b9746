"""reset(seed) reproducibility: terrain, initial state and trajectory, exactly."""

import gymnasium as gym
import numpy as np

ALL_RANDOMISATION = {
    "randomisation.friction": [0.5, 1.0], "randomisation.added_base_mass": [-0.5, 1.0],
    "randomisation.base_com_offset": [0.02, 0.01, 0.01], "randomisation.pd_gain_scale": [0.8, 1.2],
    "randomisation.observation_noise": {"joint_vel": 0.05, "base_ang_vel": 0.02},
    "randomisation.action_latency_steps": [0, 2], "randomisation.push_force": [20.0, 60.0],
    "randomisation.push_interval": [0.05, 0.1], "randomisation.push_duration": 0.03,
}


def rollout(env, seed, n=12):
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(123)
    out = [obs]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return info, np.array(out), np.array(rewards)


def test_same_seed_same_episode(gap_env):
    info_a, obs_a, r_a = rollout(gap_env, 7)
    rollout(gap_env, 8)  # something else in between
    info_b, obs_b, r_b = rollout(gap_env, 7)
    assert info_a["gaps"] == info_b["gaps"] and info_a["terrain_seed"] == info_b["terrain_seed"]
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(r_a, r_b)
    info_c, obs_c, _ = rollout(gap_env, 8)
    assert info_c["gaps"] != info_a["gaps"]
    assert not np.array_equal(obs_c[0], obs_a[0])  # different initial CPG amplitudes


def test_seeded_with_all_randomisation():
    env = gym.make("dt_drake/FlatTerrain-v0", **ALL_RANDOMISATION)
    info_a, obs_a, r_a = rollout(env, 3, n=15)
    info_b, obs_b, r_b = rollout(env, 3, n=15)
    assert info_a["randomisation"] == info_b["randomisation"]
    assert set(info_a["randomisation"]) == {"friction", "added_base_mass", "base_com_offset",
                                            "pd_gain_scale"}
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(r_a, r_b)
    info_c, obs_c, _ = rollout(env, 4, n=2)
    assert info_c["randomisation"] != info_a["randomisation"]
    env.close()


def test_terrain_pool_reuses_diagrams():
    env = gym.make("dt_drake/GapCrossing-v0", episode__terrain_pool=2,
                   episode__terrain_cache_size=2).unwrapped
    seeds = {env.reset(seed=s)[1]["terrain_seed"] for s in range(8)}
    assert seeds <= {0, 1}
    assert len(env._cache) <= 2
    env.close()
