"""Unitree A1 low-level payloads (``unitree_legged_sdk`` v3.3.x) as packed little-endian codecs.

The robot-side ``lcm_server`` puts the SDK's C structs on LCM byte for byte (``#pragma pack(1)``,
little-endian; no lcm-gen fingerprint).  This module produces and parses exactly those layouts:

=============  ======  ==========================================================================
struct         bytes   layout
=============  ======  ==========================================================================
MotorCmd       33      u8 mode; f32 q, dq, tau, Kp, Kd; u32 reserve[3]
MotorState     38      u8 mode; f32 q, dq, ddq, tauEst, q_raw, dq_raw, ddq_raw; i8 temperature;
                       u32 reserve[2]
IMU            53      f32 quaternion[4] (w, x, y, z), gyroscope[3], accelerometer[3], rpy[3];
                       i8 temperature
LED            3       u8 r, g, b
LowCmd         730     header(10) motorCmd[20]@10 led[4]@670 wirelessRemote[40]@682
                       reserve@722 crc@726
LowState       891     header(10) imu@10 motorState[20]@63 footForce[4]@823 footForceEst[4]@831
                       tick@839 wirelessRemote[40]@843 reserve@883 crc@887
=============  ======  ==========================================================================

header = u8 levelFlag; u16 commVersion; u16 robotID; u32 SN; u8 bandWidth.

Every class is default-constructible, has ``encode() -> bytes`` and a ``decode(data)`` callable on
the class, so it can serve as the ``lcm_type`` of Drake's ``LcmPublisherSystem.Make`` /
``LcmSubscriberSystem.Make``.  Floats are held as float64 numpy arrays (converted to float32 on
the wire); the 20 motor slots are (20,) arrays, of which the A1 uses 0..11 in
:data:`dt_drake.core.a1.JOINT_NAMES` order (FR, FL, RR, RL x hip, thigh, calf).

Strict path: ``X.decode(data)`` raises :class:`PayloadError` (a ``ValueError``) on a wrong length,
a non-bytes argument or any non-finite float field (all 20 motor slots, IMU included);
``LowCmd.encode()`` / ``LowState.encode()`` likewise refuse non-finite values (and values that
overflow float32), so NaN never goes to the robot.

Guarded path (subscriber side): :class:`GuardedLowState` / :class:`GuardedLowCmd` (or
:func:`guarded` for any class here) have a ``decode`` that never raises.  A bad payload gives an
instance with ``valid = False`` and ``error = "<message>"``, is counted in a process-wide,
thread-safe counter (:func:`rejections`, :func:`reset_rejections`) and logged (rate-limited).
A default-constructed guarded instance (what a Drake subscriber outputs before its first message)
is also ``valid = False`` (``error == NO_MESSAGE``) but is not counted.  Consumers must check
``.valid`` before using the numbers.

Note on Drake: ``LcmSubscriberSystem`` stores only the newest raw payload when
``DrakeLcm.HandleSubscriptions`` runs and calls ``decode`` in its update event (inside
``Simulator.AdvanceTo``), so a payload overwritten before the next update is never decoded nor
counted, and an exception from a strict ``decode`` surfaces from ``AdvanceTo``.
"""

from __future__ import annotations

import logging
import math
import struct
import threading
import time
from collections import Counter

import numpy as np

from dt_drake.core.a1 import GRAVITY

__all__ = [
    "LOW_LEVEL",
    "HIGH_LEVEL",
    "MODE_SERVO",
    "MODE_DAMPING",
    "POS_STOP_F",
    "VEL_STOP_F",
    "DAMPING_KD",
    "NUM_MOTORS",
    "NUM_USED_MOTORS",
    "CHANNEL_LOW_CMD",
    "CHANNEL_LOW_STATE",
    "CHANNEL_HIGH_CMD",
    "CHANNEL_HIGH_STATE",
    "NO_MESSAGE",
    "PayloadError",
    "MotorCmd",
    "MotorState",
    "IMU",
    "LED",
    "LowCmd",
    "LowState",
    "GuardedLowCmd",
    "GuardedLowState",
    "guarded",
    "rejections",
    "rejections_total",
    "reset_rejections",
    "MOTOR_CMD_DTYPE",
    "MOTOR_STATE_DTYPE",
    "IMU_DTYPE",
    "LED_DTYPE",
    "LOW_CMD_DTYPE",
    "LOW_STATE_DTYPE",
]

# ----------------------------------------------------------------------------------------------
# Constants
# ----------------------------------------------------------------------------------------------
LOW_LEVEL = 0xFF
HIGH_LEVEL = 0x00
MODE_SERVO = 0x0A  # PD + feed-forward: tau + Kp (q_cmd - q) + Kd (dq_cmd - dq)
MODE_DAMPING = 0x00  # motor "stop" mode: the motor ignores targets and gains
POS_STOP_F = 2.146e9  # "no position target"
VEL_STOP_F = 16000.0  # "no velocity target"
# Damping as SDK users command it: servo mode, Kp = 0, Kd > 0, dq target 0, no feed-forward.
DAMPING_KD = 8.0
NUM_MOTORS = 20
NUM_USED_MOTORS = 12

CHANNEL_LOW_CMD = "LCM_Low_Cmd"
CHANNEL_LOW_STATE = "LCM_Low_State"
CHANNEL_HIGH_CMD = "LCM_High_Cmd"
CHANNEL_HIGH_STATE = "LCM_High_State"

NO_MESSAGE = "no message received yet"

# ----------------------------------------------------------------------------------------------
# numpy structured dtypes (documentation, tests and ad-hoc inspection; the codecs below use
# direct strided views, which are faster).  Each has the named SDK fields; the grouped "f"
# fields overlap the named floats.
# ----------------------------------------------------------------------------------------------
_HEADER = [("levelFlag", "u1", 0), ("commVersion", "<u2", 1), ("robotID", "<u2", 3),
           ("SN", "<u4", 5), ("bandWidth", "u1", 9)]


def _dtype(fields, itemsize):
    return np.dtype({
        "names": [f[0] for f in fields],
        "formats": [f[1] for f in fields],
        "offsets": [f[2] for f in fields],
        "itemsize": itemsize,
    })


MOTOR_CMD_DTYPE = _dtype([
    ("mode", "u1", 0), ("q", "<f4", 1), ("dq", "<f4", 5), ("tau", "<f4", 9), ("Kp", "<f4", 13),
    ("Kd", "<f4", 17), ("reserve", ("<u4", (3,)), 21), ("f", ("<f4", (5,)), 1)], 33)
MOTOR_STATE_DTYPE = _dtype([
    ("mode", "u1", 0), ("q", "<f4", 1), ("dq", "<f4", 5), ("ddq", "<f4", 9),
    ("tauEst", "<f4", 13), ("q_raw", "<f4", 17), ("dq_raw", "<f4", 21), ("ddq_raw", "<f4", 25),
    ("temperature", "i1", 29), ("reserve", ("<u4", (2,)), 30), ("f", ("<f4", (7,)), 1)], 38)
IMU_DTYPE = _dtype([
    ("quaternion", ("<f4", (4,)), 0), ("gyroscope", ("<f4", (3,)), 16),
    ("accelerometer", ("<f4", (3,)), 28), ("rpy", ("<f4", (3,)), 40), ("temperature", "i1", 52),
    ("f", ("<f4", (13,)), 0)], 53)
LED_DTYPE = _dtype([("r", "u1", 0), ("g", "u1", 1), ("b", "u1", 2)], 3)
LOW_CMD_DTYPE = _dtype(_HEADER + [
    ("motorCmd", (MOTOR_CMD_DTYPE, (20,)), 10), ("led", (LED_DTYPE, (4,)), 670),
    ("wirelessRemote", ("u1", (40,)), 682), ("reserve", "<u4", 722), ("crc", "<u4", 726)], 730)
LOW_STATE_DTYPE = _dtype(_HEADER + [
    ("imu", IMU_DTYPE, 10), ("motorState", (MOTOR_STATE_DTYPE, (20,)), 63),
    ("footForce", ("<i2", (4,)), 823), ("footForceEst", ("<i2", (4,)), 831),
    ("tick", "<u4", 839), ("wirelessRemote", ("u1", (40,)), 843), ("reserve", "<u4", 883),
    ("crc", "<u4", 887)], 891)

# Non-overlapping motor-block dtypes used by the codecs (np.frombuffer + field access is several
# times cheaper than np.ndarray(buffer=..., strides=...)).
_MC_FAST = np.dtype([("mode", "u1"), ("f", "<f4", (5,)), ("reserve", "<u4", (3,))])
_MS_FAST = np.dtype([("mode", "u1"), ("f", "<f4", (7,)), ("temperature", "i1"),
                     ("reserve", "<u4", (2,))])
assert _MC_FAST.itemsize == 33 and _MS_FAST.itemsize == 38

# Byte offsets used by the codecs.
_CMD_MOTOR0 = 10
_CMD_LED = 670
_CMD_TAIL = 682  # wirelessRemote[40], reserve, crc
_ST_IMU = 10
_ST_MOTOR0 = 63
_ST_FOOT = 823  # footForce[4], footForceEst[4]
_ST_TAIL = 839  # tick, wirelessRemote[40], reserve, crc
_CMD_SIZE = 730
_ST_SIZE = 891
_MC_SIZE = 33
_MS_SIZE = 38

_HEADER_S = struct.Struct("<BHHIB")  # 10 bytes
_CMD_TAIL_S = struct.Struct("<40sII")  # 48 bytes at 682
_ST_TAIL_S = struct.Struct("<I40sII")  # 52 bytes at 839
_MOTOR_CMD_S = struct.Struct("<B5f3I")
_MOTOR_STATE_S = struct.Struct("<B7fb2I")
_IMU_S = struct.Struct("<13fb")
_LED_S = struct.Struct("<3B")
_I8_S = struct.Struct("<b")

assert _HEADER_S.size == 10 and _CMD_TAIL_S.size == 48 and _ST_TAIL_S.size == 52
assert _MOTOR_CMD_S.size == MOTOR_CMD_DTYPE.itemsize == _MC_SIZE
assert _MOTOR_STATE_S.size == MOTOR_STATE_DTYPE.itemsize == _MS_SIZE
assert _IMU_S.size == IMU_DTYPE.itemsize == 53 and _LED_S.size == LED_DTYPE.itemsize == 3
assert LOW_CMD_DTYPE.itemsize == _CMD_SIZE and LOW_STATE_DTYPE.itemsize == _ST_SIZE
assert _CMD_MOTOR0 + 20 * _MC_SIZE == _CMD_LED and _CMD_LED + 12 == _CMD_TAIL
assert _CMD_TAIL + _CMD_TAIL_S.size == _CMD_SIZE
assert _ST_IMU + 53 == _ST_MOTOR0 and _ST_MOTOR0 + 20 * _MS_SIZE == _ST_FOOT
assert _ST_FOOT + 16 == _ST_TAIL and _ST_TAIL + _ST_TAIL_S.size == _ST_SIZE

_F8 = np.float64
_BYTES_LIKE = (bytes, bytearray, memoryview)


# ----------------------------------------------------------------------------------------------
# Errors and the rejection counter
# ----------------------------------------------------------------------------------------------
class PayloadError(ValueError):
    """A payload that does not match the SDK layout (or carries non-finite floats).

    ``reason`` is a short key: ``"length"`` (wrong size), ``"type"`` (not bytes-like) or
    ``"non_finite"`` (NaN / inf, or a value that overflows float32 on encode).  Guarded decoders
    count any other exception under ``"error"``.
    """

    def __init__(self, message: str, reason: str = "invalid"):
        super().__init__(message)
        self.reason = reason


_log = logging.getLogger(__name__)
_lock = threading.Lock()
_counts: Counter = Counter()  # (kind, reason) -> count
_last_log: dict = {}  # (kind, reason) -> [last log time, suppressed since]
_LOG_INTERVAL_S = 1.0


def _record_rejection(kind: str, reason: str, message: str) -> None:
    key = (kind, reason)
    now = time.monotonic()
    with _lock:
        _counts[key] += 1
        total = _counts[key]
        entry = _last_log.get(key)
        if entry is not None and now - entry[0] < _LOG_INTERVAL_S:
            entry[1] += 1
            return
        suppressed = entry[1] if entry is not None else 0
        _last_log[key] = [now, 0]
    more = f" ({suppressed} more since last warning)" if suppressed else ""
    _log.warning("rejected %s payload (%s, %d so far)%s: %s", kind, reason, total, more, message)


def rejections(kind: str | None = None) -> dict:
    """Counts of payloads rejected by guarded decoders, per reason.

    ``kind`` (e.g. ``"LowState"``) restricts to one message class; ``None`` sums over all.
    """
    out: Counter = Counter()
    with _lock:
        for (k, reason), n in _counts.items():
            if kind is None or k == kind:
                out[reason] += n
    return dict(out)


def rejections_total(kind: str | None = None) -> int:
    """Total number of rejected payloads (optionally of one message class)."""
    return sum(rejections(kind).values())


def reset_rejections() -> None:
    """Zero the rejection counter (and the log rate limiter)."""
    with _lock:
        _counts.clear()
        _last_log.clear()


# ----------------------------------------------------------------------------------------------
# Helpers
# ----------------------------------------------------------------------------------------------
def _check_bytes(data, size: int, kind: str):
    if not isinstance(data, _BYTES_LIKE):
        raise PayloadError(f"{kind}: expected bytes, got {type(data).__name__}", "type")
    n = len(data) if not isinstance(data, memoryview) else data.nbytes
    if n != size:
        raise PayloadError(f"{kind}: payload is {n} bytes, expected {size}", "length")
    return data


def _nonfinite_message(kind: str, names, arrays) -> str:
    bad = []
    for name, arr in zip(names, arrays):
        idx = np.flatnonzero(~np.isfinite(np.asarray(arr, dtype=_F8)))
        if idx.size:
            bad.append(f"{name}[{', '.join(str(i) for i in idx[:6])}"
                       f"{', ...' if idx.size > 6 else ''}]")
    return f"{kind}: non-finite float field(s): {'; '.join(bad) or '?'}"


def _check_finite_scalars(kind: str, **values) -> None:
    bad = [k for k, v in values.items() if not math.isfinite(v)]
    if bad:
        raise PayloadError(f"{kind}: non-finite float field(s): {', '.join(bad)}", "non_finite")


def _row(store: str, index: int, doc: str):
    """A property exposing row ``index`` of the 2-D float64 array ``store`` (a writable view;
    assignment copies into the row, broadcasting scalars and refusing wrong shapes)."""

    def get(self):
        return getattr(self, store)[index]

    def set(self, value):
        getattr(self, store)[index] = value

    return property(get, set, doc=doc)


def _span(store: str, lo: int, hi: int, doc: str):
    """A property exposing ``store[lo:hi]`` of a 1-D array (writable view)."""

    def get(self):
        return getattr(self, store)[lo:hi]

    def set(self, value):
        getattr(self, store)[lo:hi] = value

    return property(get, set, doc=doc)


def _remote(value) -> bytes:
    b = bytes(value)
    if len(b) != 40:
        raise ValueError(f"wireless_remote: expected 40 bytes, got {len(b)}")
    return b


# ----------------------------------------------------------------------------------------------
# Small structs
# ----------------------------------------------------------------------------------------------
class MotorCmd:
    """One motor command (33 bytes): mode, q, dq, tau, kp, kd, reserve (3 x uint32)."""

    __slots__ = ("mode", "q", "dq", "tau", "kp", "kd", "reserve", "valid", "error")
    SIZE = _MC_SIZE

    def __init__(self, mode=0, q=0.0, dq=0.0, tau=0.0, kp=0.0, kd=0.0, reserve=(0, 0, 0)):
        self.mode, self.q, self.dq, self.tau, self.kp, self.kd = mode, q, dq, tau, kp, kd
        self.reserve = tuple(reserve)
        self.valid, self.error = True, None

    def encode(self) -> bytes:
        _check_finite_scalars("MotorCmd", q=self.q, dq=self.dq, tau=self.tau, kp=self.kp,
                              kd=self.kd)
        return _MOTOR_CMD_S.pack(self.mode, self.q, self.dq, self.tau, self.kp, self.kd,
                                 *self.reserve)

    @classmethod
    def decode(cls, data):
        _check_bytes(data, _MC_SIZE, "MotorCmd")
        v = _MOTOR_CMD_S.unpack(data)
        _check_finite_scalars("MotorCmd", q=v[1], dq=v[2], tau=v[3], kp=v[4], kd=v[5])
        return cls(v[0], *v[1:6], reserve=v[6:9])

    def __repr__(self):
        return (f"MotorCmd(mode=0x{self.mode:02X}, q={self.q:g}, dq={self.dq:g}, tau={self.tau:g}, "
                f"kp={self.kp:g}, kd={self.kd:g})")


class MotorState:
    """One motor state (38 bytes)."""

    __slots__ = ("mode", "q", "dq", "ddq", "tau_est", "q_raw", "dq_raw", "ddq_raw", "temperature",
                 "reserve", "valid", "error")
    SIZE = _MS_SIZE
    _FLOATS = ("q", "dq", "ddq", "tau_est", "q_raw", "dq_raw", "ddq_raw")

    def __init__(self, mode=0, q=0.0, dq=0.0, ddq=0.0, tau_est=0.0, q_raw=0.0, dq_raw=0.0,
                 ddq_raw=0.0, temperature=0, reserve=(0, 0)):
        self.mode, self.q, self.dq, self.ddq, self.tau_est = mode, q, dq, ddq, tau_est
        self.q_raw, self.dq_raw, self.ddq_raw = q_raw, dq_raw, ddq_raw
        self.temperature, self.reserve = temperature, tuple(reserve)
        self.valid, self.error = True, None

    def encode(self) -> bytes:
        _check_finite_scalars("MotorState", **{k: getattr(self, k) for k in self._FLOATS})
        return _MOTOR_STATE_S.pack(self.mode, *(getattr(self, k) for k in self._FLOATS),
                                   self.temperature, *self.reserve)

    @classmethod
    def decode(cls, data):
        _check_bytes(data, _MS_SIZE, "MotorState")
        v = _MOTOR_STATE_S.unpack(data)
        _check_finite_scalars("MotorState", **dict(zip(cls._FLOATS, v[1:8])))
        return cls(v[0], *v[1:8], temperature=v[8], reserve=v[9:11])

    def __repr__(self):
        return (f"MotorState(mode=0x{self.mode:02X}, q={self.q:g}, dq={self.dq:g}, "
                f"tau_est={self.tau_est:g}, temperature={self.temperature})")


class IMU:
    """IMU block (53 bytes): quaternion (w, x, y, z), gyroscope rad/s, accelerometer m/s^2, rpy,
    temperature (int8).  The 13 floats live in one float64 array ``floats``; the named
    attributes are writable views into it."""

    __slots__ = ("floats", "temperature", "valid", "error")
    SIZE = 53

    quaternion = _span("floats", 0, 4, "(4,) w, x, y, z")
    gyroscope = _span("floats", 4, 7, "(3,) rad/s")
    accelerometer = _span("floats", 7, 10, "(3,) m/s^2")
    rpy = _span("floats", 10, 13, "(3,) rad")

    def __init__(self, quaternion=(1.0, 0.0, 0.0, 0.0), gyroscope=(0.0, 0.0, 0.0),
                 accelerometer=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), temperature=0):
        self.floats = np.empty(13, _F8)
        self.quaternion, self.gyroscope = quaternion, gyroscope
        self.accelerometer, self.rpy = accelerometer, rpy
        self.temperature = int(temperature)
        self.valid, self.error = True, None

    @classmethod
    def _from_floats(cls, f: np.ndarray, temperature: int) -> "IMU":
        obj = cls.__new__(cls)
        obj.floats = f
        obj.temperature = temperature
        obj.valid, obj.error = True, None
        return obj

    def encode(self) -> bytes:
        buf = bytearray(53)
        f = np.ndarray((13,), "<f4", buffer=buf)
        f[:] = self.floats
        if not math.isfinite(f.sum(dtype=_F8)):
            raise PayloadError(_nonfinite_message("IMU", ("imu",), (f,)), "non_finite")
        _I8_S.pack_into(buf, 52, self.temperature)
        return bytes(buf)

    @classmethod
    def decode(cls, data):
        _check_bytes(data, 53, "IMU")
        f = np.frombuffer(data, "<f4", 13).astype(_F8)
        if not math.isfinite(f.sum()):
            raise PayloadError(_nonfinite_message("IMU", ("imu",), (f,)), "non_finite")
        return cls._from_floats(f, _I8_S.unpack_from(data, 52)[0])

    def copy(self) -> "IMU":
        obj = type(self)._from_floats(self.floats.copy(), self.temperature)
        obj.valid, obj.error = self.valid, self.error
        return obj

    __copy__ = copy

    def __deepcopy__(self, memo):
        return self.copy()

    def __repr__(self):
        return (f"IMU(quaternion={self.quaternion.tolist()}, gyroscope={self.gyroscope.tolist()}, "
                f"accelerometer={self.accelerometer.tolist()}, rpy={self.rpy.tolist()})")


class LED:
    """One foot LED (3 bytes): r, g, b."""

    __slots__ = ("r", "g", "b", "valid", "error")
    SIZE = 3

    def __init__(self, r=0, g=0, b=0):
        self.r, self.g, self.b = r, g, b
        self.valid, self.error = True, None

    def encode(self) -> bytes:
        return _LED_S.pack(self.r, self.g, self.b)

    @classmethod
    def decode(cls, data):
        _check_bytes(data, 3, "LED")
        return cls(*_LED_S.unpack(data))

    def __repr__(self):
        return f"LED({self.r}, {self.g}, {self.b})"


# ----------------------------------------------------------------------------------------------
# LowCmd
# ----------------------------------------------------------------------------------------------
class LowCmd:
    """Low-level command, 730 bytes (controller -> robot, channel ``LCM_Low_Cmd``).

    Attributes: ``level_flag, comm_version, robot_id, sn, bandwidth`` (ints); per motor (20,):
    ``mode`` uint8 and ``q, dq, tau, kp, kd`` float64 (writable views into the (5, 20) array
    ``floats``; assigning copies into it, so the shape must be (20,) or a scalar),
    ``motor_reserve`` (20, 3) uint32; ``led`` (4, 3) uint8 (r, g, b per foot);
    ``wireless_remote`` (40 bytes); ``reserve, crc`` (ints; the SDK's UDP sender computes the
    CRC itself, so ``crc`` may stay 0 over LCM); ``valid`` / ``error``.

    The default has ``level_flag = LOW_LEVEL`` and everything else zero (every motor in mode 0x00,
    i.e. "stop").  Use :meth:`from_joints` for servo commands and :meth:`damping` for the damping
    command.
    """

    __slots__ = ("level_flag", "comm_version", "robot_id", "sn", "bandwidth", "mode", "floats",
                 "motor_reserve", "led", "wireless_remote", "reserve", "crc", "valid", "error")
    SIZE = _CMD_SIZE
    _FLOAT_NAMES = ("q", "dq", "tau", "kp", "kd")

    q = _row("floats", 0, "(20,) position targets, rad")
    dq = _row("floats", 1, "(20,) velocity targets, rad/s")
    tau = _row("floats", 2, "(20,) feed-forward torques, N m")
    kp = _row("floats", 3, "(20,) position gains")
    kd = _row("floats", 4, "(20,) velocity gains")

    def __init__(self):
        self.level_flag = LOW_LEVEL
        self.comm_version = 0
        self.robot_id = 0
        self.sn = 0
        self.bandwidth = 0
        self.mode = np.zeros(NUM_MOTORS, np.uint8)
        self.floats = np.zeros((5, NUM_MOTORS), _F8)
        self.motor_reserve = np.zeros((NUM_MOTORS, 3), np.uint32)
        self.led = np.zeros((4, 3), np.uint8)
        self.wireless_remote = bytes(40)
        self.reserve = 0
        self.crc = 0
        self.valid, self.error = True, None

    # -- constructors ---------------------------------------------------------------------------
    @classmethod
    def from_joints(cls, q, dq=0.0, tau=0.0, kp=0.0, kd=0.0, *, mode=MODE_SERVO) -> "LowCmd":
        """A command for motors 0..11 from 12-vectors (or scalars) in A1 joint order.

        Motors 0..11 get ``mode`` (default 0x0A servo) and the given targets / gains; motors
        12..19 stay zero (mode 0x00).  ``level_flag = LOW_LEVEL``.  Pure torque control:
        ``q=POS_STOP_F, dq=VEL_STOP_F, kp=0, kd=0``.  A vector of another length raises
        ``ValueError``.
        """
        cmd = cls()
        n = NUM_USED_MOTORS
        cmd.mode[:n] = mode
        f = cmd.floats
        f[0, :n], f[1, :n], f[2, :n], f[3, :n], f[4, :n] = q, dq, tau, kp, kd
        return cmd

    @classmethod
    def damping(cls, kd=DAMPING_KD, *, mode=MODE_SERVO) -> "LowCmd":
        """The damping command for motors 0..11: Kp = 0, Kd = ``kd``, dq target 0, tau 0,
        q = POS_STOP_F, in servo mode (what SDK users send for "damp"/"passive": the motor
        applies -kd * dq).  ``mode=MODE_DAMPING`` instead sends the motors' own mode 0x00
        (stop), which ignores the gains.
        """
        return cls.from_joints(POS_STOP_F, 0.0, 0.0, 0.0, kd, mode=mode)

    def joint_targets(self):
        """(q, dq, tau, kp, kd) of motors 0..11 (views)."""
        f = self.floats[:, :NUM_USED_MOTORS]
        return f[0], f[1], f[2], f[3], f[4]

    # -- codec ----------------------------------------------------------------------------------
    def encode(self) -> bytes:
        """730 packed bytes.  Raises :class:`PayloadError` on non-finite (or float32-overflowing)
        targets or gains and ``ValueError`` on wrongly shaped fields."""
        buf = bytearray(_CMD_SIZE)
        _HEADER_S.pack_into(buf, 0, self.level_flag, self.comm_version, self.robot_id, self.sn,
                            self.bandwidth)
        m = np.frombuffer(buf, _MC_FAST, NUM_MOTORS, _CMD_MOTOR0)
        f = m["f"].T
        f[:] = self.floats
        if not math.isfinite(np.add.reduce(f, None, _F8)):
            raise PayloadError(_nonfinite_message("LowCmd", self._FLOAT_NAMES, f), "non_finite")
        m["mode"] = self.mode
        if np.count_nonzero(self.motor_reserve):
            m["reserve"] = self.motor_reserve
        if np.count_nonzero(self.led):
            np.frombuffer(buf, np.uint8, 12, _CMD_LED)[:] = np.asarray(
                self.led, np.uint8).reshape(12)
        _CMD_TAIL_S.pack_into(buf, _CMD_TAIL, _remote(self.wireless_remote), self.reserve, self.crc)
        return bytes(buf)

    @classmethod
    def decode(cls, data) -> "LowCmd":
        """Strict decode of 730 bytes; raises :class:`PayloadError` on a wrong length or
        non-finite floats."""
        _check_bytes(data, _CMD_SIZE, "LowCmd")
        m = np.frombuffer(data, _MC_FAST, NUM_MOTORS, _CMD_MOTOR0)
        f = m["f"].T.astype(_F8, order="C")
        if not math.isfinite(np.add.reduce(f, None)):
            raise PayloadError(_nonfinite_message("LowCmd", cls._FLOAT_NAMES, f), "non_finite")
        obj = cls.__new__(cls)
        (obj.level_flag, obj.comm_version, obj.robot_id, obj.sn,
         obj.bandwidth) = _HEADER_S.unpack_from(data, 0)
        obj.floats = f
        obj.mode = m["mode"].copy()
        obj.motor_reserve = m["reserve"].astype(np.uint32)
        obj.led = np.frombuffer(data, np.uint8, 12, _CMD_LED).reshape(4, 3).copy()
        obj.wireless_remote, obj.reserve, obj.crc = _CMD_TAIL_S.unpack_from(data, _CMD_TAIL)
        obj.valid, obj.error = True, None
        return obj

    def copy(self) -> "LowCmd":
        obj = type(self).__new__(type(self))
        obj.level_flag, obj.comm_version = self.level_flag, self.comm_version
        obj.robot_id, obj.sn, obj.bandwidth = self.robot_id, self.sn, self.bandwidth
        obj.mode = self.mode.copy()
        obj.floats = self.floats.copy()
        obj.motor_reserve = self.motor_reserve.copy()
        obj.led = self.led.copy()
        obj.wireless_remote, obj.reserve, obj.crc = self.wireless_remote, self.reserve, self.crc
        obj.valid, obj.error = self.valid, self.error
        return obj

    __copy__ = copy

    def __deepcopy__(self, memo):
        return self.copy()

    def __repr__(self):
        n = NUM_USED_MOTORS
        return (f"{type(self).__name__}(valid={self.valid}, level_flag=0x{self.level_flag:02X}, "
                f"mode={self.mode[:n].tolist()}, q={np.round(self.q[:n], 4).tolist()}, "
                f"kp={self.kp[:n].tolist()}, kd={self.kd[:n].tolist()}"
                + (f", error={self.error!r}" if self.error else "") + ")")


# ----------------------------------------------------------------------------------------------
# LowState
# ----------------------------------------------------------------------------------------------
class LowState:
    """Low-level state, 891 bytes (robot -> controller, channel ``LCM_Low_State``).

    Attributes: ``level_flag, comm_version, robot_id, sn, bandwidth`` (ints); ``imu``
    (:class:`IMU`: ``quaternion`` w, x, y, z, ``gyroscope``, ``accelerometer``, ``rpy``,
    ``temperature``); per motor (20,): ``mode`` uint8, ``q, dq, ddq, tau_est, q_raw, dq_raw,
    ddq_raw`` float64 (writable views into the (7, 20) array ``floats``), ``temperature`` int8,
    ``motor_reserve`` (20, 2) uint32; ``foot_force``, ``foot_force_est`` (4,) int16; ``tick``
    (uint32, microseconds); ``wireless_remote`` (40 bytes); ``reserve``, ``crc``; ``valid`` /
    ``error``.
    """

    __slots__ = ("level_flag", "comm_version", "robot_id", "sn", "bandwidth", "imu", "mode",
                 "floats", "temperature", "motor_reserve", "foot_force", "foot_force_est", "tick",
                 "wireless_remote", "reserve", "crc", "valid", "error")
    SIZE = _ST_SIZE
    _FLOAT_NAMES = ("q", "dq", "ddq", "tau_est", "q_raw", "dq_raw", "ddq_raw")

    q = _row("floats", 0, "(20,) joint angles, rad")
    dq = _row("floats", 1, "(20,) joint velocities, rad/s")
    ddq = _row("floats", 2, "(20,) joint accelerations, rad/s^2")
    tau_est = _row("floats", 3, "(20,) estimated joint torques, N m")
    q_raw = _row("floats", 4, "(20,) raw angles")
    dq_raw = _row("floats", 5, "(20,) raw velocities")
    ddq_raw = _row("floats", 6, "(20,) raw accelerations")

    def __init__(self):
        self.level_flag = LOW_LEVEL
        self.comm_version = 0
        self.robot_id = 0
        self.sn = 0
        self.bandwidth = 0
        self.imu = IMU()
        self.mode = np.zeros(NUM_MOTORS, np.uint8)
        self.floats = np.zeros((7, NUM_MOTORS), _F8)
        self.temperature = np.zeros(NUM_MOTORS, np.int8)
        self.motor_reserve = np.zeros((NUM_MOTORS, 2), np.uint32)
        self.foot_force = np.zeros(4, np.int16)
        self.foot_force_est = np.zeros(4, np.int16)
        self.tick = 0
        self.wireless_remote = bytes(40)
        self.reserve = 0
        self.crc = 0
        self.valid, self.error = True, None

    @classmethod
    def from_joints(cls, q, dq=0.0, tau_est=0.0, *, quaternion=(1.0, 0.0, 0.0, 0.0),
                    gyroscope=(0.0, 0.0, 0.0), accelerometer=(0.0, 0.0, GRAVITY),
                    rpy=(0.0, 0.0, 0.0), foot_force=(0, 0, 0, 0), tick=0,
                    mode=MODE_SERVO) -> "LowState":
        """A state with motors 0..11 from 12-vectors in A1 joint order (for simulated robots and
        tests); motors 12..19 stay zero."""
        st = cls()
        n = NUM_USED_MOTORS
        st.mode[:n] = mode
        f = st.floats
        f[0, :n], f[1, :n], f[3, :n] = q, dq, tau_est
        st.imu = IMU(quaternion, gyroscope, accelerometer, rpy)
        st.foot_force[:] = foot_force
        st.tick = int(tick) & 0xFFFFFFFF
        return st

    def joint_state(self):
        """(q, dq, tau_est) of motors 0..11 (views)."""
        f = self.floats[:, :NUM_USED_MOTORS]
        return f[0], f[1], f[3]

    def encode(self) -> bytes:
        """891 packed bytes (raises :class:`PayloadError` on non-finite floats)."""
        buf = bytearray(_ST_SIZE)
        _HEADER_S.pack_into(buf, 0, self.level_flag, self.comm_version, self.robot_id, self.sn,
                            self.bandwidth)
        fi = np.frombuffer(buf, "<f4", 13, _ST_IMU)
        fi[:] = self.imu.floats
        m = np.frombuffer(buf, _MS_FAST, NUM_MOTORS, _ST_MOTOR0)
        f = m["f"].T
        f[:] = self.floats
        if not math.isfinite(np.add.reduce(f, None, _F8) + np.add.reduce(fi, None, _F8)):
            raise PayloadError(_nonfinite_message(
                "LowState", ("imu",) + self._FLOAT_NAMES, (fi,) + tuple(f)), "non_finite")
        _I8_S.pack_into(buf, _ST_IMU + 52, self.imu.temperature)
        m["mode"] = self.mode
        if np.count_nonzero(self.temperature):
            m["temperature"] = self.temperature
        if np.count_nonzero(self.motor_reserve):
            m["reserve"] = self.motor_reserve
        ff = np.frombuffer(buf, "<i2", 8, _ST_FOOT)
        ff[:4], ff[4:] = self.foot_force, self.foot_force_est
        _ST_TAIL_S.pack_into(buf, _ST_TAIL, self.tick, _remote(self.wireless_remote), self.reserve,
                             self.crc)
        return bytes(buf)

    @classmethod
    def decode(cls, data) -> "LowState":
        """Strict decode of 891 bytes; raises :class:`PayloadError` on a wrong length or
        non-finite floats (IMU or any of the 20 motor slots)."""
        _check_bytes(data, _ST_SIZE, "LowState")
        m = np.frombuffer(data, _MS_FAST, NUM_MOTORS, _ST_MOTOR0)
        f = m["f"].T.astype(_F8, order="C")
        fi = np.frombuffer(data, "<f4", 13, _ST_IMU).astype(_F8)
        if not math.isfinite(np.add.reduce(f, None) + np.add.reduce(fi)):
            raise PayloadError(_nonfinite_message(
                "LowState", ("imu",) + cls._FLOAT_NAMES, (fi,) + tuple(f)), "non_finite")
        obj = cls.__new__(cls)
        (obj.level_flag, obj.comm_version, obj.robot_id, obj.sn,
         obj.bandwidth) = _HEADER_S.unpack_from(data, 0)
        imu = IMU.__new__(IMU)
        imu.floats, imu.temperature = fi, _I8_S.unpack_from(data, _ST_IMU + 52)[0]
        imu.valid, imu.error = True, None
        obj.imu = imu
        obj.floats = f
        obj.mode = m["mode"].copy()
        obj.temperature = m["temperature"].copy()
        obj.motor_reserve = m["reserve"].astype(np.uint32)
        ff = np.frombuffer(data, "<i2", 8, _ST_FOOT).astype(np.int16)
        obj.foot_force, obj.foot_force_est = ff[:4], ff[4:]
        obj.tick, obj.wireless_remote, obj.reserve, obj.crc = _ST_TAIL_S.unpack_from(data, _ST_TAIL)
        obj.valid, obj.error = True, None
        return obj

    def copy(self) -> "LowState":
        obj = type(self).__new__(type(self))
        obj.level_flag, obj.comm_version = self.level_flag, self.comm_version
        obj.robot_id, obj.sn, obj.bandwidth = self.robot_id, self.sn, self.bandwidth
        obj.imu = self.imu.copy()
        obj.mode = self.mode.copy()
        obj.floats = self.floats.copy()
        obj.temperature = self.temperature.copy()
        obj.motor_reserve = self.motor_reserve.copy()
        obj.foot_force, obj.foot_force_est = self.foot_force.copy(), self.foot_force_est.copy()
        obj.tick, obj.wireless_remote = self.tick, self.wireless_remote
        obj.reserve, obj.crc = self.reserve, self.crc
        obj.valid, obj.error = self.valid, self.error
        return obj

    __copy__ = copy

    def __deepcopy__(self, memo):
        return self.copy()

    def __repr__(self):
        n = NUM_USED_MOTORS
        return (f"{type(self).__name__}(valid={self.valid}, tick={self.tick}, "
                f"q={np.round(self.q[:n], 4).tolist()}, quaternion={self.imu.quaternion.tolist()}, "
                f"foot_force={self.foot_force.tolist()}"
                + (f", error={self.error!r}" if self.error else "") + ")")


# ----------------------------------------------------------------------------------------------
# Guarded (never-raising) variants for subscribers
# ----------------------------------------------------------------------------------------------
_guarded_cache: dict = {}


def guarded(cls):
    """A subclass of ``cls`` whose ``decode`` never raises (see the module docstring).

    A default-constructed instance has ``valid = False`` and ``error = NO_MESSAGE``; ``decode``
    returns ``valid = True`` on success, or a default instance with ``valid = False`` and
    ``error`` set when the payload is rejected (counted under ``cls.__name__``).
    """
    if cls in _guarded_cache:
        return _guarded_cache[cls]
    kind = cls.__name__
    strict_decode = cls.__dict__["decode"].__func__

    def __init__(self, *args, **kwargs):
        cls.__init__(self, *args, **kwargs)
        self.valid, self.error = False, NO_MESSAGE

    @classmethod
    def decode(gcls, data):
        try:
            return strict_decode(gcls, data)
        except PayloadError as exc:
            reason, message = exc.reason, str(exc)
        except Exception as exc:  # noqa: BLE001 - a subscriber must never see an exception
            reason, message = "error", f"{kind}: {type(exc).__name__}: {exc}"
        _record_rejection(kind, reason, message)
        obj = gcls()
        obj.error = message
        return obj

    guarded_cls = type(f"Guarded{kind}", (cls,), {
        "__slots__": (),
        "__init__": __init__,
        "decode": decode,
        "__module__": __name__,
        "__qualname__": f"Guarded{kind}",
        "__doc__": f"{kind} whose ``decode`` never raises; check ``.valid`` (see ``guarded``).",
    })
    _guarded_cache[cls] = guarded_cls
    return guarded_cls


GuardedLowState = guarded(LowState)
GuardedLowCmd = guarded(LowCmd)
