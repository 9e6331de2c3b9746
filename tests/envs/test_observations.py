"""Observation groups: sizes, order, hand-checked values, and the shipped Fig. 5 cases."""

from pathlib import Path

import numpy as np
import pytest

from dt_drake.core import a1, robot_state
from dt_drake.task import observations as om
from dt_drake.task.config import EnvConfig
from dt_drake.envs.locomotion_env import load_env_config

CASES = Path(__file__).resolve().parents[2] / "training" / "configs" / "observation_cases"

# Documented sizes of the 13 Fig. 5 cases (gap crossing, 12 actions).
CASE_SIZES = {"01": 78, "02": 74, "03": 85, "04": 74, "05": 54, "06": 74, "07": 69, "08": 72,
              "09": 74, "10": 70, "11": 78, "12": 78, "13": 78}


def crafted_signals(yaw=np.pi / 2):
    x = robot_state.standing_state(0.3, a1.STANDING_Q + 0.1)
    x[robot_state.QUAT] = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
    x[robot_state.LIN_VEL] = (0.0, 1.0, 0.0)  # world +y = base +x after a 90 deg yaw
    x[robot_state.ANG_VEL] = (0.0, 0.0, 0.5)
    x[robot_state.JOINT_V] = np.arange(12.0)
    cpg = np.zeros(16)
    cpg[0:4], cpg[4:8], cpg[8:12], cpg[12:16] = 1.0, 0.5, [0.0, np.pi / 2, np.pi, 0.0], 10.0
    return {"robot_state": x, "cpg_state": cpg,
            "contact_forces": np.array([0.0, 0.5, 2.0, 50.0]),
            "feet_gap_distances": np.arange(8.0), "front_feet_gap_distances": np.arange(4.0),
            "base_gap_distances": np.array([0.3, 0.5]), "feet_in_gap": np.array([0, 1, 0, 0.0]),
            "lidar": np.ones(15), "height_scan": np.zeros(60)}


def test_blind_layout_and_values():
    s = crafted_signals()
    prev = np.linspace(-1, 1, 12)
    sl = om.group_slices(["blind"], 12)
    assert list(sl) == ["base_rpy", "base_lin_vel", "base_ang_vel", "joint_pos", "joint_vel",
                        "foot_contact", "previous_action", "cpg_r", "cpg_r_dot", "cpg_theta",
                        "cpg_theta_dot", "v_des"]
    obs = om.assemble_observation(["blind"], s, prev, 1.25)
    assert obs.dtype == np.float32 and obs.shape == (70,) == (om.observation_size(["blind"]),)
    np.testing.assert_allclose(obs[sl["base_rpy"]], [0, 0, np.pi / 2], atol=1e-6)
    np.testing.assert_allclose(obs[sl["base_lin_vel"]], [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(obs[sl["base_ang_vel"]], [0, 0, 0.5], atol=1e-6)
    np.testing.assert_allclose(obs[sl["joint_pos"]], np.full(12, 0.1), atol=1e-6)
    np.testing.assert_allclose(obs[sl["joint_vel"]], np.arange(12.0))
    assert obs[sl["foot_contact"]].tolist() == [0, 0, 1, 1]  # > 1 N
    np.testing.assert_allclose(obs[sl["previous_action"]], prev, atol=1e-6)
    np.testing.assert_allclose(obs[sl["cpg_theta"]], [1, 0, -1, 1, 0, 1, 0, 0], atol=1e-6)
    assert obs[sl["cpg_r"]].tolist() == [1] * 4 and obs[sl["cpg_theta_dot"]].tolist() == [10] * 4
    assert obs[sl["v_des"]].tolist() == [1.25]


def test_alternative_orientations():
    s = crafted_signals(yaw=0.0)
    obs = om.assemble_observation(["projected_gravity", "base_quat"], s, np.zeros(12), 1.0)
    np.testing.assert_allclose(obs, [0, 0, -1, 1, 0, 0, 0], atol=1e-6)


def test_exteroceptive_groups_and_ports():
    s = crafted_signals()
    groups = ["rear_feet_gap_distances", "feet_gap_distances", "base_gap_distances", "lidar",
              "height_scan", "feet_in_gap", "front_feet_gap_distances"]
    obs = om.assemble_observation(groups, s, np.zeros(12), 1.0)
    sl = om.group_slices(groups)
    assert list(sl) == list(om.EXTEROCEPTIVE)  # canonical order, whatever the listed order
    assert obs[sl["rear_feet_gap_distances"]].tolist() == [4, 5, 6, 7]
    assert om.observation_size(groups) == 8 + 4 + 4 + 2 + 4 + 15 + 60
    assert om.required_ports(groups) == ("base_gap_distances", "feet_gap_distances",
                                         "feet_in_gap", "front_feet_gap_distances",
                                         "height_scan", "lidar")
    assert om.required_ports(["blind"]) == ("contact_forces", "cpg_state", "robot_state")


def test_unknown_group():
    with pytest.raises(ValueError, match="unknown observation group"):
        om.resolve_groups(["blind", "sonar"])


def test_all_group_sizes_match_their_output():
    s = crafted_signals()
    for name in om.GROUPS:
        obs = om.assemble_observation([name], s, np.zeros(8), 1.0)
        assert obs.shape == (om.observation_size([name], 8),), name


@pytest.mark.parametrize("path", sorted(CASES.glob("*.yaml")), ids=lambda p: p.stem)
def test_observation_cases_load(path):
    cfg = load_env_config(EnvConfig, path)
    size = om.observation_size(cfg.observation.groups, cfg.action.size)
    assert size == CASE_SIZES[path.stem[:2]]
    assert f"Size {size}." in path.read_text()


def test_thirteen_cases_shipped():
    assert sorted(p.stem[:2] for p in CASES.glob("*.yaml")) == sorted(CASE_SIZES)
    g = {p.stem[:2]: load_env_config(EnvConfig, p) for p in CASES.glob("*.yaml")}
    assert [g[k].scenario.cpg.gait for k in ("11", "12", "13")] == ["walk", "trot", "bound"]
    assert all(g[k].scenario.cpg.gait == "none" for k in CASE_SIZES if int(k) <= 10)


def test_env_observation_matches_assembly(gap_env):
    env = gap_env.unwrapped
    obs, _ = gap_env.reset(seed=2)
    obs, *_ = gap_env.step(np.zeros(12))
    signals = {name: port.Eval(env.context) for name, port in env._sim.ports.items()}
    expected = om.assemble_observation(env.groups, signals, np.zeros(12), env.v_des)
    np.testing.assert_array_equal(obs, expected)


@pytest.mark.parametrize("case", ["03_lidar", "13_bound_coupling"])
def test_case_env_observation_shape(case):
    import gymnasium as gym

    env = gym.make("dt_drake/GapCrossing-v0", config=str(CASES / f"{case}.yaml"),
                   episode__duration=0.05)
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (CASE_SIZES[case[:2]],)
    obs, *_ = env.step(np.zeros(12))
    assert np.isfinite(obs).all()
    env.close()


def test_a_batch_of_observations_equals_each_robots_observation():
    """assemble_observations (the batched engine's) row by row against assemble_observation, for
    every group with a batched form."""
    rng = np.random.default_rng(0)
    n = 5
    signals = {"robot_state": rng.normal(size=(n, 37)), "cpg_state": rng.normal(size=(n, 16)),
               "contact_forces": rng.uniform(0, 3, (n, 4)),
               "feet_gap_distances": rng.normal(size=(n, 8)),
               "front_feet_gap_distances": rng.normal(size=(n, 4)),
               "base_gap_distances": rng.normal(size=(n, 2)),
               "feet_in_gap": rng.integers(0, 2, (n, 4)).astype(float)}
    previous, v_des = rng.normal(size=(n, 12)), rng.uniform(0, 2, n)
    groups = [g for g, group in om.GROUPS.items() if group.batch is not None]
    assert len(groups) == len(om.GROUPS) - 2  # all but lidar and height_scan
    batch = om.assemble_observations(groups, signals, previous, v_des)
    for k in range(n):
        one = om.assemble_observation(groups, {p: v[k] for p, v in signals.items()},
                                       previous[k], v_des[k])
        assert np.allclose(batch[k], one, rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="lidar"):
        om.assemble_observations(["lidar"], signals, previous, v_des)
