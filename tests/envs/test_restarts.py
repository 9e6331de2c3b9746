"""Run-up restarts (dt_drake.envs.restarts, the aid dt_drake.envs.aids.RunUpRestartsAid): an
episode restarted from a snapshot continues the saved one exactly; standard episodes keep their
draws; bad settings are refused."""

import gymnasium as gym
import numpy as np
import pytest

from dt_drake.core.config import ConfigError
from dt_drake.envs.aids import (CurriculumConfig, GapCurriculum, RunUpRestartsAid,
                                RunUpRestartsConfig)

GAP = "dt_drake/GapCrossing-v0"
# A curriculum whose level 1 is the 10-12 cm gaps: update_aid("curriculum", level=1) is a
# curriculum step.
CURRICULUM = GapCurriculum(CurriculumConfig(gap_widths=[[0.14, 0.20], [0.1, 0.12]]))


def restarts(probability, low, high, confirm_steps=0, capacity=32):
    return RunUpRestartsAid(RunUpRestartsConfig(probability, [low, high], capacity,
                                                confirm_steps))


def action(k: int) -> np.ndarray:
    """A drive that changes every control step and walks the robot slowly forward."""
    a = np.zeros(12, np.float32)
    a[:4] = 0.5 + 0.2 * np.sin(0.3 * k + np.arange(4))
    a[4:8] = 0.3 + 0.1 * np.cos(0.2 * k)
    a[8:] = 0.1 * np.sin(0.1 * k)
    return a


@pytest.fixture(scope="module")
def env():
    env = gym.make(GAP, scenario__plant_config__time_step=0.005, episode__duration=1.0)
    yield env
    env.close()


def test_a_restart_continues_the_saved_episode_exactly(env):
    u = env.unwrapped
    u.use_aids([CURRICULUM, restarts(1.0, 0.02, 0.02)])
    obs, info = env.reset(seed=3)
    assert info["restart_time"] is None  # nothing saved yet: a standard episode
    gaps = info["gaps"]
    trace = {}
    for k in range(70):
        obs, reward, terminated, truncated, step_info = env.step(action(k))
        trace[round(step_info["t"], 6)] = (obs, reward, step_info["base_x"])
        assert not (terminated or truncated)
    obs0, info = env.reset(seed=99)  # another seed: the terrain is the snapshot's
    t0 = info["restart_time"]
    assert t0 is not None and 0.0 < t0 < 0.7 and info["gaps"] == gaps
    saved_obs, _, saved_x = trace[round(t0, 6)]
    assert saved_x >= 0.02  # saved when the base first passed the save line
    np.testing.assert_array_equal(obs0, saved_obs)
    for k in range(round(t0 / 0.01), 70):
        obs, reward, *_, step_info = env.step(action(k))
        expected_obs, expected_reward, _ = trace[round(step_info["t"], 6)]
        np.testing.assert_array_equal(obs, expected_obs)
        assert reward == expected_reward
    u.update_aid("curriculum", level=1)  # new terrains: the old snapshots are dropped
    _, info = env.reset(seed=5)
    assert info["restart_time"] is None


def test_a_snapshot_is_kept_once_its_episode_survives_confirm_steps(env):
    env.unwrapped.use_aids([restarts(1.0, 0.02, 0.02, confirm_steps=20)])

    def run_to_line(seed):
        _, info = env.reset(seed=seed)
        assert info["restart_time"] is None
        k = 0
        while True:
            *_, step_info = env.step(action(k))
            k += 1
            if step_info["base_x"] >= 0.02:
                return k, step_info["t"]

    k, _ = run_to_line(3)
    for j in range(19):  # 19 steps past the line: the snapshot is still pending
        env.step(action(k + j))
    k, saved_t = run_to_line(4)  # so this episode is a standard one
    for j in range(20):
        env.step(action(k + j))
    _, info = env.reset(seed=5)
    assert info["restart_time"] == pytest.approx(saved_t)  # the line's time, kept 20 steps on


def test_a_snapshot_confirmed_after_a_curriculum_step_is_not_restored_into_the_rebuilt_terrain():
    """A snapshot pending when the gap widths change is confirmed after the buffer was cleared;
    the next reset rebuilds the same terrain seed with the new widths (new geometry ids), so it
    must not restore that snapshot there (session 12's training run died on exactly this)."""
    env = gym.make(GAP, scenario__plant_config__time_step=0.005, episode__duration=1.0,
                   episode__terrain_pool=1)
    u = env.unwrapped
    u.use_aids([CURRICULUM, restarts(1.0, 0.02, 0.02, confirm_steps=5)])
    env.reset(seed=3)
    k = 0
    while env.step(action(k))[4]["base_x"] < 0.02:  # the snapshot is taken, and pending
        k += 1
    u.update_aid("curriculum", level=1)
    for j in range(1, 10):  # confirmed into the (cleared) buffer
        env.step(action(k + j))
    for seed in (4, 5):  # 4 rebuilds the terrain seed with the new widths; 5 finds it built
        _, info = env.reset(seed=seed)  # but not as the Diagram the snapshot was taken in
        assert info["restart_time"] is None
        assert all(0.1 <= b - a <= 0.12 for a, b in info["gaps"])
        env.step(action(0))  # short of the save line: no snapshot of the new terrain
    for j in range(30):  # a standard episode on the new terrain
        *_, terminated, truncated, _ = env.step(action(j))
        assert not (terminated or truncated)
    env.close()


def test_a_restart_among_the_gaps_counts_only_the_gaps_ahead_of_it():
    # 2 cm gaps after a 0.3 m run-up: a strong open-loop drive crosses them all in 2 s.
    env = gym.make(GAP, scenario__plant_config__time_step=0.005, episode__duration=2.0,
                   scenario__terrain__run_up=0.3, scenario__terrain__gap_width_min=0.02,
                   scenario__terrain__gap_width_max=0.02)
    env.unwrapped.use_aids([restarts(1.0, 0.35, 0.35)])  # past the first gap's far edge, 0.32 m
    drive = np.r_[np.ones(4), np.full(4, 0.6), np.zeros(4)].astype(np.float32)

    def run():
        while True:
            *_, terminated, truncated, info = env.step(drive)
            if terminated or truncated:
                return info["episode_metrics"]

    _, info = env.reset(seed=3)
    assert info["restart_time"] is None and info["gaps"][0][1] == pytest.approx(0.32)
    standard = run()
    assert (standard["gaps_total"], standard["gaps_crossed"]) == (4, 4)
    _, info = env.reset(seed=3)
    assert info["restart_time"] is not None  # from the snapshot at x >= 0.35 m
    restarted = run()
    assert (restarted["gaps_total"], restarted["gaps_crossed"]) == (3, 3)
    env.close()


def test_standard_episodes_keep_their_draws():
    plain = gym.make(GAP, scenario__plant_config__time_step=0.005, episode__duration=0.05)
    with_restarts = gym.make(GAP, scenario__plant_config__time_step=0.005, episode__duration=0.05)
    with_restarts.unwrapped.use_aids([restarts(0.0, 0.5, 1.0)])
    for seed in (1, 2):
        obs_a, info_a = plain.reset(seed=seed)
        obs_b, info_b = with_restarts.reset(seed=seed)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert info_a["gaps"] == info_b["gaps"] and info_b["restart_time"] is None
    plain.close()
    with_restarts.close()


def test_bad_restart_settings_are_refused(env):
    u = env.unwrapped
    before = u.aids
    with pytest.raises(ConfigError, match="run_up_restarts.probability: must lie in"):
        u.use_aids([restarts(1.5, 0.5, 1.0)])
    with pytest.raises(ConfigError, match="run_up_restarts.save_x: .* low <= high"):
        u.use_aids([restarts(0.5, 1.0, 0.5)])
    with pytest.raises(ConfigError, match="run_up_restarts.confirm_steps: must be a whole number "
                                          ">= 0"):
        u.use_aids([restarts(0.5, 0.5, 1.0, confirm_steps=-1)])
    randomised = gym.make(GAP, randomisation__friction=[0.6, 1.0])
    with pytest.raises(ConfigError, match="run_up_restarts: not with dynamics randomisation "
                                          r"\(friction\)"):
        randomised.unwrapped.use_aids([restarts(0.5, 0.5, 1.0)])
    randomised.close()
    flat = gym.make("dt_drake/FlatTerrain-v0")
    with pytest.raises(ConfigError, match="run_up_restarts: this env's terrain has no run-up"):
        flat.unwrapped.use_aids([restarts(0.5, 0.5, 1.0)])
    flat.close()
    assert u.aids is before  # a refused list leaves the env's aids as they were
