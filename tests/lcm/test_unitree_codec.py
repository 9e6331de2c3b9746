"""Byte-level tests of the Unitree A1 SDK v3.3 codecs (no Drake, no LCM transport)."""

import logging
import struct
import threading

import numpy as np
import pytest

from dt_drake.lcm import unitree as u
from dt_drake.lcm.unitree import (
    CHANNEL_LOW_CMD,
    CHANNEL_LOW_STATE,
    IMU,
    LED,
    LOW_LEVEL,
    MODE_DAMPING,
    MODE_SERVO,
    NO_MESSAGE,
    POS_STOP_F,
    VEL_STOP_F,
    GuardedLowCmd,
    GuardedLowState,
    LowCmd,
    LowState,
    MotorCmd,
    MotorState,
    PayloadError,
    guarded,
    rejections,
    rejections_total,
    reset_rejections,
)

F32 = np.float32


@pytest.fixture(autouse=True)
def _clean_counter():
    reset_rejections()
    yield
    reset_rejections()


def f32(x):
    """The float64 value a float32 field carries."""
    return float(F32(x))


# ----------------------------------------------------------------------------------------------
# An independent packer: the SDK layout written field by field with struct, not using the codec.
# ----------------------------------------------------------------------------------------------
def pack_low_state_by_hand(v):
    out = b""
    out += struct.pack("<B", v["levelFlag"])
    out += struct.pack("<H", v["commVersion"])
    out += struct.pack("<H", v["robotID"])
    out += struct.pack("<I", v["SN"])
    out += struct.pack("<B", v["bandWidth"])
    assert len(out) == 10
    out += struct.pack("<4f", *v["quaternion"])
    out += struct.pack("<3f", *v["gyroscope"])
    out += struct.pack("<3f", *v["accelerometer"])
    out += struct.pack("<3f", *v["rpy"])
    out += struct.pack("<b", v["imu_temperature"])
    assert len(out) == 63
    for m in v["motors"]:
        out += struct.pack("<B", m["mode"])
        for name in ("q", "dq", "ddq", "tauEst", "q_raw", "dq_raw", "ddq_raw"):
            out += struct.pack("<f", m[name])
        out += struct.pack("<b", m["temperature"])
        out += struct.pack("<2I", *m["reserve"])
    assert len(out) == 823
    out += struct.pack("<4h", *v["footForce"])
    out += struct.pack("<4h", *v["footForceEst"])
    out += struct.pack("<I", v["tick"])
    out += bytes(v["wirelessRemote"])
    out += struct.pack("<I", v["reserve"])
    out += struct.pack("<I", v["crc"])
    assert len(out) == 891
    return out


def sample_state_values(seed=0):
    rng = np.random.default_rng(seed)
    r = lambda n: [f32(x) for x in rng.uniform(-10, 10, n)]  # noqa: E731
    return {
        "levelFlag": 0xFF, "commVersion": 0x1234, "robotID": 0xBEEF, "SN": 0x01020304,
        "bandWidth": 0x3A,
        "quaternion": r(4), "gyroscope": r(3), "accelerometer": r(3), "rpy": r(3),
        "imu_temperature": -17,
        "motors": [{
            "mode": int(rng.integers(0, 256)),
            **{name: f32(rng.uniform(-30, 30)) for name in
               ("q", "dq", "ddq", "tauEst", "q_raw", "dq_raw", "ddq_raw")},
            "temperature": int(rng.integers(-128, 128)),
            "reserve": [int(x) for x in rng.integers(0, 2**32, 2, dtype=np.uint64)],
        } for _ in range(20)],
        "footForce": [int(x) for x in rng.integers(-32768, 32768, 4)],
        "footForceEst": [int(x) for x in rng.integers(-32768, 32768, 4)],
        "tick": 0xFEDCBA98,
        "wirelessRemote": bytes(rng.integers(0, 256, 40, dtype=np.uint8)),
        "reserve": 0x0BADF00D,
        "crc": 0xCAFEBABE,
    }


# ----------------------------------------------------------------------------------------------
# Sizes and constants
# ----------------------------------------------------------------------------------------------
def test_sizes_of_default_encodings():
    assert len(MotorCmd().encode()) == 33
    assert len(MotorState().encode()) == 38
    assert len(IMU().encode()) == 53
    assert len(LED().encode()) == 3
    assert len(LowCmd().encode()) == 730
    assert len(LowState().encode()) == 891
    assert len(GuardedLowCmd().encode()) == 730
    assert len(GuardedLowState().encode()) == 891
    assert (LowCmd.SIZE, LowState.SIZE) == (730, 891)


def test_dtypes_match_the_layout():
    assert u.MOTOR_CMD_DTYPE.itemsize == 33
    assert u.MOTOR_STATE_DTYPE.itemsize == 38
    assert u.IMU_DTYPE.itemsize == 53
    assert u.LED_DTYPE.itemsize == 3
    assert u.LOW_CMD_DTYPE.itemsize == 730
    assert u.LOW_STATE_DTYPE.itemsize == 891
    st = u.LOW_STATE_DTYPE.fields
    assert (st["imu"][1], st["motorState"][1], st["footForce"][1], st["tick"][1],
            st["crc"][1]) == (10, 63, 823, 839, 887)
    cmd = u.LOW_CMD_DTYPE.fields
    assert (cmd["motorCmd"][1], cmd["led"][1], cmd["wirelessRemote"][1], cmd["crc"][1]) == (
        10, 670, 682, 726)


def test_constants():
    assert LOW_LEVEL == 0xFF and MODE_SERVO == 0x0A and MODE_DAMPING == 0x00
    assert POS_STOP_F == 2.146e9 and VEL_STOP_F == 16000.0
    assert CHANNEL_LOW_CMD == "LCM_Low_Cmd" and CHANNEL_LOW_STATE == "LCM_Low_State"


# ----------------------------------------------------------------------------------------------
# Field offsets, found by writing distinctive values
# ----------------------------------------------------------------------------------------------
def test_low_state_field_offsets():
    st = LowState()
    st.level_flag, st.comm_version, st.robot_id, st.sn, st.bandwidth = (
        0xFF, 0x1122, 0x3344, 0x55667788, 0x99)
    st.imu.quaternion = [0.25, -0.5, 0.75, -1.25]
    st.imu.temperature = -7
    st.mode[0], st.mode[19] = 0xA5, 0x5A
    st.q[0], st.q[19] = 1.5, -2.5
    st.foot_force = [1111, -2222, 3333, -4444]
    st.foot_force_est = [5555, -6666, 7777, -8888]
    st.tick = 0xDEADBEEF
    st.wireless_remote = bytes(range(100, 140))
    st.reserve, st.crc = 0x0BADF00D, 0xCAFEBABE
    b = st.encode()
    assert struct.unpack_from("<BHHIB", b, 0) == (0xFF, 0x1122, 0x3344, 0x55667788, 0x99)
    assert b.find(struct.pack("<4f", 0.25, -0.5, 0.75, -1.25)) == 10
    assert struct.unpack_from("<b", b, 10 + 52)[0] == -7
    assert b[63] == 0xA5 and struct.unpack_from("<f", b, 64)[0] == 1.5
    assert b[63 + 19 * 38] == 0x5A and struct.unpack_from("<f", b, 64 + 19 * 38)[0] == -2.5
    assert b.find(struct.pack("<4h", 1111, -2222, 3333, -4444)) == 823
    assert b.find(struct.pack("<4h", 5555, -6666, 7777, -8888)) == 831
    assert b.find(struct.pack("<I", 0xDEADBEEF)) == 839
    assert b.find(bytes(range(100, 140))) == 843
    assert b.find(struct.pack("<I", 0x0BADF00D)) == 883
    assert b.find(struct.pack("<I", 0xCAFEBABE)) == 887


def test_low_cmd_field_offsets():
    cmd = LowCmd()
    cmd.mode[0], cmd.mode[11], cmd.mode[19] = 0x0A, 0xB1, 0xC3
    cmd.q[0], cmd.dq[0], cmd.tau[0], cmd.kp[0], cmd.kd[0] = 0.125, -0.25, 3.5, 40.0, 1.75
    cmd.q[19] = -3.0
    cmd.led[:] = [[1, 2, 3], [4, 5, 6], [7, 8, 9], [10, 11, 12]]
    cmd.wireless_remote = bytes(range(200, 240))
    cmd.reserve, cmd.crc = 0x0BADF00D, 0xCAFEBABE
    b = cmd.encode()
    assert b[0] == 0xFF
    assert b[10] == 0x0A and b[10 + 11 * 33] == 0xB1 and b[10 + 19 * 33] == 0xC3
    assert b.find(struct.pack("<5f", 0.125, -0.25, 3.5, 40.0, 1.75)) == 11
    assert struct.unpack_from("<f", b, 11 + 19 * 33)[0] == -3.0
    assert b.find(bytes(range(1, 13))) == 670
    assert b.find(bytes(range(200, 240))) == 682
    assert b.find(struct.pack("<I", 0x0BADF00D)) == 722
    assert b.find(struct.pack("<I", 0xCAFEBABE)) == 726


# ----------------------------------------------------------------------------------------------
# Independent packing and round trips
# ----------------------------------------------------------------------------------------------
def test_hand_packed_low_state_decodes_to_the_same_values():
    v = sample_state_values(1)
    b = pack_low_state_by_hand(v)
    st = LowState.decode(b)
    assert st.valid and st.error is None
    assert (st.level_flag, st.comm_version, st.robot_id, st.sn, st.bandwidth) == (
        v["levelFlag"], v["commVersion"], v["robotID"], v["SN"], v["bandWidth"])
    np.testing.assert_array_equal(st.imu.quaternion, v["quaternion"])
    np.testing.assert_array_equal(st.imu.gyroscope, v["gyroscope"])
    np.testing.assert_array_equal(st.imu.accelerometer, v["accelerometer"])
    np.testing.assert_array_equal(st.imu.rpy, v["rpy"])
    assert st.imu.temperature == v["imu_temperature"]
    ms = v["motors"]
    np.testing.assert_array_equal(st.mode, [m["mode"] for m in ms])
    for attr, name in [("q", "q"), ("dq", "dq"), ("ddq", "ddq"), ("tau_est", "tauEst"),
                       ("q_raw", "q_raw"), ("dq_raw", "dq_raw"), ("ddq_raw", "ddq_raw")]:
        arr = getattr(st, attr)
        assert arr.shape == (20,) and arr.dtype == np.float64
        np.testing.assert_array_equal(arr, [m[name] for m in ms])
    np.testing.assert_array_equal(st.temperature, [m["temperature"] for m in ms])
    np.testing.assert_array_equal(st.motor_reserve, [m["reserve"] for m in ms])
    np.testing.assert_array_equal(st.foot_force, v["footForce"])
    np.testing.assert_array_equal(st.foot_force_est, v["footForceEst"])
    assert st.foot_force.dtype == np.int16
    assert st.tick == v["tick"] and st.wireless_remote == v["wirelessRemote"]
    assert (st.reserve, st.crc) == (v["reserve"], v["crc"])
    # ... and encodes back to exactly the hand-packed bytes.
    assert st.encode() == b
    # The structured dtype agrees too.
    rec = np.frombuffer(b, u.LOW_STATE_DTYPE)[0]
    assert rec["tick"] == v["tick"] and rec["motorState"]["tauEst"][3] == F32(ms[3]["tauEst"])


def test_low_state_round_trip_from_object():
    st = LowState.from_joints(np.linspace(-1, 1, 12), np.linspace(2, 3, 12), np.linspace(-5, 5, 12),
                              quaternion=[0.9, 0.1, -0.2, 0.3], gyroscope=[0.1, 0.2, 0.3],
                              accelerometer=[0.0, 0.5, 9.8], rpy=[0.01, -0.02, 0.03],
                              foot_force=[10, 20, 30, 40], tick=123456)
    st.temperature[:12] = np.arange(12) - 6
    st.foot_force_est[:] = [-1, -2, -3, -4]
    b = st.encode()
    back = LowState.decode(b)
    np.testing.assert_array_equal(back.floats, st.floats.astype(F32))
    np.testing.assert_array_equal(back.imu.floats, st.imu.floats.astype(F32))
    np.testing.assert_array_equal(back.temperature, st.temperature)
    np.testing.assert_array_equal(back.mode[:12], MODE_SERVO)
    assert back.tick == 123456 and back.encode() == b
    q, dq, tau = back.joint_state()
    np.testing.assert_allclose(q, np.linspace(-1, 1, 12), atol=1e-6)
    assert tau.shape == (12,)


def test_low_cmd_round_trip():
    rng = np.random.default_rng(3)
    cmd = LowCmd()
    cmd.level_flag, cmd.comm_version, cmd.robot_id, cmd.sn, cmd.bandwidth = 0xFF, 3, 4, 5, 6
    cmd.mode = rng.integers(0, 256, 20).astype(np.uint8)
    for name in ("q", "dq", "tau", "kp", "kd"):
        setattr(cmd, name, rng.uniform(-100, 100, 20).astype(F32))
    cmd.motor_reserve = rng.integers(0, 2**32, (20, 3), dtype=np.uint64).astype(np.uint32)
    cmd.led = rng.integers(0, 256, (4, 3)).astype(np.uint8)
    cmd.wireless_remote = bytes(rng.integers(0, 256, 40, dtype=np.uint8))
    cmd.reserve, cmd.crc = 77, 0xFFFFFFFF
    b = cmd.encode()
    back = LowCmd.decode(b)
    for name in ("mode", "q", "dq", "tau", "kp", "kd", "motor_reserve", "led"):
        np.testing.assert_array_equal(getattr(back, name), getattr(cmd, name), err_msg=name)
    assert (back.wireless_remote, back.reserve, back.crc) == (cmd.wireless_remote, 77, 0xFFFFFFFF)
    assert back.encode() == b


def test_small_struct_round_trips():
    mc = MotorCmd(MODE_SERVO, 0.5, -1.0, 2.0, 20.0, 0.5, reserve=(1, 2, 3))
    b = mc.encode()
    assert b == struct.pack("<B5f3I", 0x0A, 0.5, -1.0, 2.0, 20.0, 0.5, 1, 2, 3)
    back = MotorCmd.decode(b)
    assert (back.mode, back.q, back.kd, back.reserve) == (0x0A, 0.5, 0.5, (1, 2, 3))
    ms = MotorState(1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, -40, (9, 10))
    back = MotorState.decode(ms.encode())
    assert (back.tau_est, back.ddq_raw, back.temperature, back.reserve) == (1.0, 1.75, -40, (9, 10))
    imu = IMU([1, 0, 0, 0], [0.5, 0.25, 0.125], [0, 0, 9.75], [0.1, 0.2, 0.3], temperature=33)
    back = IMU.decode(imu.encode())
    np.testing.assert_array_equal(back.accelerometer, [0, 0, 9.75])
    assert back.temperature == 33
    led = LED.decode(bytes([7, 8, 9]))
    assert (led.r, led.g, led.b) == (7, 8, 9)
    # The LowState motor block is 20 MotorStates back to back.
    st = LowState.decode(pack_low_state_by_hand(sample_state_values(2)))
    b = st.encode()
    m5 = MotorState.decode(b[63 + 5 * 38: 63 + 6 * 38])
    assert m5.q == st.q[5] and m5.temperature == st.temperature[5]
    assert IMU.decode(b[10:63]).quaternion.tolist() == st.imu.quaternion.tolist()


def test_decoded_arrays_are_writable_and_independent():
    b = LowState.from_joints(np.ones(12)).encode()
    a, c = LowState.decode(b), LowState.decode(b)
    a.q[0] = 42.0
    a.foot_force[0] = 7
    assert c.q[0] == 1.0 and c.foot_force[0] == 0
    d = a.copy()
    d.q[1] = -3.0
    d.imu.quaternion[0] = 0.0
    assert a.q[1] == 1.0 and a.imu.quaternion[0] == 1.0


def test_default_encode_and_defaults():
    cmd = LowCmd()
    assert cmd.level_flag == LOW_LEVEL and not cmd.mode.any() and not cmd.kp.any()
    st = LowState()
    assert st.valid and st.imu.quaternion.tolist() == [1.0, 0.0, 0.0, 0.0]
    assert LowState.decode(st.encode()).encode() == st.encode()


# ----------------------------------------------------------------------------------------------
# Helpers: from_joints, damping
# ----------------------------------------------------------------------------------------------
def test_from_joints():
    q = np.linspace(-0.5, 0.5, 12)
    cmd = LowCmd.from_joints(q, 0.1, np.arange(12.0), 100.0, 2.0)
    assert cmd.level_flag == 0xFF
    np.testing.assert_array_equal(cmd.mode[:12], MODE_SERVO)
    np.testing.assert_array_equal(cmd.mode[12:], 0)
    np.testing.assert_array_equal(cmd.q[:12], q)
    np.testing.assert_array_equal(cmd.dq[:12], 0.1)
    np.testing.assert_array_equal(cmd.tau[:12], np.arange(12.0))
    np.testing.assert_array_equal(cmd.kp[:12], 100.0)
    np.testing.assert_array_equal(cmd.kd[:12], 2.0)
    assert not cmd.floats[:, 12:].any()
    qq, dq, tau, kp, kd = cmd.joint_targets()
    np.testing.assert_array_equal(qq, q)
    b = cmd.encode()
    assert b[10] == 0x0A and b[10 + 11 * 33] == 0x0A and b[10 + 12 * 33] == 0
    with pytest.raises(ValueError):
        LowCmd.from_joints(np.zeros(11))
    with pytest.raises(ValueError):
        LowCmd.from_joints(np.zeros(12), kp=np.zeros(20))


def test_damping_command():
    cmd = LowCmd.damping()
    np.testing.assert_array_equal(cmd.mode[:12], MODE_SERVO)
    np.testing.assert_array_equal(cmd.kp[:12], 0.0)
    assert (cmd.kd[:12] > 0).all()
    np.testing.assert_array_equal(cmd.dq[:12], 0.0)  # damp towards zero velocity
    np.testing.assert_array_equal(cmd.tau[:12], 0.0)
    np.testing.assert_array_equal(cmd.q[:12], POS_STOP_F)
    assert LowCmd.decode(cmd.encode()).kd[0] == cmd.kd[0]
    stop = LowCmd.damping(mode=MODE_DAMPING)
    np.testing.assert_array_equal(stop.mode, 0)
    assert LowCmd.damping(kd=3.0).kd[5] == 3.0


def test_torque_only_command_uses_stop_placeholders():
    cmd = LowCmd.from_joints(POS_STOP_F, VEL_STOP_F, np.full(12, 1.5), 0.0, 0.0)
    back = LowCmd.decode(cmd.encode())
    assert back.q[0] == f32(POS_STOP_F) and back.dq[0] == VEL_STOP_F and back.tau[11] == 1.5


# ----------------------------------------------------------------------------------------------
# Strict rejection
# ----------------------------------------------------------------------------------------------
GOOD_STATE = LowState.from_joints(np.ones(12)).encode()
GOOD_CMD = LowCmd.from_joints(np.ones(12), kp=20, kd=0.5).encode()


def with_float(payload, offset, value):
    b = bytearray(payload)
    struct.pack_into("<f", b, offset, value)
    return bytes(b)


@pytest.mark.parametrize("n", [0, 1, 890, 892, 730, 2 * 891])
def test_strict_low_state_rejects_wrong_length(n):
    with pytest.raises(PayloadError, match=f"{n} bytes, expected 891") as info:
        LowState.decode(bytes(n))
    assert info.value.reason == "length" and isinstance(info.value, ValueError)


@pytest.mark.parametrize("offset,field", [
    (10, "imu"),                 # quaternion w
    (10 + 16, "imu"),            # gyroscope x
    (64, "q[0]"),                # motor 0 q
    (64 + 4, "dq[0]"),           # motor 0 dq
    (64 + 19 * 38 + 12, "tau_est[19]"),  # unused motor 19 tauEst
    (64 + 7 * 38 + 24, "ddq_raw[7]"),
])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_strict_low_state_rejects_non_finite(offset, field, value):
    with pytest.raises(PayloadError, match="non-finite") as info:
        LowState.decode(with_float(GOOD_STATE, offset, value))
    assert info.value.reason == "non_finite"
    assert field in str(info.value)


def test_strict_low_cmd_rejects():
    with pytest.raises(PayloadError, match="729 bytes, expected 730"):
        LowCmd.decode(GOOD_CMD[:-1])
    with pytest.raises(PayloadError, match=r"kd\[3\]"):
        LowCmd.decode(with_float(GOOD_CMD, 11 + 3 * 33 + 16, float("nan")))
    with pytest.raises(PayloadError) as info:
        LowCmd.decode("not bytes")
    assert info.value.reason == "type"
    # bytearray and memoryview are accepted
    assert LowCmd.decode(bytearray(GOOD_CMD)).encode() == GOOD_CMD
    assert LowCmd.decode(memoryview(GOOD_CMD)).encode() == GOOD_CMD


def test_encode_refuses_non_finite_commands():
    cmd = LowCmd.from_joints(np.zeros(12), kp=20, kd=0.5)
    cmd.q[4] = np.nan
    with pytest.raises(PayloadError, match=r"q\[4\]"):
        cmd.encode()
    cmd.q[4] = 1e39  # overflows float32 (numpy also warns about the cast)
    with pytest.raises(PayloadError), np.errstate(over="ignore"):
        cmd.encode()
    st = LowState()
    st.imu.gyroscope[1] = np.inf
    with pytest.raises(PayloadError):
        st.encode()
    with pytest.raises(PayloadError):
        MotorCmd(q=float("nan")).encode()


def test_small_structs_reject():
    with pytest.raises(PayloadError):
        MotorCmd.decode(bytes(32))
    with pytest.raises(PayloadError):
        MotorState.decode(struct.pack("<B7fb2I", 0, float("nan"), 0, 0, 0, 0, 0, 0, 0, 0, 0))
    with pytest.raises(PayloadError):
        IMU.decode(bytes(54))
    with pytest.raises(PayloadError):
        LED.decode(bytes(4))


# ----------------------------------------------------------------------------------------------
# Guarded decode
# ----------------------------------------------------------------------------------------------
def test_guarded_default_is_invalid_but_uncounted():
    st = GuardedLowState()
    assert not st.valid and st.error == NO_MESSAGE
    assert isinstance(st, LowState)
    assert rejections() == {}
    assert not GuardedLowCmd().valid


def test_guarded_decode_never_raises_and_counts():
    good = GuardedLowState.decode(GOOD_STATE)
    assert good.valid and good.error is None and type(good) is GuardedLowState
    np.testing.assert_array_equal(good.q[:12], 1.0)

    bad_len = GuardedLowState.decode(GOOD_STATE[:-3])
    assert not bad_len.valid and "888 bytes" in bad_len.error
    bad_nan = GuardedLowState.decode(with_float(GOOD_STATE, 64, float("nan")))
    assert not bad_nan.valid and "non-finite" in bad_nan.error
    bad_type = GuardedLowState.decode(None)
    assert not bad_type.valid
    assert rejections() == {"length": 1, "non_finite": 1, "type": 1}
    assert rejections("LowState") == {"length": 1, "non_finite": 1, "type": 1}
    assert rejections("LowCmd") == {}

    bad_cmd = GuardedLowCmd.decode(b"\x00" * 12)
    assert not bad_cmd.valid and type(bad_cmd) is GuardedLowCmd
    assert rejections("LowCmd") == {"length": 1}
    assert rejections_total() == 4
    # invalid instances still encode (to a harmless default)
    assert len(bad_cmd.encode()) == 730
    reset_rejections()
    assert rejections() == {} and rejections_total() == 0


def test_guarded_catches_unexpected_exceptions():
    class Weird(u.LED):
        __slots__ = ()

        @classmethod
        def decode(cls, data):
            raise RuntimeError("boom")

    GW = guarded(Weird)
    out = GW.decode(b"abc")
    assert not out.valid and "RuntimeError: boom" in out.error
    assert rejections("Weird") == {"error": 1}
    assert guarded(Weird) is GW and guarded(LowState) is GuardedLowState


def test_guarded_counter_is_thread_safe():
    bad = b"\x01" * 5

    def worker():
        for _ in range(250):
            GuardedLowState.decode(bad)

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert rejections() == {"length": 1000}


def test_rejections_are_logged_rate_limited(caplog):
    caplog.set_level(logging.WARNING, logger="dt_drake.lcm.unitree")
    for _ in range(50):
        GuardedLowState.decode(b"short")
    warnings = [r for r in caplog.records if r.name == "dt_drake.lcm.unitree"]
    assert 1 <= len(warnings) < 5
    assert "rejected LowState payload" in warnings[0].getMessage()
    assert rejections_total() == 50
