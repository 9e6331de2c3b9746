"""PolicySystem: the trained policy in the Diagram acts exactly as it does in the gym env."""

import dataclasses as dc

import gymnasium as gym
import numpy as np
from pydrake.systems.analysis import Simulator

import dt_drake.envs  # noqa: F401  (registers the env ids)
from dt_drake.core import robot_state
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.builders.policy import load_policy
from tests.conftest import REPO

RUN = REPO / "models" / "policies" / "flat_trot"


def test_diagram_rollout_matches_the_env_step_for_step():
    loaded = load_policy(RUN)
    env = gym.make(loaded.env_id, config=loaded.env_config).unwrapped
    obs, info = env.reset(seed=3, options={"v_des": 1.5})

    def env_port(name):
        return env.locomotion.port(name).Eval(env.context)

    d = build_locomotion_diagram(dc.replace(loaded.env_config.scenario, policy=str(RUN)),
                                 drive="policy")
    assert d.extra["policy"].v_des == info["v_des"] == 1.5
    simulator = Simulator(d.diagram)
    ctx = simulator.get_mutable_context()
    # The env's random start: its CPG state and the standing pose.
    d.set_robot_state(ctx, env_port("robot_state"))
    d.set_cpg_state(ctx, env_port("cpg_state"))
    simulator.Initialize()
    # Float64 actions, as the PolicySystem computes them (SB3's predict would give float32).
    for k in range(1, 101):
        obs, *_ = env.step(loaded.act(obs))
        simulator.AdvanceTo(k * 0.01)
        # The same drive from the same physics step on: the trajectories agree to the bit (the
        # PolicySystem's old discrete update, one 1 ms tick late, was 0.18 off after one step).
        np.testing.assert_array_equal(d.port("robot_state").Eval(ctx), env_port("robot_state"),
                                      err_msg=f"control step {k}")
    assert env_port("robot_state")[robot_state.POS][0] > 0.5  # it trots forward


def test_scenario_v_des_commands_the_policy():
    from dt_drake.task.config import omega_upper_bound

    loaded = load_policy(RUN)
    scenario = dc.replace(loaded.env_config.scenario, policy=str(RUN), v_des=1.2)
    system = build_locomotion_diagram(scenario, drive="policy").extra["policy"]
    cfg = loaded.env_config
    assert system.v_des == 1.2
    assert system.actions.omega_max == omega_upper_bound(cfg.action, 1.2, cfg.episode.v_des_range)
    assert system.actions.omega_max < omega_upper_bound(cfg.action, 1.5, cfg.episode.v_des_range)
