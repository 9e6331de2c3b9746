"""The bridge's pieces on their own: simulated robot, decoder, estimator, CLI (memq:// only)."""

import math

import numpy as np
import pytest

from hardware_helpers import HARDWARE_TROT
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmSubscriberSystem
from pydrake.systems.primitives import ConstantValueSource

from dt_drake.core import a1, robot_state
from dt_drake.builders.sensing import add_state_estimation
from dt_drake.cli import main as cli_main
from dt_drake.core.config import ConfigError
from dt_drake.diagrams.hardware import read_lcm_log
from dt_drake.core.hardware_config import HardwareConfig, check_lcm_url, load_hardware_scenario
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, LowCmd, LowState
from dt_drake.diagrams.sim_robot import SimRobot
from dt_drake.systems import low_state_decoder as dec
from dt_drake.systems.low_state_decoder import ReceivedLowState
from dt_drake.systems.unitree_motors import motor_law


def robot_alone(overrides=(), lcm=None):
    scenario = load_hardware_scenario(HARDWARE_TROT, list(overrides))
    lcm = lcm or DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    robot = SimRobot.add_to_builder(builder, lcm, scenario)
    sim = Simulator(builder.Build())
    return scenario, lcm, robot, sim


def test_sim_robot_speaks_lcm_server_low_state_and_applies_the_motor_law():
    scenario, lcm, robot, sim = robot_alone(["sim_robot.state_rate=1000"])
    states = []
    lcm.Subscribe(CHANNEL_LOW_STATE, states.append)
    ctx = sim.get_mutable_context()
    q0 = robot.robot_state(ctx)[robot_state.JOINT_Q].copy()
    stand = LowCmd.from_joints(q0, 0.0, 0.0, 100.0, 2.0).encode()
    sim.Initialize()
    for k in range(1, 601):  # the controller's job, by hand: one command per ms
        lcm.Publish(CHANNEL_LOW_CMD, stand, None)
        sim.AdvanceTo(k * 1e-3)
    assert len(states) >= 599 and all(len(s) == 891 for s in states)
    st = LowState.decode(states[-1])
    x = robot.robot_state(ctx)
    assert abs(st.tick - 599_000) <= 1000  # simulated microseconds
    # (the newest state delivered is one tick older than the plant's)
    np.testing.assert_allclose(st.imu.quaternion, x[robot_state.QUAT], atol=1e-4)
    # Standing (it still rocks slowly in pitch): specific force = gravity seen in the body frame.
    g_body = robot_state.quat_to_rotation(st.imu.quaternion).T @ [0.0, 0.0, 9.81]
    assert 9.6 < st.imu.accelerometer[2] < 10.0
    np.testing.assert_allclose(st.imu.accelerometer, g_body, atol=0.3)
    assert np.abs(st.imu.gyroscope).max() < 0.05 and np.abs(st.imu.rpy).max() < 0.05
    np.testing.assert_allclose(st.imu.rpy, robot_state.roll_pitch_yaw(st.imu.quaternion), atol=1e-6)
    q, dq, tau = st.joint_state()
    np.testing.assert_allclose(q, x[robot_state.JOINT_Q], atol=1e-3)
    assert np.abs(q - q0).max() < 0.05  # holds the stance with Kp 100
    np.testing.assert_allclose(tau, motor_law(LowCmd.decode(stand), q, dq, 8.0, 33.5), atol=0.5)
    weight = a1.TOTAL_MASS * 9.81
    assert abs(st.foot_force.sum() - weight) < 0.1 * weight  # newtons in simulation
    status = robot.motor_status(ctx)
    assert status[0] == 599 and status[4] == 0  # the 600th is taken at the next tick

    # Commands stop: 20 ms later the robot side damps (tau = -Kd dq), as lcm_server users expect.
    sim.AdvanceTo(0.619)
    assert robot.motor_status(ctx)[4] == 0
    sim.AdvanceTo(0.622)
    assert robot.motor_status(ctx)[4] == 1
    tau = robot.motors.GetOutputPort("actuation").Eval(robot.motors.GetMyContextFromRoot(ctx))
    dq = robot.robot_state(ctx)[robot_state.JOINT_V]
    np.testing.assert_allclose(tau, np.clip(-8.0 * dq, -33.5, 33.5), atol=1e-9)


def test_sim_robot_latency_and_drops_are_seeded():
    counts = []
    for _ in range(2):
        scenario, lcm, robot, sim = robot_alone(
            ["sim_robot.command_drop_rate=0.25", "sim_robot.command_latency=0.003",
             "sim_robot.seed=7"])
        ctx = sim.get_mutable_context()
        cmd = LowCmd.damping(2.0).encode()
        sim.Initialize()
        for k in range(1, 201):
            lcm.Publish(CHANNEL_LOW_CMD, cmd, None)
            sim.AdvanceTo(k * 1e-3)
        status = robot.motor_status(ctx)
        counts.append(status[:3].tolist())
        assert status[4] == 0 and 0.19 <= status[5] <= 0.2  # applied 3 ms late, never lost
        sim.AdvanceTo(0.2025)  # the commands in flight still land ...
        assert robot.motor_status(ctx)[5] >= 0.2
        sim.AdvanceTo(0.225)  # ... and 20 ms after the last one the robot damps
        assert robot.motor_status(ctx)[4] == 1
    received, rejected, dropped = counts[0]
    assert counts[0] == counts[1] and received == 199 and rejected == 0
    assert 0.15 < dropped / received < 0.35


def test_sim_robot_imu_and_encoder_errors_are_seeded():
    def standing_states(overrides):
        scenario, lcm, robot, sim = robot_alone(["sim_robot.state_rate=1000", *overrides])
        states = []
        lcm.Subscribe(CHANNEL_LOW_STATE, lambda data: states.append(LowState.decode(data)))
        ctx = sim.get_mutable_context()
        stand = LowCmd.from_joints(robot.robot_state(ctx)[robot_state.JOINT_Q], 0.0, 0.0, 100.0,
                                   2.0).encode()
        sim.Initialize()
        for k in range(1, 501):
            lcm.Publish(CHANNEL_LOW_CMD, stand, None)
            sim.AdvanceTo(k * 1e-3)
        gyro = np.array([st.imu.gyroscope for st in states[100:]])
        accel = np.array([st.imu.accelerometer for st in states[100:]])
        q = np.array([st.joint_state()[0] for st in states[100:]])
        return gyro, accel, q

    clean = standing_states([])
    errors = ["sim_robot.gyro_noise_std=0.02", "sim_robot.gyro_bias=[0.01, -0.02, 0.03]",
              "sim_robot.accel_noise_std=0.1", "sim_robot.accel_bias=[0.2, 0.0, -0.1]",
              "sim_robot.encoder_noise_std=0.001", "sim_robot.seed=5"]
    noisy = standing_states(errors)
    gyro, accel, q = (n - c for n, c in zip(noisy, clean))  # the same physics: commands are fixed
    np.testing.assert_allclose(gyro.mean(axis=0), [0.01, -0.02, 0.03], atol=0.004)
    np.testing.assert_allclose(gyro.std(axis=0), 0.02, rtol=0.15)
    np.testing.assert_allclose(accel.mean(axis=0), [0.2, 0.0, -0.1], atol=0.02)
    np.testing.assert_allclose(accel.std(axis=0), 0.1, rtol=0.15)
    np.testing.assert_allclose(q.std(axis=0), 0.001, rtol=0.2)  # LowState floats: ~1e-7 rounding
    again = standing_states(errors)
    for a, b in zip(noisy, again):
        np.testing.assert_array_equal(a, b)  # seeded
    with pytest.raises(ConfigError, match="sim_robot.gyro_bias"):
        load_hardware_scenario(HARDWARE_TROT, ["sim_robot.gyro_bias=[0.1]"])
    with pytest.raises(ConfigError, match="sim_robot.accel_noise_std"):
        load_hardware_scenario(HARDWARE_TROT, ["sim_robot.accel_noise_std=-1"])


def test_decoder_rejects_bad_payloads_flags_stale_and_late_ticks_and_counts_gaps():
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    sub = builder.AddSystem(LcmSubscriberSystem.Make(CHANNEL_LOW_STATE, ReceivedLowState, lcm))
    decoder, estimator = add_state_estimation(builder, sub.get_output_port(),
                                              HardwareConfig(command_rate=1000.0,
                                                             state_period=0.001))
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    dctx = decoder.GetMyContextFromRoot(ctx)
    meas = decoder.GetOutputPort("measurement")
    age = decoder.GetOutputPort("state_age")
    status = decoder.GetOutputPort("decoder_status")
    sim.Initialize()
    assert math.isinf(age.Eval(dctx)[0]) and meas.Eval(dctx)[dec.VALID] == 0

    q = np.linspace(-0.5, 0.5, 12)
    for k, (payload, t) in enumerate([
            (LowState.from_joints(q, tick=1_000_000, foot_force=(30, 30, 30, 30)).encode(), 0.001),
            # all zeros is a valid LowState (tick 0: 1 s backwards, a restart and a gap)
            (b"\x00" * 891, 0.002),
            (b"short", 0.003),  # wrong length: rejected
            (LowState.from_joints(q, tick=2000).encode(), 0.004),
            (LowState.from_joints(q + 1.0, tick=2000).encode(), 0.005),  # same tick: stale
            (LowState.from_joints(q, tick=9000).encode(), 0.006),  # 7 ms tick step: a gap
            (LowState.from_joints(q - 1.0, tick=8500).encode(), 0.0065)]):  # late: refused
        lcm.Publish(CHANNEL_LOW_STATE, payload, None)
        sim.AdvanceTo(t)
        if k == 2:
            np.testing.assert_array_equal(meas.Eval(dctx)[dec.JOINT_Q], 0.0)  # kept the last valid
        if k == 4:
            np.testing.assert_allclose(meas.Eval(dctx)[dec.JOINT_Q], q)  # not q + 1
    sim.AdvanceTo(0.0075)  # past the decoder's next update
    np.testing.assert_allclose(meas.Eval(dctx)[dec.JOINT_Q], q)  # not the late q - 1
    s = status.Eval(dctx)
    assert s[dec.ST_FRESH] == 4 and s[dec.ST_REJECTED] == 1 and s[dec.ST_STALE] == 2
    assert s[dec.ST_GAPS] == 3 and s[dec.ST_LAST_TICK] == 9000 and s[dec.ST_MAX_TICK_STEP] == 7000
    sim.AdvanceTo(0.030)  # nothing fresh for 24 ms (the late state does not count)
    assert 0.022 < age.Eval(dctx)[0] < 0.025


def test_estimator_tracks_the_sim_robot_from_its_low_state_without_lcm():
    """The estimator on simulated IMU / encoders / foot forces (no LCM, no ground truth)."""
    scenario = load_hardware_scenario(HARDWARE_TROT, ["sim_robot.state_rate=1000"])
    builder = DiagramBuilder()
    stand = LowCmd.from_joints(a1.STANDING_Q, 0.0, 0.0, 40.0, 1.0)  # soft: it sags and rocks
    cmd = builder.AddSystem(ConstantValueSource(AbstractValue.Make(stand)))
    robot = SimRobot.add_to_builder(builder, None, scenario, command_port=cmd.get_output_port())
    hw = HardwareConfig(command_rate=1000.0, state_period=0.001)
    decoder, estimator = add_state_estimation(builder, robot.sender.GetOutputPort("low_state"), hw)
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    ectx = estimator.GetMyContextFromRoot(ctx)
    errs_z, errs_v = [], []
    sim.Initialize()
    for k in range(1, 31):
        sim.AdvanceTo(0.01 * k)
        x = robot.robot_state(ctx)
        e = estimator.GetOutputPort("robot_state").Eval(ectx)
        errs_z.append(abs(e[6] - x[6]))
        errs_v.append(np.abs(e[robot_state.LIN_VEL] - x[robot_state.LIN_VEL]).max())
        # (the LowState it sees was built at the previous 1 ms tick)
        np.testing.assert_allclose(e[robot_state.JOINT_Q], x[robot_state.JOINT_Q], atol=0.01)
        np.testing.assert_allclose(e[robot_state.ANG_VEL], x[robot_state.ANG_VEL], atol=0.05)
    print(f"estimator vs truth: max |dz| {max(errs_z) * 1e3:.1f} mm, "
          f"max |dv| {max(errs_v):.3f} m/s")
    assert max(errs_z) < 0.01 and max(errs_v) < 0.1
    assert robot.robot_state(ctx)[6] < 0.31  # it did move (sagged from 0.32 m)
    forces = estimator.GetOutputPort("contact_forces").Eval(ectx)
    contact = estimator.GetOutputPort("foot_contact").Eval(ectx)
    np.testing.assert_array_equal(contact, forces > hw.contact_force_threshold)
    assert contact.sum() >= 2 and forces.sum() > 100


@pytest.mark.parametrize("url,message", [
    ("bogus://x", "unsupported LCM provider"),
    ("udpm://10.1.2.3:7667", "not a multicast address"),
    ("udpm://239.255.76.67", "expected udpm://"),
    ("memq", "expected an LCM URL"),
])
def test_bad_lcm_urls_are_config_errors(url, message, capsys):
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", url, "--duration", "0.01"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert check_lcm_url("udpm://239.255.76.67:7667?ttl=0")


def test_cli_errors_without_url_and_for_bad_values(capsys):
    assert cli_main(["bridge", str(HARDWARE_TROT), "--set", "hardware.lcm_url=''"]) == 2
    assert "--lcm-url is required" in capsys.readouterr().err
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--set",
                     "hardware.watchdog_timeout=-1"]) == 2
    assert "hardware.watchdog_timeout" in capsys.readouterr().err
    # 12 ms leaves the bridge 4 ms of state age after two 2 ms command periods and the 2 ms link
    # allowance: less than 4 state periods, so a few lost states would trip it.
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--set",
                     "hardware.watchdog_timeout=0.012"]) == 2
    assert "hardware.watchdog_timeout: must leave the bridge at least 4 state periods" in \
        capsys.readouterr().err
    for fold, message in (("[0, 1.2, -2.6]", "needs 12 values (A1 joint order), got 3"),
                          (f"{[0.0, 1.2, -3.0] * 4}", "outside the A1 joint limits")):
        assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--set",
                         f"hardware.soft_start_fold_q={fold}"]) == 2
        assert f"hardware.soft_start_fold_q: {message}" in capsys.readouterr().err
    assert cli_main(["sim-robot", str(HARDWARE_TROT), "--lcm-url", "memq://", "--set",
                     "sim_robot.state_drop_rate=2"]) == 2
    assert "sim_robot.state_drop_rate" in capsys.readouterr().err
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--keepalive"]) == 2
    assert cli_main(["log-metrics", "/nonexistent.lcmlog"]) == 2


def test_cli_dry_run_logs_what_it_would_send_and_sim_robot_runs(tmp_path, capsys):
    import json

    log, summary = tmp_path / "dry.lcmlog", tmp_path / "dry.json"
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--dry-run",
                     "--duration", "0.1", "--log", str(log), "--quiet", "--json",
                     str(summary)]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""  # --quiet: nothing but warnings
    report = json.loads(summary.read_text())
    assert report["commands_sent"] == 0 and report["safety_mode"] == "waiting"
    assert report["keepalive_damping_sent"] == 0 and report["shutdown_damping_sent"] == 0
    channels = [c for _, c, _ in read_lcm_log(log)]
    assert 49 <= channels.count(CHANNEL_LOW_CMD) <= 52  # 500 Hz for 0.1 s, logged not sent
    assert channels.count("DT_BRIDGE_STATUS") >= 5
    cmd = LowCmd.decode([d for _, c, d in read_lcm_log(log) if c == CHANNEL_LOW_CMD][-1])
    assert (cmd.kp[:12] == 0).all() and (cmd.kd[:12] == 8.0).all()  # no state yet: damping
    # The keep-alive publishes damping every 2 ms (t = 0 ... 0.1 s) and 0.2 s more on the way out.
    assert cli_main(["bridge", str(HARDWARE_TROT), "--lcm-url", "memq://", "--dry-run",
                     "--keepalive", "--duration", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "commands_sent: 0" in out and "keepalive_damping_sent: 51" in out
    assert "shutdown_damping_sent: 100" in out
    assert cli_main(["sim-robot", str(HARDWARE_TROT), "--lcm-url", "memq://", "--duration",
                     "1.2"]) == 0
    captured = capsys.readouterr()
    assert "states_published: 600" in captured.out
    assert "warning: no LowCmd for 1.0 s" in captured.err  # nobody commands it
    # memq:// reaches only its own process: an e-stop there would go nowhere.
    assert cli_main(["estop", "--lcm-url", "memq://", "--reason", "test"]) == 2
    assert "memq:// delivers only inside one process" in capsys.readouterr().err


def test_policy_drive_needs_a_policy():
    from dt_drake.core.config import ConfigError
    from dt_drake.diagrams.hardware import add_hardware_controller

    scenario = load_hardware_scenario(HARDWARE_TROT)
    with pytest.raises(ConfigError, match="needs scenario.policy"):
        add_hardware_controller(DiagramBuilder(), scenario, DrakeLcm("memq://"), drive="policy")
    with pytest.raises(ConfigError, match="policy"):
        load_hardware_scenario(HARDWARE_TROT, ["policy=/nonexistent/run"])
