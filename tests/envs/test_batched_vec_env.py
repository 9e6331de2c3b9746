"""The batched engine: N A1s in one plant follow the single-robot Diagram and env."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dt_drake.core import cpg, gaits
from dt_drake.builders.fleet import build_fleet
from dt_drake.core.config import ConfigError
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.envs.aids import (CouplingAssist, CurriculumConfig, GapCurriculum, RandomPhases,
                                RunUpRestartsAid, RunUpRestartsConfig, StartXRange)
from dt_drake.envs.batched_vec_env import BatchedVecEnv
from dt_drake.envs.locomotion_env import GapCrossingEnv, load_env_config
from dt_drake.task.config import EnvConfig
from dt_drake.core.terrain import TerrainMap


def _gap_scenario(time_step):
    config = load_env_config(EnvConfig, None, [f"scenario.plant_config.time_step={time_step}"])
    return config.scenario


def test_one_robot_of_eight_follows_the_single_robot_diagram():
    """Robot 3 of a batch of 8 (the other seven driven differently, each on its own lane)
    against the N = 1 Diagram with robot 3's drive, 2 s at 1 ms: the oscillator states and
    joint targets are the same numbers; the base follows within SAP's global tolerance."""
    scenario = _gap_scenario(0.001)
    n, me = 8, 3
    lanes = [TerrainMap.build(scenario.terrain, seed) for seed in range(n)]
    fleet = build_fleet(scenario, n, lanes)
    alone = build_locomotion_diagram(_with_seed(scenario, lanes[me].seed), drive="external")
    sim1, simN = Simulator(alone.diagram), Simulator(fleet.diagram)
    c1, cN = sim1.get_mutable_context(), simN.get_mutable_context()
    rng = np.random.default_rng(0)
    for k in range(n):
        state = cpg.initial_state(gaits.gait_phases("trot"), 0.1, rng)
        if k == me:
            alone.set_cpg_state(c1, state)
            alone.set_robot_state(c1, alone.initial_robot_state(state))
        fleet.set_cpg_state(cN, k, state)
        fleet.set_robot_state(cN, k, fleet.lane_state(alone.initial_robot_state(state), k))
        fleet.set_lane(cN, k, k)
    in1 = {p: alone.diagram.GetInputPort(p).FixValue(c1, np.zeros(4))
           for p in ("mu", "omega", "x_offset")}
    inN = {p: fleet.diagram.GetInputPort(p).FixValue(cN, np.zeros(4 * n))
           for p in ("mu", "omega", "x_offset")}
    worst = dict(cpg=0.0, targets=0.0, base=0.0, gaps=0.0, torques=0.0)
    torques_k = fleet.plant.get_net_actuation_output_port(fleet.models[me])
    plant_cN = fleet.plant.GetMyContextFromRoot(cN)
    for step in range(200):
        a = rng.uniform(-1, 1, (n, 12))
        drive = {"mu": 1.5 + a[:, 0:4], "omega": 20 + 15 * a[:, 4:8],
                 "x_offset": 0.05 * a[:, 8:12]}
        for p, v in drive.items():
            inN[p].GetMutableData().get_mutable_value().SetFromVector(v.ravel())
            in1[p].GetMutableData().get_mutable_value().SetFromVector(v[me])
        sim1.AdvanceTo((step + 1) * 0.01)
        simN.AdvanceTo((step + 1) * 0.01)

        def mine(port, size):
            return fleet.port(port).Eval(cN)[size * me:size * (me + 1)]

        worst["cpg"] = max(worst["cpg"], np.abs(alone.port("cpg_state").Eval(c1)
                                                - mine("cpg_state", 16)).max())
        worst["targets"] = max(worst["targets"], np.abs(alone.port("joint_targets").Eval(c1)
                                                        - mine("joint_targets", 24)).max())
        base = mine("robot_state", 37)[4:7] - [0.0, fleet.lane_y[me], 0.0]
        worst["base"] = max(worst["base"], np.abs(alone.port("robot_state").Eval(c1)[4:7]
                                                  - base).max())
        worst["gaps"] = max(worst["gaps"], np.abs(alone.port("feet_gap_distances").Eval(c1)
                                                  - mine("feet_gap_distances", 8)).max())
        worst["torques"] = max(worst["torques"], np.abs(torques_k.Eval(plant_cN)
                                                        - mine("applied_torques", 12)).max())
    assert worst["cpg"] <= 1e-12 and worst["targets"] <= 1e-12, worst
    assert worst["base"] <= 1e-4, worst
    assert worst["gaps"] <= 1e-3 and worst["torques"] == 0.0, worst
    # It walked somewhere: the comparison is not of robots standing still.
    assert abs(alone.port("robot_state").Eval(c1)[4]) > 0.05


def _with_seed(scenario, seed):
    import copy

    scenario = copy.deepcopy(scenario)
    scenario.terrain.seed = seed
    return scenario


def _env_pair(overrides, n=4, me=2, lane=5, seed=11, aids=()):
    config = load_env_config(EnvConfig, None, overrides)
    single = GapCrossingEnv(config)
    single.use_aids(aids)
    venv = BatchedVecEnv(config, n, lanes_per_level=8, aids=aids)
    seeds = [seed + k for k in range(n)]
    venv.seed(0)
    venv._seeds = seeds
    venv._options = [{"lane": lane} if k == me else {} for k in range(n)]
    obs = venv.reset()
    o1, info1 = single.reset(seed=seeds[me],
                             options={"terrain_seed": venv.fleet.lanes[lane].seed})
    return single, venv, obs, o1, info1


def test_a_robot_of_the_batched_env_follows_the_single_env():
    """The same seed, lane terrain and actions: robot 2 of 4 sees the single env's observations
    and rewards (to SAP's tolerance), episode by episode, through an auto-reset."""
    me = 2
    single, venv, obs, o1, _ = _env_pair(["scenario.plant_config.time_step=0.0025",
                                          "episode.duration=0.5"], me=me)
    assert np.array_equal(obs[me], o1)
    rng = np.random.default_rng(0)
    worst_obs = worst_reward = 0.0
    ends = 0
    for _ in range(80):  # 0.8 s: one time limit at 0.5 s, then a second episode
        a = (0.3 * rng.uniform(-1, 1, (4, 12))).astype(np.float32)
        venv.step_async(a)
        obs, rewards, dones, infos = venv.step_wait()
        o1, r1, terminated, truncated, info1 = single.step(a[me])
        if terminated or truncated:
            ends += 1
            assert dones[me] and infos[me]["TimeLimit.truncated"] == truncated
            assert infos[me]["termination_reason"] == info1["termination_reason"]
            assert np.abs(infos[me]["terminal_observation"] - o1).max() < 1e-3
            m, m1 = infos[me]["episode_metrics"], info1["episode_metrics"]
            assert m["gaps_total"] == m1["gaps_total"]
            assert m["distance_m"] == pytest.approx(m1["distance_m"], abs=1e-4)
            o1, _ = single.reset()  # the env's own stream, as the robot's auto-reset
            assert venv.reset_infos[me]["v_des"] == single.v_des
        else:
            assert not dones[me]
        worst_obs = max(worst_obs, float(np.abs(obs[me] - o1).max()))
        worst_reward = max(worst_reward, abs(rewards[me] - r1))
    assert ends == 1
    assert worst_obs < 1e-2 and worst_reward < 1e-4, (worst_obs, worst_reward)


def test_the_start_aids_draw_as_in_the_single_env():
    """start_x_range and random_phase_share on the batched engine: robot 2 of 4 starts where and
    at the phases the single env's aids put it for the same seed, and runs on as it does."""
    me = 2
    single, venv, obs, o1, info1 = _env_pair(
        ["scenario.plant_config.time_step=0.0025", "episode.duration=0.3"], me=me,
        aids=[StartXRange(0.5, 1.0), RandomPhases(1.0)])
    phases = venv.reset_infos[me]["randomisation"]["initial_phases"]
    assert phases == info1["randomisation"]["initial_phases"]
    assert len({tuple(venv.reset_infos[k]["randomisation"]["initial_phases"]) for k in range(4)}) \
        == 4  # each robot its own
    x = venv._robot_state()[:, 4]
    assert x[me] == single.locomotion.plant.GetPositions(
        single.locomotion.plant.GetMyContextFromRoot(single.context))[4]
    assert np.all((0.5 <= x) & (x <= 1.0)) and len(set(x.tolist())) == 4
    assert np.array_equal(obs[me], o1)
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(20):
        a = (0.3 * rng.uniform(-1, 1, (4, 12))).astype(np.float32)
        venv.step_async(a)
        obs, *_ = venv.step_wait()
        o1, *_ = single.step(a[me])
        worst = max(worst, float(np.abs(obs[me] - o1).max()))
    assert worst < 1e-2, worst


def test_scaled_actions_and_the_official_terms_match_the_single_env():
    """action.scale 0.25 (an action space of [-4, 4], raw actions past it clipped) and the
    official setting's reward terms, base-frame velocity tracking included: robot 2 of 4 gets
    the single env's rewards."""
    me = 2
    single, venv, _, _, _ = _env_pair([
        "scenario.plant_config.time_step=0.0025", "episode.duration=0.3", "action.scale=0.25",
        "action.omega_range=[-5.0, 40.0]", "reward.weights.gravity_xy=-20.0",
        "reward.weights.gravity_z=-30.0", "reward.weights.base_velocity_tracking=0.5",
        "reward.v_max=0.3", "reward.overspeed_slope=0.13", "reward.power_mode=abs_power"], me=me)
    assert venv.action_space.high.tolist() == single.action_space.high.tolist() == [4.0] * 12
    rng = np.random.default_rng(1)
    worst = 0.0
    for step in range(40):  # a time limit at 0.3 s, then a second episode
        a = (1.2 * rng.uniform(-1, 1, (4, 12))).astype(np.float32)
        a[:, 4] = 9.0 if step % 2 else -9.0  # past the space: clipped, as SB3 would
        venv.step_async(a)
        _, rewards, _, _ = venv.step_wait()
        _, r1, terminated, truncated, info1 = single.step(a[me])
        assert info1["omega"][0] == (40.0 if step % 2 else -5.0)
        if terminated or truncated:
            single.reset()
        worst = max(worst, abs(rewards[me] - r1))
    assert worst < 1e-4, worst


def test_a_robot_off_its_lane_is_truncated_and_reset_alone():
    single, venv, obs, _, _ = _env_pair(["scenario.plant_config.time_step=0.0025"])
    fleet = venv.fleet
    x = venv._robot_state()[1].copy()
    x[5] += 0.6 * (fleet.lane_y[1] - fleet.lane_y[0])  # past half the spacing
    fleet.set_robot_state(venv.context, 1, x)
    lane_before = venv._lane.copy()
    venv.step_async(np.zeros((4, 12), np.float32))
    _, _, dones, infos = venv.step_wait()
    assert dones.tolist() == [False, True, False, False]
    assert infos[1]["termination_reason"] == "left_lane" and infos[1]["TimeLimit.truncated"]
    assert len(set(venv._lane.tolist())) == 4  # it took a free lane
    assert np.array_equal(np.delete(venv._lane, 1), np.delete(lane_before, 1))


def test_what_the_batched_engine_does_not_run_is_refused_by_name():
    with pytest.raises(ConfigError, match="randomisation.pd_gain_scale"):
        BatchedVecEnv(load_env_config(EnvConfig, None, ["randomisation.pd_gain_scale=[0.9, 1.1]"]),
                      2)
    with pytest.raises(ConfigError, match="lidar"):
        BatchedVecEnv(load_env_config(EnvConfig, None, ["observation.groups=[blind, lidar]"]), 2)
    with pytest.raises(ConfigError, match="lanes_per_level"):
        BatchedVecEnv(load_env_config(EnvConfig), 4, lanes_per_level=3)
    curriculum = GapCurriculum(CurriculumConfig(gap_widths=[[0.04, 0.08], [0.08, 0.12]]))
    venv = BatchedVecEnv(load_env_config(EnvConfig), 2, lanes_per_level=2, aids=[curriculum])
    assert venv._levels == [[0.04, 0.08], [0.08, 0.12]] and len(venv.fleet.lanes) == 4
    venv.env_method("update_aid", "curriculum", level=1)
    assert venv._level == 1
    venv.seed(0)
    venv.reset()
    assert all(0.08 <= b - a <= 0.12 for k in range(2) for a, b in venv.reset_infos[k]["gaps"])
    with pytest.raises(ConfigError, match="curriculum: no level 2"):
        venv.update_aid("curriculum", level=2)
    with pytest.raises(ConfigError, match="set_start_x_range: not a method"):
        venv.env_method("set_start_x_range", 0.0, 1.0)
    restarts = RunUpRestartsAid(RunUpRestartsConfig(0.5, [0.5, 1.0]))
    for aid, key in ((restarts, "run_up_restarts"),
                     (CouplingAssist.fixed("pronk", 1.0), "coupling_assist")):
        with pytest.raises(ConfigError, match=f"{key}: not on the batched engine"):
            BatchedVecEnv(load_env_config(EnvConfig), 2, aids=[aid])


def test_on_flat_ground_a_robot_may_wander_off_its_lane():
    """Robots cannot touch each other: on flat ground nothing ends an episode for drifting
    sideways (the single env's robot drifts freely too)."""
    from dt_drake.task.config import FlatTerrainEnvConfig

    venv = BatchedVecEnv(load_env_config(FlatTerrainEnvConfig), 2)
    venv.seed(0)
    venv.reset()
    x = venv._robot_state()[1].copy()
    x[5] += 10.0
    venv.fleet.set_robot_state(venv.context, 1, x)
    venv.step_async(np.zeros((2, 8), np.float32))
    _, _, dones, _ = venv.step_wait()
    assert not dones.any()
