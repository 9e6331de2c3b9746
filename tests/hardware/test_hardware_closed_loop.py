"""The hardware Diagram driving the simulated A1 over a shared memq:// LCM bus: the open-loop trot.
"""

import numpy as np

from hardware_helpers import SHORT_SOFT_START
from dt_drake.core import robot_state
from dt_drake.analysis import metrics
from dt_drake.diagrams.hardware import metrics_from_lcm_log, read_lcm_log
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, LowCmd


def test_open_loop_trot_over_lcm_walks_and_its_log_replays_into_metrics(make_loop, tmp_path):
    path = tmp_path / "trot.lcmlog"
    loop = make_loop(SHORT_SOFT_START, log=path)
    x0 = loop.robot.base_position(loop.ctx).copy()
    st = loop.advance(0.5)
    assert st["mode"] == "running" and 0.29 < st["mode_since"] < 0.31  # soft start 0.2 + 0.1 s
    loop.advance(5.0)
    loop.close()
    x = loop.robot.robot_state(loop.ctx)
    distance = x[4] - x0[0]
    st = loop.status()
    print(f"closed-loop trot over LCM: {distance:.3f} m in 5 s, lateral {x[5] - x0[1]:+.3f} m, "
          f"clamps: torque {st['torque_clamps']}, jump {st['jump_clamps']}, joint limit "
          f"{st['joint_limit_clamps']} of {st['updates']} ticks")
    assert distance >= 1.0, f"walked {distance:.3f} m in 5 s"
    assert x[6] > 0.25  # never fell
    assert st["mode"] == "running" and st["estops"] == 0 and st["jump_clamps"] == 0
    motors = loop.robot.motor_status(loop.ctx)
    assert motors[0] == 2500 and motors[1] == 0 and motors[4] == 0  # 500 Hz, none lost
    assert loop.ctrl.telemetry.sent == 2501  # t = 0 .. 5 s at 500 Hz

    # The bridge's estimate agrees with the plant (odometry within 0.2 m over 1.2 m).
    est = loop.ctrl.eval("robot_state", loop.ctx)
    assert abs(est[4] - x[4]) < 0.2 and abs(est[6] - x[6]) < 0.02

    events = read_lcm_log(path)
    channels = [c for _, c, _ in events]
    assert channels.count(CHANNEL_LOW_CMD) == 2501
    assert 2490 <= channels.count(CHANNEL_LOW_STATE) <= 2501
    assert channels.count("DT_BRIDGE_STATUS") == 251 and channels.count("DT_POLICY_ACTION") == 501
    last_cmd = LowCmd.decode([d for _, c, d in events if c == CHANNEL_LOW_CMD][-1])
    assert (last_cmd.kp[:12] == 100).all() and (last_cmd.mode[:12] == 0x0A).all()

    m = metrics_from_lcm_log(path, loop.scenario)
    print({k: m[k] for k in ("distance_m", "cot", "cv_stride_duration", "mean_forward_speed_mps",
                             "peak_force_n", "samples")})
    assert m["samples"] >= 499 and m["low_cmd_messages"] == 2501 and m["low_state_rejected"] == 0
    assert abs(m["distance_m"] - distance) < 0.25  # odometry from the logged LowState
    assert 4.9 < m["duration_s"] <= 5.0
    assert m["cot"] is not None and 1.0 < m["cot"] < 3.0
    # Plain simulation of this drive (in-plant implicit PD): CoT 1.71, CV of stride duration
    # 0.11, 9 / 13 strides "trot".  Over LCM (explicit motor PD, a tick of latency each way,
    # torque shaping) the feet bounce more: measured CoT 1.86, CV 0.20, 9 / 14 "trot", the rest
    # "other" or "ambiguous" (the start-up landing), no other gait.  Contact: LowState foot force
    # > 20 N at 100 Hz, the simulation's debounce (metrics.MIN_SWING_S).
    assert m["cv_stride_duration"] is not None and m["cv_stride_duration"] < 0.3
    labels = m["gait_per_stride"]
    assert 10 <= len(labels) <= 14  # 2.5 Hz for 4.7 s
    assert labels.count("trot") >= 7 and set(labels) <= {"trot", *metrics.NOT_A_GAIT}
    assert not m["fell"] and m["damping_status_messages"] == 0
    # The lateral DCM offset from the log (CoM of the estimated state, CoP of the LowState foot
    # forces): measured 0.043 m; the same drive in plain simulation reads 0.036 m from the
    # DcmEstimator over 5 s.
    assert 0.025 < m["mean_abs_dcm_offset_y"] < 0.06
    assert np.isfinite(x[robot_state.JOINT_Q]).all()


def test_the_trot_over_lcm_tolerates_imu_and_encoder_noise(make_loop):
    noise = ["sim_robot.gyro_noise_std=0.02", "sim_robot.gyro_bias=[0.005, -0.005, 0.01]",
             "sim_robot.accel_noise_std=0.2", "sim_robot.encoder_noise_std=0.001",
             "sim_robot.seed=2"]
    loop = make_loop(SHORT_SOFT_START + noise)
    x0 = loop.robot.base_position(loop.ctx).copy()
    st = loop.advance(3.0)
    x = loop.robot.robot_state(loop.ctx)
    est = loop.ctrl.eval("robot_state", loop.ctx)
    # Measured: 0.593 m in 3 s (0.597 m without the errors), odometry 7 mm off.
    assert x[4] - x0[0] > 0.5 and x[6] > 0.25
    assert st["mode"] == "running" and st["jump_clamps"] == 0
    assert abs(est[4] - x[4]) < 0.05


def test_a_policy_system_drives_the_cpg_on_the_estimated_state(make_loop, tmp_path):
    """The policy hook: a PolicySystem (here a constant-output network) fed by the bridge's
    estimated observations; its drive reaches the CPG and the policy_action_t log."""
    from dt_drake.task import observations as obs_groups
    from dt_drake.task.actions import ActionMap
    from dt_drake.task.config import EnvConfig
    from dt_drake.systems.policy_system import add_policy_system
    from dt_drake.lcm.dt_lcm import policy_action_t
    from dt_drake.builders.policy import LoadedPolicy

    made = {}

    def factory(builder, observations):
        cfg = EnvConfig()
        sizes = {k: p.size() for k, p in observations.items()}
        n_a = ActionMap(cfg.action).size
        n = obs_groups.observation_size(obs_groups.resolve_groups(cfg.observation.groups), n_a,
                                        sizes)
        loaded = LoadedPolicy("test", cfg, [(np.zeros((8, n)), np.zeros(8))], np.tanh,
                              (np.zeros((n_a, 8)), np.full(n_a, 0.3)))
        made["ports"] = add_policy_system(builder, loaded, observations)
        return made["ports"]

    path = tmp_path / "policy.lcmlog"
    loop = make_loop(SHORT_SOFT_START, policy=factory, log=path)
    st = loop.advance(0.6)
    loop.close()
    assert st["mode"] == "running", st
    system = made["ports"]["system"]
    sctx = system.GetMyContextFromRoot(loop.ctx)
    omega = system.GetOutputPort("omega").Eval(sctx)
    fed = loop.ctrl.eval("drive", loop.ctx)
    np.testing.assert_allclose(fed[4:8], omega)  # running: the gate passes the policy's omega
    assert (omega > 0).all()
    actions = [policy_action_t.decode(d) for _, c, d in read_lcm_log(path)
               if c == "DT_POLICY_ACTION"]
    assert len(actions) == 61
    np.testing.assert_allclose(actions[-1].omega, omega)
    assert abs(loop.robot.robot_state(loop.ctx)[6] - 0.3) < 0.05  # still standing
