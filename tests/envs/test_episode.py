"""Episode semantics: falls terminate, the time limit and physics failures truncate,
metrics at the end."""

import gymnasium as gym
import numpy as np
import pytest

from dt_drake.core import cpg, gaits, robot_state
from dt_drake.core.config import ConfigError
from dt_drake.envs.aids import CouplingAssist, RandomPhases, StartXRange


def fallen_state(env):
    """On its back: rolled over (roll = pi), the trunk box resting on the ground, legs in the air.
    """
    x = env.unwrapped.locomotion.initial_robot_state()
    x[robot_state.QUAT] = (0.0, 1.0, 0.0, 0.0)
    x[robot_state.POS] = (0.0, 0.0, 0.05)
    return x


def test_trunk_on_ground_terminates(gap_env):
    gap_env.reset(seed=0)
    gap_env.unwrapped.set_robot_state(fallen_state(gap_env))
    _, _, terminated, truncated, info = gap_env.step(np.zeros(12))
    assert terminated and not truncated
    assert info["termination_reason"] == "fall"
    assert info["episode_metrics"]["fell"] is True
    with pytest.raises(RuntimeError, match="reset"):
        gap_env.step(np.zeros(12))


def test_trunk_contact_terminates_without_height_rule():
    env = gym.make("dt_drake/FlatTerrain-v0", episode__fall_height=0.0)
    env.reset(seed=0)
    env.unwrapped.set_robot_state(fallen_state(env))
    _, _, terminated, _, info = env.step(np.zeros(8))
    assert terminated and info["termination_reason"] == "trunk_contact"
    assert info["trunk_contact_force"] > 1.0


def test_time_limit_truncates_with_metrics(flat_env):
    obs, info = flat_env.reset(seed=1)
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = flat_env.step(np.zeros(8))
        steps += 1
        if terminated or truncated:
            break
    assert steps == 30 and truncated and not terminated  # 0.3 s at 100 Hz
    assert info["termination_reason"] == "time_limit"
    m = info["episode_metrics"]
    assert m["duration_s"] == pytest.approx(0.3) and m["fell"] is False
    for key in ("distance_m", "cot", "gaps_crossed", "peak_force_n", "mean_angular_velocity"):
        assert key in m
    assert info["t"] == pytest.approx(0.3)


def test_per_step_info(gap_env):
    _, info = gap_env.reset(seed=5)
    assert info["v_des"] == 1.0 and len(info["gaps"]) == 4
    _, _, _, _, info = gap_env.step(np.zeros(12))
    for key in ("reward_terms", "v_x", "v_des", "base_height", "base_x", "gap_index",
                "gaps_crossed", "mu", "omega", "x_offset", "t", "action_nonfinite"):
        assert key in info, key
    assert info["gap_index"] == -1 and info["gaps_crossed"] == 0


def test_physics_failure_is_truncated_with_reason(gap_env):
    obs0, _ = gap_env.reset(seed=0)
    obs1, *_ = gap_env.step(np.zeros(12))
    x = gap_env.unwrapped.locomotion.initial_robot_state()
    x[robot_state.JOINT_V] = 1e12  # the contact solver fails on this (a real RuntimeError)
    gap_env.unwrapped.set_robot_state(x)
    obs, reward, terminated, truncated, info = gap_env.step(np.zeros(12))
    assert truncated and not terminated and reward == 0.0
    assert info["termination_reason"] == "physics_error"
    assert "simulation failed" in info["physics_error"]
    np.testing.assert_array_equal(obs, obs1)  # the last valid observation
    # The env recovers on reset.
    obs2, _ = gap_env.reset(seed=0)
    np.testing.assert_array_equal(obs2, obs0)
    _, _, terminated, truncated, _ = gap_env.step(np.zeros(12))
    assert not (terminated or truncated)


def test_flat_v_des_resampled_and_option(flat_env):
    v = {flat_env.reset(seed=s)[1]["v_des"] for s in range(5)}
    assert len(v) == 5 and all(0.9 <= x <= 2.1 for x in v)
    _, info = flat_env.reset(seed=0, options={"v_des": 1.5})
    assert info["v_des"] == 1.5 and info["omega_max"] == pytest.approx(50.0)
    _, _, _, _, step_info = flat_env.step(np.ones(8))
    assert step_info["omega"] == pytest.approx([50.0] * 4)


def test_fixed_v_des_outside_the_range_keeps_the_trained_omega_schedule():
    env = gym.make("dt_drake/FlatTerrain-v0", episode__v_des=2.4, episode__duration=0.05)
    _, info = env.reset(seed=0)
    # f(v) = 30 + (70 - 30) / (2.1 - 0.9) (v - 0.9): 80 rad/s at 2.4 m/s.
    assert info["v_des"] == 2.4 and info["omega_max"] == pytest.approx(80.0)
    with pytest.raises(ConfigError, match="episode.v_des: must be >= 0"):
        gym.make("dt_drake/FlatTerrain-v0", episode__v_des=-1.0)



def _start_phases(env, seed):
    _, info = env.reset(seed=seed)
    u = env.unwrapped
    state = u._sim.locomotion.port("cpg_state").Eval(u.context)
    return info["randomisation"].get("initial_phases"), state[cpg.THETA]


def test_random_phase_share_starts_episodes_at_their_own_recorded_phases():
    """The training aid RandomPhases(1): every episode's oscillators start at its own random
    phases (in the context, not just reported); off, as in evaluation: at the gait's pattern,
    FlatTerrain's trot."""
    env = gym.make("dt_drake/FlatTerrain-v0", episode__duration=0.1)
    env.unwrapped.use_aids([RandomPhases(1.0)])
    drawn_a, theta_a = _start_phases(env, 0)
    drawn_b, theta_b = _start_phases(env, 1)
    np.testing.assert_allclose(theta_a, drawn_a, atol=1e-12)
    np.testing.assert_allclose(theta_b, drawn_b, atol=1e-12)
    assert np.ptp(np.subtract(drawn_a, drawn_b)) > 0.1  # not one pattern shifted
    assert _start_phases(env, 0)[0] == drawn_a  # seeded
    with pytest.raises(ConfigError, match="random_phase_share: must be in"):
        env.unwrapped.use_aids([RandomPhases(1.5)])
    env.close()
    plain = gym.make("dt_drake/FlatTerrain-v0", episode__duration=0.1)
    drawn, theta = _start_phases(plain, 0)
    assert drawn is None
    np.testing.assert_allclose(theta, np.mod(gaits.gait_phases("trot"), 2 * np.pi), atol=1e-12)
    plain.close()


def test_coupling_assist_couples_the_next_episodes_and_goes_away_at_zero():
    """CouplingAssist at "pronk", 1: from the next reset the uncoupled gap env's oscillators
    pull a random start together (the same drive, the same seed: far apart without); the
    schedule's strength 0 takes it away again; a coupled env or an unknown gait is refused."""
    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=1.0)
    u = env.unwrapped
    u.use_aids([RandomPhases(1.0)])
    action = np.zeros(12)
    action[4:8] = -0.4  # omega 12 rad/s on every leg

    def spread_after_1s():
        start, _ = _start_phases(env, 3)
        for _ in range(100):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
        theta = u._sim.locomotion.port("cpg_state").Eval(u.context)[cpg.THETA]
        return np.abs(np.angle(np.exp(1j * (theta - theta[0])))).max(), start

    free, start = spread_after_1s()
    u.use_aids([RandomPhases(1.0), CouplingAssist.fixed("pronk", 1.0)])
    assisted, same_start = spread_after_1s()
    assert same_start == start and free > 0.5 and assisted < 0.1
    assert u._sim.locomotion.oscillators.config.gait == "none"  # the env's config is untouched
    u.update_aid("coupling_assist", strength=0.0)
    assert spread_after_1s()[0] == pytest.approx(free, abs=1e-9)
    with pytest.raises(ConfigError, match="coupling_assist.gait: unknown gait 'gallop'"):
        CouplingAssist.fixed("gallop", 1.0)
    with pytest.raises(ConfigError, match="coupling_assist.strength"):
        CouplingAssist.fixed("pronk", -1.0)
    with pytest.raises(ConfigError, match="coupling_assist.strength: must be finite and >= 0"):
        u.update_aid("coupling_assist", strength=-1.0)
    with pytest.raises(ConfigError, match="start_x_range: this env runs no such training aid"):
        u.update_aid("start_x_range", low=0.0)
    env.close()
    flat = gym.make("dt_drake/FlatTerrain-v0")
    with pytest.raises(ConfigError, match="coupling_assist: this env's oscillators are already "
                                          "coupled"):
        flat.unwrapped.use_aids([CouplingAssist.fixed("pronk", 1.0)])
    flat.close()


def _step_with_the_base_at(env, x: float) -> None:
    """One zero-action control step from the initial robot state moved to base x."""
    u = env.unwrapped
    state = u.locomotion.initial_robot_state()
    state[robot_state.POS.start] = x
    u.set_robot_state(state)
    env.step(np.zeros(12))


def test_coupling_assist_on_the_run_up_only_comes_off_at_its_release_line():
    """release_before_gap: coupled from the reset until the base is that close to the first
    gap, then uncoupled for the rest of the episode and coupled again at the next reset; a
    release line behind the start releases at once, so the episode runs as with no assist."""
    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=0.5)
    u = env.unwrapped
    u.use_aids([CouplingAssist.fixed("pronk", 1.0, release_before_gap=0.5)])
    env.reset(seed=0)
    first_gap = u._sim.gaps[0][0]
    assert u._sim.coupling == ("pronk", 1.0)
    assert u.aids[0].switch == (pytest.approx(first_gap - 0.5), ("none", 0.0))
    env.step(np.zeros(12))
    assert u._sim.coupling == ("pronk", 1.0)  # the base is still short of the line
    _step_with_the_base_at(env, first_gap - 0.4)
    assert u._sim.coupling == ("none", 0.0)
    assert u._sim.locomotion.oscillators.weights.max() == 0
    env.reset(seed=1)
    assert u._sim.coupling == ("pronk", 1.0)  # back for the next episode
    u.use_aids([CouplingAssist.fixed("pronk", 1.0, release_before_gap=first_gap + 1.0)])
    env.reset(seed=2)
    assert u._sim.coupling == ("none", 0.0) and u.aids[0].switch is None
    with pytest.raises(ConfigError, match="coupling_assist.release_before_gap: must be >= 0"):
        CouplingAssist.fixed("pronk", 1.0, release_before_gap=-0.1)
    env.close()


def test_coupling_assist_over_the_gaps_only_comes_on_at_its_engage_line():
    """engage_before_gap: uncoupled from the reset until the base is that close to the first
    gap, then coupled for the rest of the episode and uncoupled again at the next reset."""
    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=0.5)
    u = env.unwrapped
    u.use_aids([CouplingAssist.fixed("pronk", 2.0, engage_before_gap=0.6)])
    env.reset(seed=0)
    first_gap = u._sim.gaps[0][0]
    assert u._sim.coupling == ("none", 0.0)
    assert u.aids[0].switch == (pytest.approx(first_gap - 0.6), ("pronk", 2.0))
    env.step(np.zeros(12))
    assert u._sim.coupling == ("none", 0.0)  # the base is still short of the line
    assert u._sim.locomotion.oscillators.weights.max() == 0
    _step_with_the_base_at(env, first_gap - 0.5)
    assert u._sim.coupling == ("pronk", 2.0)
    assert u._sim.locomotion.oscillators.weights.max() == pytest.approx(2.0)
    env.reset(seed=1)
    assert u._sim.coupling == ("none", 0.0)  # off again for the next episode
    u.update_aid("coupling_assist", strength=0.0)
    env.reset(seed=2)
    assert u.aids[0].switch is None  # nothing to engage at strength 0
    with pytest.raises(ConfigError, match="not both"):
        CouplingAssist.fixed("pronk", 1.0, release_before_gap=0.5, engage_before_gap=0.5)
    with pytest.raises(ConfigError, match="coupling_assist.engage_before_gap: must be finite"):
        CouplingAssist.fixed("pronk", 1.0, engage_before_gap=float("nan"))
    flat = gym.make("dt_drake/FlatTerrain-v0", scenario__cpg__gait="none")
    with pytest.raises(ConfigError, match="engage_before_gap: this env's terrain has no gaps"):
        flat.unwrapped.use_aids([CouplingAssist.fixed("pronk", 1.0, engage_before_gap=0.5)])
    flat.close()
    env.close()


def test_start_x_range_moves_the_start_and_keeps_the_other_draws():
    env = gym.make("dt_drake/GapCrossing-v0", episode__duration=0.1)
    u = env.unwrapped
    _, plain = env.reset(seed=4)
    x_plain = u.locomotion.plant.GetPositions(u.locomotion.plant.GetMyContextFromRoot(u.context))
    u.use_aids([StartXRange(0.5, 1.0)])
    starts = []
    for seed in (4, 5, 6, 4):
        _, info = env.reset(seed=seed)
        q = u.locomotion.plant.GetPositions(u.locomotion.plant.GetMyContextFromRoot(u.context))
        starts.append(float(q[4]))
        if seed == 4:  # the same terrain, CPG and v_des draws as without the range
            assert info["gaps"] == plain["gaps"] and info["v_des"] == plain["v_des"]
            np.testing.assert_array_equal(np.delete(q, 4), np.delete(x_plain, 4))
    assert all(0.5 <= x <= 1.0 for x in starts) and len(set(starts[:3])) == 3
    assert starts[3] == starts[0]  # seeded
    run_up = u.config.scenario.terrain.run_up
    with pytest.raises(ConfigError, match="start_x_range: .* must start on the run-up"):
        u.use_aids([StartXRange(0.0, run_up - 0.1)])
    with pytest.raises(ConfigError, match="start_x_range: needs finite .* low <= high"):
        u.use_aids([StartXRange(1.0, 0.5)])
    env.close()
    flat = gym.make("dt_drake/FlatTerrain-v0")
    with pytest.raises(ConfigError, match="start_x_range: this env's terrain has no run-up"):
        flat.unwrapped.use_aids([StartXRange(0.0, 0.5)])
    flat.close()
