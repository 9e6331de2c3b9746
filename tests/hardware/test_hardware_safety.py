"""The SafetyLayer in the closed loop (watchdog, NaN, roll, e-stop, soft start) and alone."""

import math

import numpy as np
import pytest

from hardware_helpers import SHORT_SOFT_START
from dt_drake.core import a1, robot_state
from dt_drake.diagrams.hardware import send_safety_cmd
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, LowCmd, LowState
from dt_drake.systems import safety_layer as sl

FAST = SHORT_SOFT_START + ["hardware.command_rate=1000", "sim_robot.state_rate=1000",
                           "hardware.state_period=0.001"]


def commands_after(loop, t0):
    """Decoded LowCmds the loop recorded (raw, in delivery order) since index t0."""
    return [LowCmd.decode(d) for ch, d in loop.raw[t0:] if ch == CHANNEL_LOW_CMD]


def assert_damping_command(cmd: LowCmd, kd: float):
    q, dq, tau, kp, kdv = cmd.joint_targets()
    assert (kp == 0).all() and (kdv == kd).all() and (dq == 0).all() and (tau == 0).all()
    assert (cmd.mode[:12] == 0x0A).all() and cmd.level_flag == 0xFF


def applied_command(loop) -> LowCmd | None:
    """The LowCmd the simulated robot's motors apply now."""
    m = loop.robot.motors
    return m.GetMyContextFromRoot(loop.ctx).get_abstract_state(0).get_value().value[2]


def test_the_robot_damps_within_20_ms_of_the_last_state(make_loop):
    loop = make_loop(FAST, record=(CHANNEL_LOW_STATE, CHANNEL_LOW_CMD))
    assert loop.advance(0.5)["mode"] == "running"
    hw = loop.scenario.hardware
    # The bridge trips early enough for the damping command to reach the motors within the
    # budget: 20 ms less two command periods (picking a state up and dating it) and the link's
    # 2 ms.
    assert hw.watchdog_trip_age == pytest.approx(0.020 - 2 * 0.001 - 0.002)
    loop.robot.set_state_stream(loop.ctx, False)  # no LowState from t = 0.5 s on
    n = len(loop.raw)
    last_state = max(LowState.decode(d).tick for ch, d in loop.raw if ch == CHANNEL_LOW_STATE)
    t, damped_at = 0.5, None
    while damped_at is None and t < 0.56:
        t += 0.001
        st = loop.advance(t)
        cmd = applied_command(loop)
        if cmd is not None and cmd.kp[0] == 0:
            damped_at = loop.ctx.get_time()
        if t < 0.5 + 0.012:
            assert st["mode"] == "running"  # 12 ms without state: still running
    latency = damped_at - last_state * 1e-6
    print(f"watchdog: the robot applies damping {latency * 1e3:.1f} ms after the last state")
    assert 0.012 < latency <= hw.watchdog_timeout + 1e-9
    st = loop.status()
    assert st["mode"] == "damping" and st["reason"] == "watchdog"
    assert "no fresh LowState" in st["detail"]
    cmds = commands_after(loop, n)
    kp = np.array([c.kp[0] for c in cmds])
    assert (kp[:10] == 100).all() and kp[-1] == 0  # servo, then damping
    assert_damping_command(cmds[-1], hw.damping_kd)
    # Latched: the stream coming back does not end damping ...
    loop.robot.set_state_stream(loop.ctx, True)
    assert loop.advance(0.6)["mode"] == "damping"
    # ... an explicit reset does: waiting -> soft start -> running.
    send_safety_cmd(loop.lcm, hw.safety_channel, reset=True, reason="test")
    st = loop.advance(0.62)
    assert st["mode"] == "soft_start" and st["resets"] == 1
    assert loop.advance(1.0)["mode"] == "running"


def test_nan_in_the_drive_damps_with_reason(make_loop):
    loop = make_loop(FAST, drive="external", record=(CHANNEL_LOW_CMD,))
    assert loop.advance(0.5)["mode"] == "running"
    omega = np.full(4, 15.0)
    omega[2] = math.nan
    loop.set_drive(omega=omega)
    n = len(loop.raw)
    st = loop.advance(0.505)
    assert st["mode"] == "damping" and st["reason"] == "non_finite"
    assert st["detail"] == "non-finite drive"
    assert 0.5 <= st["mode_since"] <= 0.5 + loop.period + 1e-9
    cmds = commands_after(loop, n)
    assert all(np.isfinite(c.floats).all() for c in cmds)
    # cmds[0] was published at t = 0.5 s, before the NaN; the next one is damping.
    assert (cmds[0].kp[:12] == 100).all()
    assert_damping_command(cmds[1], loop.scenario.hardware.damping_kd)
    ss = loop.ctrl.eval("safety_status", loop.ctx)
    assert ss[sl.S_MODE] == sl.MODE_DAMPING and ss[sl.S_REASON] == sl.REASON_NON_FINITE


def test_roll_beyond_the_limit_damps(make_loop):
    loop = make_loop(FAST)
    assert loop.advance(0.5)["mode"] == "running"
    x = loop.robot.robot_state(loop.ctx)
    roll = 0.8  # rad, limit 0.6
    x[robot_state.QUAT] = (math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0)
    loop.robot.set_robot_state(loop.ctx, x)  # the robot is knocked over
    st = loop.advance(0.51)
    assert st["mode"] == "damping" and st["reason"] == "roll_limit", st
    assert st["detail"] == "roll +0.800 rad beyond +-0.600" and st["roll"] > 0.6
    assert st["mode_since"] <= 0.5 + 3 * loop.period  # one tick each way through LCM
    ss = loop.ctrl.eval("safety_status", loop.ctx)
    assert ss[sl.S_REASON] == sl.REASON_ROLL


def test_estop_message_damps_and_reset_restarts(make_loop):
    loop = make_loop(FAST)
    assert loop.advance(0.5)["mode"] == "running"
    send_safety_cmd(loop.lcm, loop.scenario.hardware.safety_channel, estop=True, reason="button")
    st = loop.advance(0.505)
    assert st["mode"] == "damping" and st["reason"] == "estop" and st["detail"] == "estop: button"
    assert st["estops"] == 1 and st["mode_since"] <= 0.5 + loop.period + 1e-9
    motors = loop.robot.motor_status(loop.ctx)
    assert motors[4] == 0  # the robot still gets commands (damping ones), no command loss
    send_safety_cmd(loop.lcm, loop.scenario.hardware.safety_channel, reset=True)
    st = loop.advance(0.51)
    assert st["mode"] == "soft_start" and st["resets"] == 1
    st = loop.advance(0.9)
    assert st["mode"] == "running"


def test_bad_state_payloads_never_reach_the_controller(make_loop):
    loop = make_loop(FAST)
    assert loop.advance(0.4)["mode"] == "running"
    dec = loop.ctrl.decoder
    dctx = dec.GetMyContextFromRoot(loop.ctx)
    good = dec.GetOutputPort("measurement").Eval(dctx).copy()
    loop.robot.set_state_stream(loop.ctx, False)
    bad_nan = bytearray(LowState.from_joints(np.zeros(12)).encode())
    bad_nan[63 + 1:63 + 5] = np.float32(np.nan).tobytes()  # motor 0 q
    for k, payload in enumerate((b"\x01" * 100, bytes(bad_nan))):
        loop.lcm.Publish(CHANNEL_LOW_STATE, payload, None)
        loop.advance(0.4 + 0.002 * (k + 1))
        m = dec.GetOutputPort("measurement").Eval(dctx)
        np.testing.assert_array_equal(m, good)  # still the last valid state
    status = dec.GetOutputPort("decoder_status").Eval(dctx)
    assert status[1] == 2  # two rejected
    loop.robot.set_state_stream(loop.ctx, True)
    st = loop.advance(0.45)
    assert st["mode"] == "running"  # 4 ms without a valid state is within the watchdog


def test_soft_start_from_a_crouch_respects_joint_and_torque_limits(make_loop):
    crouch = [0.0, 1.1, -2.5] * 4
    loop = make_loop(["hardware.soft_start_fold_duration=0.3", "hardware.soft_start_duration=0.8",
                      "hardware.soft_start_gain_ramp=0.3", f"sim_robot.initial_joint_q={crouch}"],
                     record=(CHANNEL_LOW_STATE, CHANNEL_LOW_CMD))
    z0 = loop.robot.base_position(loop.ctx)[2]
    st = loop.advance(1.5)
    assert st["mode"] == "running"
    t_run = st["mode_since"]
    hw = loop.scenario.hardware
    checked, worst, state = 0, 0.0, None
    for ch, data in loop.raw:
        if ch == CHANNEL_LOW_STATE:
            state = LowState.decode(data)  # the newest state the bridge had (delivery order)
            continue
        cmd = LowCmd.decode(data)
        q, dq, tau, kp, kd = cmd.joint_targets()
        if state is None or not (kp > 0).any():
            continue  # waiting: damping
        if state.tick * 1e-6 >= t_run - 2 * loop.period:
            break  # running from here on
        assert ((q >= a1.Q_MIN) & (q <= a1.Q_MAX)).all()
        qm, dqm = state.joint_state()[:2]
        tau_worst = np.abs(tau) + kp * np.abs(q - qm) + kd * np.abs(dq - dqm)
        worst = max(worst, tau_worst.max())
        assert tau_worst.max() <= hw.torque_limit, (state.tick, tau_worst)
        checked += 1
    print(f"soft start: {checked} commands checked, worst-case torque {worst:.2f} N m, "
          f"torque clamps {st['torque_clamps']}, base {z0:.3f} -> "
          f"{loop.robot.base_position(loop.ctx)[2]:.3f} m")
    assert checked >= 0.95 * (t_run / loop.period) - 5
    assert worst > 5.0  # the check had something to check
    assert loop.robot.base_position(loop.ctx)[2] > 0.25  # stood up from 0.15 m


def soft_start_time(hw) -> float:
    return hw.soft_start_fold_duration + hw.soft_start_duration + hw.soft_start_gain_ramp


@pytest.mark.parametrize("start", ["standing", "crouched"])
def test_the_scenarios_own_soft_start_stands_the_robot_up_level(make_loop, start):
    # The scenario's soft start as shipped (1 s fold to a crouch, 2 s to the stance, a 0.5 s
    # gain ramp), from the pattern's stance or from a crouch on the ground.  With soft gains too
    # weak to carry the A1 (Kp 20) it sinks into its hind legs and tips nose-up past the pitch
    # limit within 1 s.
    overrides = [] if start == "standing" else [
        f"sim_robot.initial_joint_q={[0.0, 1.2, -2.6] * 4}", "sim_robot.initial_base_height=0.12"]
    loop = make_loop(overrides)
    hw = loop.scenario.hardware
    end = soft_start_time(hw)
    worst_tilt = 0.0
    for t in np.arange(0.05, end, 0.05):
        st = loop.advance(t)
        assert st["mode"] == "soft_start", (t, st["reason"], st["roll"], st["pitch"])
        worst_tilt = max(worst_tilt, abs(st["roll"]), abs(st["pitch"]))
    x, y, z = loop.robot.base_position(loop.ctx)
    print(f"soft start from {start}: largest tilt {worst_tilt:.3f} rad, base z {z:.3f} m, "
          f"x {x:+.3f} m")
    assert worst_tilt < 0.15 and z > 0.29 and abs(x) < 0.1  # level, up, about where it stood
    assert loop.advance(end + 0.1)["mode"] == "running"


@pytest.mark.parametrize("fold", [0.3, 0.0])
def test_a_reset_stands_up_a_sunk_robot_only_with_the_fold(make_loop, fold):
    # The scenario's open-loop trot runs (about 0.3 m/s), the state stream stops for 0.1 s, the
    # bridge damps, and the robot sinks for 1 s (to about 0.15 m, tipped about 0.3 rad back,
    # feet ahead of the hips) before the reset.  Folding to the crouch first stands it up;
    # straight to the stance, the soft start pushes it over its hind feet past the tilt limit
    # (docs/reliability.md).
    loop = make_loop(["hardware.soft_start_duration=0.3", "hardware.soft_start_gain_ramp=0.1",
                      f"hardware.soft_start_fold_duration={fold}"])
    hw = loop.scenario.hardware
    t = soft_start_time(hw) + 1.0
    assert loop.advance(t)["mode"] == "running"
    loop.robot.set_state_stream(loop.ctx, False)
    assert loop.advance(t + 0.1)["reason"] == "watchdog"
    loop.robot.set_state_stream(loop.ctx, True)
    t += 1.1
    st = loop.advance(t)
    z_sat = loop.robot.base_position(loop.ctx)[2]
    assert st["mode"] == "damping" and z_sat < 0.2, z_sat
    send_safety_cmd(loop.lcm, hw.safety_channel, reset=True)
    worst_tilt = 0.0
    for k in range(1, int((soft_start_time(hw) + 0.3) / 0.05)):
        st = loop.advance(t + 0.05 * k)
        worst_tilt = max(worst_tilt, abs(st["roll"]), abs(st["pitch"]))
        if st["mode"] == "damping":
            break
    z = loop.robot.base_position(loop.ctx)[2]
    print(f"fold {fold} s: from {z_sat:.3f} m, {st['mode']} ({st['reason'] or '-'}), largest "
          f"tilt {worst_tilt:.3f} rad, base {z:.3f} m")
    if fold:
        assert st["mode"] == "running" and worst_tilt < 0.45 and z > 0.29
    else:
        assert st["mode"] == "damping" and st["reason"] in ("roll_limit", "pitch_limit")


def test_limit_command_clamps_gains_joints_jumps_and_torque():
    lim = sl.SafetyLimits(kp_max=150.0, kd_max=5.0, torque_limit=33.5, jump_limit=0.087)
    q_meas = np.array(a1.STANDING_Q)
    dq_meas = np.zeros(12)
    dq_meas[5] = 40.0  # Kd |dq| alone over the limit on joint 5
    q_des = q_meas + 0.05
    q_des[0] = 5.0  # beyond the hip limit
    q_des[1] = q_meas[1] + 0.5  # a jump
    kp, kd = [200.0] * 12, [2.0] * 12
    q, dq, tau, kp_o, kd_o, flags, worst = sl.limit_command(
        q_des, np.zeros(12), np.zeros(12), kp, kd, q_meas, dq_meas, q_meas, lim)
    q, kp_o, kd_o = np.array(q), np.array(kp_o), np.array(kd_o)
    assert flags == (True, True, True, True)
    assert (kp_o <= 150).all() and (kd_o <= 5).all()
    assert ((q >= a1.Q_MIN) & (q <= a1.Q_MAX)).all()
    assert (np.abs(q - q_meas) <= 0.087 + 1e-12).all()
    w = kp_o * np.abs(q - q_meas) + kd_o * np.abs(dq_meas)
    assert w.max() <= 33.5 and worst == pytest.approx(w.max())
    assert kd_o[5] == pytest.approx((33.5 - 1e-3) / 40.0) and q[5] == q_meas[5]
    # An in-limit, small command passes untouched.
    q2, *_, flags2, _ = sl.limit_command(q_meas + 0.01, np.zeros(12), np.zeros(12), [100.0] * 12,
                                         [2.0] * 12, q_meas, np.zeros(12), q_meas, lim)
    assert flags2 == (False,) * 4 and np.allclose(q2, q_meas + 0.01)
