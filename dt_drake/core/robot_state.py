"""Layout of the Diagram's `robot_state` port (37 values), independent of Drake's joint ordering.

The diagram permutes the plant's state into this fixed order (a C++ MatrixGain, so it is free):

    q: base quaternion (w, x, y, z)      [0:4]
       base position in world (x, y, z)  [4:7]
       joint positions, A1 order         [7:19]   (FR, FL, RR, RL x hip, thigh, calf)
    v: base angular velocity, world      [19:22]
       base linear velocity, world       [22:25]
       joint velocities, A1 order        [25:37]
"""

from __future__ import annotations

import math

import numpy as np

SIZE = 37
NQ = 19
QUAT = slice(0, 4)
POS = slice(4, 7)
JOINT_Q = slice(7, 19)
ANG_VEL = slice(19, 22)
LIN_VEL = slice(22, 25)
JOINT_V = slice(25, 37)


def as_floats(values) -> list:
    """A flat array or sequence as a list of Python floats (for the one-pose float math)."""
    if isinstance(values, np.ndarray):
        return values.ravel().tolist()
    return [float(v) for v in values]


def rotation(w: float, x: float, y: float, z: float) -> tuple:
    """Row-major 3x3 rotation (base -> world) of a quaternion (w, x, y, z), normalised first, as a
    9-tuple of Python floats (identity for a zero quaternion).  The one implementation of the
    quaternion's rotation: scalar math, a few microseconds, where numpy takes tens on 3-vectors
    (the estimator and the safety layer call it every command tick)."""
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n > 0:
        w, x, y, z = w / n, x / n, y / n, z / n
    else:
        w, x, y, z = 1.0, 0.0, 0.0, 0.0
    return (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))


def rotation_rows(quat_wxyz) -> tuple:
    """`rotation` of a quaternion array or sequence as three row tuples of Python floats."""
    r = rotation(*as_floats(quat_wxyz))
    return r[0:3], r[3:6], r[6:9]


def quat_to_rotation(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix (base -> world) of a quaternion (w, x, y, z); normalises first."""
    return np.array(rotation_rows(quat_wxyz))


def rotations(quats_wxyz: np.ndarray) -> np.ndarray:
    """`quat_to_rotation` of N quaternions (N, 4) at once: (N, 3, 3) (the batched engine's
    observations; the same normalisation and identity for a zero quaternion)."""
    q = np.asarray(quats_wxyz, dtype=float)
    n = np.sqrt((q * q).sum(axis=-1, keepdims=True))
    q = np.where(n > 0, q / np.where(n > 0, n, 1.0), [1.0, 0.0, 0.0, 0.0])
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
                    axis=-1).reshape(q.shape[:-1] + (3, 3))


def rpy_from_rotations(R: np.ndarray) -> np.ndarray:
    """`rpy_from_rotation` of (N, 3, 3) rotations: (N, 3)."""
    return np.stack([np.arctan2(R[..., 2, 1], R[..., 2, 2]),
                     np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0)),
                     np.arctan2(R[..., 1, 0], R[..., 0, 0])], axis=-1)


def _rpy(r00: float, r10: float, r20: float, r21: float, r22: float) -> tuple:
    return (math.atan2(r21, r22), math.asin(min(1.0, max(-1.0, -r20))), math.atan2(r10, r00))


def rpy_from_rotation(R) -> np.ndarray:
    """Extrinsic-XYZ roll, pitch, yaw (Drake's RollPitchYaw convention) of a rotation matrix
    (3x3 array or rows): the one roll-pitch-yaw of the project."""
    return np.array(_rpy(R[0][0], R[1][0], R[2][0], R[2][1], R[2][2]))


def roll_pitch_yaw(quat_wxyz: np.ndarray) -> np.ndarray:
    """`rpy_from_rotation` of a quaternion (w, x, y, z)."""
    r = rotation(*as_floats(quat_wxyz))
    return np.array(_rpy(r[0], r[3], r[6], r[7], r[8]))


def roll_pitch(w: float, x: float, y: float, z: float) -> tuple[float, float]:
    """Roll and pitch of `roll_pitch_yaw` on Python floats (the safety layer's per-tick test)."""
    r = rotation(w, x, y, z)
    return _rpy(r[0], r[3], r[6], r[7], r[8])[:2]


def yaw(quat_wxyz) -> float:
    """The yaw of `roll_pitch_yaw`, on floats (the height scan needs only this, every policy step;
    the estimator its start-up heading)."""
    w, x, y, z = as_floats(quat_wxyz)
    # atan2(R[1, 0], R[0, 0]) with both entries scaled by the squared norm, so no normalisation.
    return math.atan2(2 * (x * y + w * z), w * w + x * x - y * y - z * z)


def standing_state(base_height: float, joint_q: np.ndarray) -> np.ndarray:
    """A robot_state at rest: identity orientation, base at (0, 0, base_height)."""
    x = np.zeros(SIZE)
    x[QUAT] = (1.0, 0.0, 0.0, 0.0)
    x[POS] = (0.0, 0.0, base_height)
    x[JOINT_Q] = joint_q
    return x
