"""Integrity and plausibility of the Unitree payloads on this project's link: a CRC-32 seal in
the structs' own `crc` field, and the ranges an A1's LowState can hold.

The codecs of `dt_drake.lcm.unitree` refuse wrong lengths and non-finite floats; a flipped bit
inside a float, or a finite but impossible value (a joint at 7 rad), passes them.  Here:

- `seal(payload)` writes the CRC-32 (zlib's) of every byte before the `crc` field (the last four
  bytes of both LowCmd and LowState) into that field.  The bridge seals every LowCmd
  (`SealedLowCmd`): lcm_server overwrites the field with the CRC of its own UDP leg, so a real
  robot is unaffected.  The simulated robot seals every LowState (`SealedLowState`) and refuses
  a LowCmd whose seal does not match (a zero `crc` counts as unsealed and passes: other senders
  do not seal).  A real A1's LowState carries Unitree's own CRC, which is not this one, so the
  bridge checks LowState seals only when asked (`hardware.check_state_crc`, for the simulated
  robot): `checked_low_state(seal=True)`.
- `range_error(state)`: the first field of a decoded LowState outside what an A1 reports (joints
  beyond their limits by more than `JOINT_MARGIN`, speeds, a non-unit quaternion), or None.  The
  bridge refuses such a state like a corrupt one (`checked_low_state`).

Refusals raise `PayloadError` with reason "crc" or "out_of_range", so `guarded` types count them
beside "length" and "non_finite", and `ChannelMonitor` can count every payload.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from dt_drake.core import a1
from dt_drake.lcm.unitree import NUM_USED_MOTORS, LowCmd, LowState, PayloadError

_CRC = struct.Struct("<I")
# What an A1's LowState can hold: encoders a little past the joint limits, motor speeds and
# torques well past their ratings (impacts), the gyroscope's +-2000 deg/s with room.  The
# accelerometer is not bounded: impacts (and the simulated robot's finite differences) spike it.
JOINT_MARGIN = 0.2  # rad beyond a1.Q_MIN / Q_MAX
MAX_JOINT_SPEED = 5 * a1.VELOCITY_LIMIT  # rad/s
MAX_JOINT_TORQUE = 3 * a1.EFFORT_LIMIT  # N m (tauEst)
MAX_GYRO = 40.0  # rad/s
QUATERNION_NORM_TOLERANCE = 0.05


def crc_of(payload) -> int:
    """The seal of `payload`: the CRC-32 of every byte but the last four."""
    return zlib.crc32(memoryview(payload)[:-_CRC.size])


def seal(payload: bytes) -> bytes:
    """`payload` with its `crc` field (the last four bytes) set to `crc_of(payload)`."""
    return bytes(payload[:-_CRC.size]) + _CRC.pack(crc_of(payload))


def check_seal(data, kind: str, required: bool) -> None:
    """PayloadError(reason "crc") if the seal of `data` does not match; a zero field is unsealed,
    refused only when `required`."""
    (stored,) = _CRC.unpack_from(data, len(data) - _CRC.size)
    if stored == 0 and not required:
        return
    if stored != crc_of(data):
        raise PayloadError(f"{kind}: crc {stored:#010x} does not match the payload's "
                           f"{crc_of(data):#010x}" if stored else f"{kind}: not sealed", "crc")


def range_error(state: LowState) -> str | None:
    """The first impossible field of a decoded LowState (motors 0..11 and the IMU), or None."""
    n = NUM_USED_MOTORS
    q, dq, tau = state.floats[0, :n], state.floats[1, :n], state.floats[3, :n]
    out = np.flatnonzero((q < a1.Q_MIN - JOINT_MARGIN) | (q > a1.Q_MAX + JOINT_MARGIN))
    if out.size:
        return f"q[{out[0]}] = {q[out[0]]:.4g} rad outside the joint's range"
    for name, v, bound in (("dq", dq, MAX_JOINT_SPEED), ("tauEst", tau, MAX_JOINT_TORQUE),
                           ("gyroscope", state.imu.gyroscope, MAX_GYRO)):
        out = np.flatnonzero(np.abs(v) > bound)
        if out.size:
            return f"{name}[{out[0]}] = {v[out[0]]:.4g} beyond +-{bound:g}"
    norm = float(np.linalg.norm(state.imu.quaternion))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        return f"quaternion norm {norm:.4g}, not 1"
    return None


class SealedLowCmd(LowCmd):
    """A LowCmd whose `encode` seals the payload and whose `decode` refuses a broken seal."""

    __slots__ = ()

    def encode(self) -> bytes:
        return seal(super().encode())

    @classmethod
    def decode(cls, data):
        if isinstance(data, (bytes, bytearray, memoryview)) and len(data) == LowCmd.SIZE:
            check_seal(data, "LowCmd", required=False)
        return LowCmd.decode.__func__(cls, data)


class SealedLowState(LowState):
    """A LowState whose `encode` seals the payload (the simulated robot's)."""

    __slots__ = ()

    def encode(self) -> bytes:
        return seal(super().encode())


_checked: dict = {}


def checked_low_state(seal: bool):
    """The LowState class the bridge receives: its `decode` refuses impossible fields
    (`range_error`) and, with `seal`, a payload without this module's seal."""
    if seal in _checked:
        return _checked[seal]

    @classmethod
    def decode(cls, data):
        if seal and isinstance(data, (bytes, bytearray, memoryview)) and \
                len(data) == LowState.SIZE:
            check_seal(data, "LowState", required=True)
        state = LowState.decode.__func__(cls, data)
        error = range_error(state)
        if error:
            raise PayloadError(f"LowState: {error}", "out_of_range")
        return state

    name = "SealedCheckedLowState" if seal else "CheckedLowState"
    _checked[seal] = type(name, (LowState,), {"__slots__": (), "decode": decode,
                                              "__module__": __name__, "__qualname__": name})
    return _checked[seal]
