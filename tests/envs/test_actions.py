"""Action scaling: clip, then lo + (u + 1)(hi - lo) / 2 -- exact at -1, 0, 1."""

import numpy as np
import pytest

from dt_drake.core.config import ConfigError
from dt_drake.task.actions import ActionMap, scale
from dt_drake.task.config import ActionConfig, EnvConfig, FlatTerrainEnvConfig, omega_upper_bound


def test_scale_function():
    assert scale(np.array([-1.0, 0.0, 1.0]), 0.5, 4.0).tolist() == [0.5, 2.25, 4.0]
    assert scale(np.array([-3.0, 7.0]), 0.0, 40.0).tolist() == [0.0, 40.0]  # clipped


def test_gap_action_ends_and_middle():
    m = ActionMap(EnvConfig().action)
    for u, (mu, om, xo) in ((-1.0, (0.5, 0.0, -0.07)), (0.0, (2.25, 20.0, 0.0)),
                            (1.0, (4.0, 40.0, 0.07))):
        a, _ = m.sanitize(np.full(12, u))
        got = m.drive(a)
        assert got[0].tolist() == [mu] * 4
        assert got[1].tolist() == [om] * 4
        assert got[2].tolist() == [xo] * 4


def test_block_layout():
    m = ActionMap(EnvConfig().action)
    a = np.concatenate([np.full(4, -1.0), np.full(4, 1.0), np.array([-1.0, 0.0, 1.0, 0.0])])
    mu, om, xo = m.drive(a)
    assert mu.tolist() == [0.5] * 4 and om.tolist() == [40.0] * 4
    assert xo.tolist() == [-0.07, 0.0, 0.07, 0.0]


def test_flat_omega_bound_follows_v_des():
    cfg = FlatTerrainEnvConfig()
    assert cfg.action.size == 8
    v_range = cfg.episode.v_des_range  # trot: [0.9, 2.1], omega_max 30 -> 70
    assert omega_upper_bound(cfg.action, 0.9, v_range) == 30.0
    assert omega_upper_bound(cfg.action, 2.1, v_range) == pytest.approx(70.0)
    assert omega_upper_bound(cfg.action, 1.5, v_range) == pytest.approx(50.0)
    m = ActionMap(cfg.action)
    m.set_omega_max(50.0)
    lo, mid, hi = (m.drive(np.full(8, u)) for u in (-1.0, 0.0, 1.0))
    assert lo[1].tolist() == [0.0] * 4 and mid[1].tolist() == [25.0] * 4
    assert hi[1].tolist() == [50.0] * 4
    assert lo[2].tolist() == hi[2].tolist() == [0.0] * 4  # x_off held at 0 on flat terrain


def test_walk_schedule():
    from dt_drake.task.config import FlatWalkEnvConfig

    cfg = FlatWalkEnvConfig()
    assert cfg.scenario.cpg.gait == "walk"
    assert omega_upper_bound(cfg.action, 0.3, cfg.episode.v_des_range) == 23.0
    assert omega_upper_bound(cfg.action, 1.0, cfg.episode.v_des_range) == pytest.approx(60.0)


def test_nonfinite_actions():
    m = ActionMap(ActionConfig())
    a, flagged = m.sanitize([np.nan, np.inf, -np.inf, 1.0] + [0.5] * 8)
    assert flagged and a[:4].tolist() == [0.0, 0.0, 0.0, 1.0]
    a, flagged = m.sanitize([0.5] * 12)
    assert not flagged
    strict = ActionMap(ActionConfig(nonfinite="raise"))
    with pytest.raises(ValueError, match="non-finite"):
        strict.sanitize([np.nan] * 12)
    with pytest.raises(ValueError, match="expected 12"):
        m.sanitize([0.0] * 8)
    with pytest.raises(ConfigError):
        ActionConfig(nonfinite="ignore").validate()


def test_env_nan_action_is_replaced(gap_env):
    gap_env.reset(seed=0)
    _, reward, terminated, truncated, info = gap_env.step(np.full(12, np.nan, dtype=np.float32))
    assert info["action_nonfinite"] is True and np.isfinite(reward)
    assert info["mu"].tolist() == [2.25] * 4 and not truncated


def test_action_scale_multiplies_the_raw_action_before_the_clip():
    """action.scale 0.25 (the official Isaac code's): the action space is [-4, 4], u = clip(0.25 a,
    -1, 1) spans the ranges, and a batch of actions (the batched engine) maps row by row."""
    cfg = ActionConfig(scale=0.25, mu_range=[1.0, 16.0], omega_range=[-5.0, 40.0])
    cfg.validate()
    m = ActionMap(cfg)
    assert m.bound == 4.0
    a, _ = m.sanitize(np.array([-9.0, -4.0, 0.0, 2.0] * 3))
    assert a[:4].tolist() == [-4.0, -4.0, 0.0, 2.0]
    mu, om, xo = m.drive(a)
    assert mu.tolist() == [1.0, 1.0, 8.5, 12.25]  # 1 + (u + 1) 7.5 at u = -1, -1, 0, 0.5
    assert om.tolist() == [-5.0, -5.0, 17.5, 28.75]  # a negative omega at the low end
    assert xo.tolist() == pytest.approx([-0.07, -0.07, 0.0, 0.035])
    batch = np.random.default_rng(0).uniform(-6, 6, (5, 12))
    u = m.normalised(batch)
    for row, u_row in zip(batch, u):
        assert np.array_equal(u_row, m.normalised(m.sanitize(row)[0]))
        assert np.array_equal(np.concatenate(m.drive(row)), m.low + (u_row + 1.0) * m._half)
    # the default keeps a in [-1, 1]: u = a
    plain = ActionMap(ActionConfig())
    assert plain.bound == 1.0 and np.array_equal(plain.normalised(batch), np.clip(batch, -1, 1))
    with pytest.raises(ConfigError, match="action.scale"):
        ActionConfig(scale=0.0).validate()
