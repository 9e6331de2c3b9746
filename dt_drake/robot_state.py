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


def quat_to_rotation(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix (base -> world) of a unit quaternion (w, x, y, z); normalises first."""
    return np.array(rotation_rows(quat_wxyz))


def rotation_rows(quat_wxyz) -> tuple:
    """`quat_to_rotation` as three row tuples of Python floats (for per-step float math)."""
    w, x, y, z = as_floats(quat_wxyz)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def roll_pitch_yaw(quat_wxyz: np.ndarray) -> np.ndarray:
    """Extrinsic-XYZ roll, pitch, yaw of the base (same convention as Drake's RollPitchYaw)."""
    R = quat_to_rotation(quat_wxyz)
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    roll = np.arctan2(R[2, 1], R[2, 2])
    yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def yaw(quat_wxyz: np.ndarray) -> float:
    """The yaw of `roll_pitch_yaw`, on floats (the height scan needs only this, every policy step)."""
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
