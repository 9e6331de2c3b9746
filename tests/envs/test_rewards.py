"""Each reward term against a hand computation on crafted signals."""

import math

import numpy as np
import pytest

from dt_drake.core.config import ConfigError
from dt_drake.task import rewards
from dt_drake.task.config import EnvConfig, FlatTerrainEnvConfig, RewardConfig


def signals(**kw):
    base = dict(dx=0.004, dt=0.01, v_des=1.0, d_max=0.01, joint_torque=np.zeros(12),
                joint_vel=np.zeros(12), prev_joint_vel=np.zeros(12), contact_forces=np.zeros(4),
                roll_pitch=np.zeros(2), base_velocity=np.zeros(3), action=np.zeros(12),
                prev_action=np.zeros(12))
    base.update(kw)
    return rewards.RewardSignals(**base)


CFG = RewardConfig()


def test_forward_progress_is_clipped():
    assert rewards.forward_progress(signals(dx=0.004), CFG) == 0.004
    assert rewards.forward_progress(signals(dx=0.03), CFG) == 0.01
    assert rewards.forward_progress(signals(dx=-0.02), CFG) == -0.02


def test_velocity_tracking():
    # v = dx / dt = 0.5 m/s, v_des = 1: exp(-0.25 / 0.25) = e^-1
    assert rewards.velocity_tracking(signals(dx=0.005), CFG) == pytest.approx(math.exp(-1.0))
    assert rewards.velocity_tracking(signals(dx=0.01), CFG) == pytest.approx(1.0)


def test_power_modes():
    tau = np.array([2.0, -3.0] + [0.0] * 10)
    qd = np.array([1.0, 1.0] + [0.0] * 10)
    prev = np.array([3.0, 0.0] + [0.0] * 10)
    s = signals(joint_torque=tau, joint_vel=qd, prev_joint_vel=prev)
    assert rewards.power(s, RewardConfig(power_mode="power")) == pytest.approx(1.0)  # |2 - 3|
    assert rewards.power(s, RewardConfig(power_mode="abs_power")) == pytest.approx(5.0)
    # |2 * (1 - 3) + (-3) * (1 - 0)| = 7
    assert rewards.power(s, RewardConfig(power_mode="paper_formula")) == pytest.approx(7.0)


def test_peak_contact_force():
    s = signals(contact_forces=np.array([100.0, 180.0, 200.0, 400.0]))
    assert rewards.peak_contact_force(s, CFG) == pytest.approx(20.0 + 220.0)


def test_base_orientation():
    s = signals(roll_pitch=np.array([0.3, -0.4]))
    assert rewards.base_orientation(s, CFG) == pytest.approx(0.5)


def test_action_rate():
    a, prev = np.zeros(12), np.zeros(12)
    a[0], a[5], prev[5] = 1.0, -0.5, 0.5
    assert rewards.action_rate(signals(action=a, prev_action=prev), CFG) == pytest.approx(2.0)
    assert "action_rate" not in RewardConfig().weights  # off in the paper's rewards


def test_weighted_sum_and_skipped_terms():
    s = signals(dx=0.02, contact_forces=np.array([0.0, 0.0, 0.0, 280.0]),
                roll_pitch=np.array([0.3, 0.4]))
    weights = {"forward_progress": 8.0, "peak_contact_force": -0.0001, "power": 0.0,
               "base_orientation": -0.25}
    total, terms = rewards.compute_reward(weights, s, CFG)
    assert set(terms) == {"forward_progress", "peak_contact_force", "base_orientation"}
    assert terms["forward_progress"] == pytest.approx(0.08)
    assert terms["peak_contact_force"] == pytest.approx(-0.01)
    assert terms["base_orientation"] == pytest.approx(-0.125)
    assert total == pytest.approx(sum(terms.values()))


def test_default_weights_are_the_papers():
    assert EnvConfig().reward.weights == {"forward_progress": 8.0, "peak_contact_force": -0.0001,
                                          "power": -0.00001, "base_orientation": -0.25}
    assert FlatTerrainEnvConfig().reward.weights == {
        "forward_progress": 0.03, "velocity_tracking": 0.03, "power": -0.00001,
        "base_orientation": -0.02}


def test_unknown_term_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown reward term"):
        RewardConfig(weights={"speed": 1.0}).validate()


def test_env_reward_matches_terms(gap_env):
    """In the env, the step reward is the sum of info["reward_terms"], and the forward-progress
    term is weight * min(dx, v_des * 0.01) of the base displacement."""
    obs, info = gap_env.reset(seed=4)
    x_prev = 0.0
    for _ in range(5):
        _, reward, _, _, info = gap_env.step(np.zeros(12))
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
        dx = info["base_x"] - x_prev if x_prev else None
        if dx is not None:
            assert info["reward_terms"]["forward_progress"] == pytest.approx(8.0 * min(dx, 0.01))
        x_prev = info["base_x"]


def test_env_action_rate_term_uses_the_clipped_actions():
    import gymnasium as gym

    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=0.1,
                   overrides=["reward.weights.action_rate=-0.01"])
    env.reset(seed=0)
    prev = np.zeros(12)
    for a in (np.full(12, 0.5), np.full(12, 2.0), np.full(12, -0.5)):
        _, reward, _, _, info = env.step(a)
        clipped = np.clip(a, -1.0, 1.0)
        assert info["reward_terms"]["action_rate"] == pytest.approx(
            -0.01 * float(np.sum((clipped - prev) ** 2)))
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
        prev = clipped
    env.close()


def test_every_term_of_a_batch_equals_each_robots_term():
    """compute_reward on (N, ...) signals (the batched engine) gives each robot's reward."""
    import dataclasses

    from dt_drake.task.config import RewardConfig
    from dt_drake.task.rewards import TERMS, RewardSignals, compute_reward

    rng = np.random.default_rng(1)
    n = 4
    batch = RewardSignals(dx=rng.normal(0.01, 0.01, n), dt=0.01, v_des=rng.uniform(0.5, 2, n),
                          d_max=rng.uniform(0.005, 0.02, n), joint_torque=rng.normal(size=(n, 12)),
                          joint_vel=rng.normal(size=(n, 12)), prev_joint_vel=rng.normal(size=(n, 12)),
                          contact_forces=rng.uniform(0, 400, (n, 4)),
                          roll_pitch=rng.normal(0, 0.2, (n, 2)),
                          base_velocity=rng.normal(0.8, 0.3, (n, 3)),
                          action=rng.uniform(-1, 1, (n, 12)),
                          prev_action=rng.uniform(-1, 1, (n, 12)))
    weights = {name: 1.0 + i for i, name in enumerate(TERMS)}
    for mode in ("power", "abs_power", "paper_formula"):
        cfg = dataclasses.replace(RewardConfig(), power_mode=mode)
        total, terms = compute_reward(weights, batch, cfg)
        assert np.shape(total) == (n,)
        for k in range(n):
            one = RewardSignals(**{f.name: (getattr(batch, f.name)[k]
                                            if np.ndim(getattr(batch, f.name)) else
                                            getattr(batch, f.name))
                                   for f in dataclasses.fields(batch)})
            t1, terms1 = compute_reward(weights, one, cfg)
            assert isinstance(t1, float) and t1 == pytest.approx(total[k], rel=1e-12)
            for name in terms1:
                assert terms1[name] == pytest.approx(terms[name][k], rel=1e-12)


def test_gravity_terms_are_the_projected_gravity_of_the_base_rotation():
    """gravity_xy = g_x^2 + g_y^2 and gravity_z = (g_z + 1)^2 of gravity's unit vector in the base
    frame (g = R^T (0, 0, -1)), from the roll and pitch alone: yaw changes neither."""
    from pydrake.math import RollPitchYaw

    from dt_drake.core import robot_state

    for rpy in ((0.3, -0.2, 0.0), (0.3, -0.2, 2.5), (-0.7, 0.5, -1.0), (0.0, 0.0, 1.0)):
        R = RollPitchYaw(*rpy).ToRotationMatrix().matrix()
        g = R.T @ np.array([0.0, 0.0, -1.0])
        s = signals(roll_pitch=robot_state.rpy_from_rotation(R)[:2])
        assert rewards.gravity_xy(s, CFG) == pytest.approx(g[0] ** 2 + g[1] ** 2, abs=1e-12)
        assert rewards.gravity_z(s, CFG) == pytest.approx((g[2] + 1.0) ** 2, abs=1e-12)
    assert rewards.gravity_xy(signals(), CFG) == rewards.gravity_z(signals(), CFG) == 0.0


def test_base_velocity_tracking_uses_the_base_frame_xy_velocity():
    # error (1 - 0.5, 0 - 0.5): exp(-0.5 / 0.25) = e^-2; the vertical velocity does not count
    s = signals(base_velocity=np.array([0.5, 0.5, 3.0]))
    assert rewards.base_velocity_tracking(s, CFG) == pytest.approx(math.exp(-2.0))
    assert rewards.base_velocity_tracking(signals(base_velocity=np.array([1.0, 0.0, -1.0])),
                                          CFG) == 1.0


def test_forward_progress_past_the_clip_costs_the_overspeed_slope():
    official = RewardConfig(v_max=1.2, overspeed_slope=0.13)
    s = signals(dx=0.02, d_max=0.012)
    assert rewards.forward_progress(s, official) == pytest.approx(0.012 - 0.13 * 0.008)
    assert rewards.forward_progress(signals(dx=0.01, d_max=0.012), official) == 0.01
    assert rewards.forward_progress(s, CFG) == 0.012  # slope 0: the paper's plain clip
    with pytest.raises(ConfigError, match="reward.overspeed_slope"):
        RewardConfig(overspeed_slope=-0.1).validate()


def test_official_reward_of_a_batch_equals_each_robots():
    """The official setting's weights and options (gap_crossing_official.yaml) on (N, ...)
    signals, as the batched engine computes them, give each robot's terms."""
    import dataclasses

    from dt_drake.training.config import load_train_config
    from dt_drake.training.train import resolved_env_config
    from tests.conftest import REPO

    cfg = resolved_env_config(load_train_config(
        REPO / "training" / "configs" / "gap_crossing_official.yaml")).reward
    rng = np.random.default_rng(2)
    n = 5
    batch = rewards.RewardSignals(
        dx=rng.normal(0.012, 0.004, n), dt=0.01, v_des=rng.uniform(1.0, 1.243, n),
        d_max=np.full(n, 0.012), joint_torque=rng.normal(0, 10, (n, 12)),
        joint_vel=rng.normal(0, 5, (n, 12)), prev_joint_vel=rng.normal(0, 5, (n, 12)),
        contact_forces=rng.uniform(0, 400, (n, 4)), roll_pitch=rng.normal(0, 0.3, (n, 2)),
        base_velocity=rng.normal(1.0, 0.3, (n, 3)), action=rng.uniform(-4, 4, (n, 12)),
        prev_action=rng.uniform(-4, 4, (n, 12)))
    total, terms = rewards.compute_reward(cfg.weights, batch, cfg)
    assert set(terms) == {"forward_progress", "gravity_xy", "gravity_z", "power",
                          "peak_contact_force", "base_velocity_tracking"}
    assert (batch.dx > batch.d_max).any() and (batch.dx < batch.d_max).any()  # both sides
    for k in range(n):
        one = rewards.RewardSignals(**{f.name: np.asarray(getattr(batch, f.name))[k]
                                       if np.ndim(getattr(batch, f.name)) else
                                       getattr(batch, f.name)
                                       for f in dataclasses.fields(batch)})
        t1, terms1 = rewards.compute_reward(cfg.weights, one, cfg)
        assert isinstance(t1, float) and t1 == pytest.approx(total[k], rel=1e-12)
        for name, value in terms1.items():
            assert isinstance(value, float) and value == pytest.approx(terms[name][k], rel=1e-12)
