"""Unitree A1: the single source of truth for its physical constants, the gravity it walks in,
and the study's thresholds on it (fall height, foot contact, peak force).

Everything else (the URDF generator, the leg kinematics, the PD, the LCM bridge, the safety layer,
the metrics, the env) asks this module.  Numbers are the public A1 description used by the paper's
PyBullet experiments (light 4.713 kg trunk, total about 12.45 kg).

Conventions: legs in FR, FL, RR, RL order (as the Unitree SDK); joints per leg hip (abduction,
axis x), thigh (axis y), calf (axis y); joint index = 3 * leg + k.  Base frame x forward, y left,
z up.  Positive thigh angle swings the foot backward; the knee angle is negative.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

LEG_NAMES = ("FR", "FL", "RR", "RL")
JOINT_KINDS = ("hip", "thigh", "calf")
JOINT_NAMES = tuple(f"{leg}_{kind}_joint" for leg in LEG_NAMES for kind in JOINT_KINDS)
FOOT_NAMES = tuple(f"{leg}_foot" for leg in LEG_NAMES)
BASE_LINK = "trunk"
NUM_LEGS = 4
NUM_JOINTS = 12

# +1 for left legs, -1 for right legs; +1 front, -1 rear.
LEG_SIDE = np.array([-1.0, 1.0, -1.0, 1.0])
LEG_FRONT = np.array([1.0, 1.0, -1.0, -1.0])

# Hip (abduction) joint origins in the trunk frame, metres.
HIP_OFFSET_X = 0.183
HIP_OFFSET_Y = 0.047
HIP_ORIGINS = np.stack([LEG_FRONT * HIP_OFFSET_X, LEG_SIDE * HIP_OFFSET_Y, np.zeros(4)], axis=1)

# Link lengths: l1 hip -> thigh lateral offset, l2 thigh, l3 calf.
L_HIP = 0.0838
L_THIGH = 0.2
L_CALF = 0.2
FOOT_RADIUS = 0.02

# Joint limits per joint kind (hip, thigh, calf), radians; tiled to 12 below.
_Q_MIN = np.array([-0.802851, -1.0471976, -2.6965337])
_Q_MAX = np.array([0.802851, 4.1887902, -0.9162979])
Q_MIN = np.tile(_Q_MIN, NUM_LEGS)
Q_MAX = np.tile(_Q_MAX, NUM_LEGS)
EFFORT_LIMIT = 33.5  # N m, every joint
VELOCITY_LIMIT = 21.0  # rad/s, every joint

# Default standing pose (hip, thigh, calf) per leg.
STANDING_Q = np.tile([0.0, 0.785, -1.57], NUM_LEGS)
STANDING_BASE_HEIGHT = 0.30
# A crouch: every leg folded with its foot under its hip (within 1 cm), the base about 0.11 m
# above the feet.  The soft start folds the legs to it before it stands, so that it stands up
# from the same posture wherever a damping left the legs.
CROUCH_Q = np.tile([0.0, 1.2, -2.6], NUM_LEGS)

# Joint PD used by the paper (Supplementary S.1): Kp = 100 N m/rad, Kd = 2 N m s/rad at 1 kHz.
KP_DEFAULT = 100.0
KD_DEFAULT = 2.0

# Gravitational acceleration, m/s^2: Drake's MultibodyPlant default (tests/core/test_a1_model.py
# checks the plant's), used wherever the code needs g (LIPM, CoT, IMU specific force).
GRAVITY = 9.81

# Base below this height counts as fallen (paper, Methods "Training ... Gap Crossing").
FALL_HEIGHT = 0.15
# A foot (or the trunk) is in contact when its normal force exceeds this, N (official code: > 1 N).
CONTACT_THRESHOLD = 1.0
# F_c,max of the peak-force reward term and metric, N (Supplementary S.2: 180 N).
PEAK_FORCE_THRESHOLD = 180.0

# Inertial data: mass kg, COM m, inertia (ixx, ixy, ixz, iyy, iyz, izz) kg m^2.
TRUNK_MASS = 4.713
TRUNK_COM = (0.012731, 0.002186, 0.000515)
TRUNK_INERTIA = (0.01683993, 8.3902e-5, 5.97679e-4, 0.056579028, 2.5134e-5, 0.064713601)
TRUNK_BOX = (0.267, 0.194, 0.114)

HIP_MASS = 0.696
HIP_COM_FR = (-0.003311, -0.000635, 3.1e-5)
HIP_INERTIA_FR = (4.69246e-4, 9.409e-6, -3.42e-7, 8.0749e-4, 4.66e-7, 5.52929e-4)
HIP_CYLINDER = (0.046, 0.04)  # radius, length; axis y

THIGH_MASS = 1.013
THIGH_COM_RIGHT = (-0.003237, 0.022327, -0.027326)
THIGH_INERTIA_RIGHT = (5.529065e-3, -4.825e-6, 3.43869e-4, 5.139339e-3, -2.2448e-5, 1.367788e-3)
THIGH_BOX = (0.2, 0.0245, 0.034)

CALF_MASS = 0.166
CALF_COM = (0.006435, 0.0, -0.107388)
CALF_INERTIA = (2.997972e-3, 0.0, -1.41163e-4, 3.014022e-3, 0.0, 3.2426e-5)
CALF_BOX = (0.2, 0.016, 0.016)

FOOT_MASS = 0.06
FOOT_INERTIA = (9.6e-6, 0.0, 0.0, 9.6e-6, 0.0, 9.6e-6)

# Coulomb friction (static = dynamic) of every robot collision geometry.  Drake combines two
# surfaces as 2ab/(a+b), so against ground of the same 0.8 the contact gets 0.8.
CONTACT_FRICTION = 0.8

TOTAL_MASS = TRUNK_MASS + NUM_LEGS * (HIP_MASS + THIGH_MASS + CALF_MASS + FOOT_MASS)


def hip_com_and_inertia(leg: int):
    """Hip link COM and inertia for `leg`, mirrored from the FR values.

    A left hip flips COM y, ixy and iyz; a rear hip flips COM x, ixy and ixz.
    """
    cx, cy, cz = HIP_COM_FR
    ixx, ixy, ixz, iyy, iyz, izz = HIP_INERTIA_FR
    if LEG_SIDE[leg] > 0:
        cy, ixy, iyz = -cy, -ixy, -iyz
    if LEG_FRONT[leg] < 0:
        cx, ixy, ixz = -cx, -ixy, -ixz
    return (cx, cy, cz), (ixx, ixy, ixz, iyy, iyz, izz)


def thigh_com_and_inertia(leg: int):
    """Thigh link COM and inertia: left thighs mirror y (COM y, ixy, iyz)."""
    (cx, cy, cz), (ixx, ixy, ixz, iyy, iyz, izz) = THIGH_COM_RIGHT, THIGH_INERTIA_RIGHT
    if LEG_SIDE[leg] > 0:
        cy, ixy, iyz = -cy, -ixy, -iyz
    return (cx, cy, cz), (ixx, ixy, ixz, iyy, iyz, izz)


def model_path() -> Path:
    """Path of the shipped A1 URDF, both from a source checkout and from an installed wheel."""
    path = Path(str(resources.files("dt_drake.models").joinpath("a1", "a1.urdf")))
    if not path.is_file():
        raise FileNotFoundError(f"A1 model file not found at {path}; reinstall dt_drake")
    return path


def trunk_spatial_inertia(default, added_mass: float, com_offset):
    """The trunk's SpatialInertia (body frame) with `added_mass` kg more and its CoM moved by
    `com_offset` (m, trunk frame), the rotational inertia scaled with the mass (domain
    randomisation of the base; the env's plant and the DcmEstimator's model both take it)."""
    import numpy as np
    from pydrake.multibody.tree import SpatialInertia

    m0, c0 = default.get_mass(), np.asarray(default.get_com())
    central = default.CalcRotationalInertia().ShiftToCenterOfMass(m0, c0)
    m = m0 + float(added_mass)
    if m <= 0:
        raise ValueError(f"trunk mass {m} kg is not positive")
    return SpatialInertia.MakeFromCentralInertia(m, c0 + np.asarray(com_offset, dtype=float),
                                                 central * (m / m0))
