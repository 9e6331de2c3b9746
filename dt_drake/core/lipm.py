"""Linear inverted pendulum / DCM math (paper Supplementary S.3), plain numpy.

    omega0 = sqrt(g / dz),   xi = c + c_dot / omega0,   b_xi = xi - r_CoP  (the DCM offset)
"""

from __future__ import annotations

import math

import numpy as np

from dt_drake.core.a1 import CONTACT_THRESHOLD, GRAVITY
from dt_drake.core.robot_state import as_floats

MIN_HEIGHT = 0.05  # below this the pendulum model is meaningless; dz is clamped to it


def natural_frequency(dz, g: float = GRAVITY):
    """omega0 = sqrt(g / dz) with dz the CoM height above the support (clamped to >= 5 cm);
    a float for a float dz, else an array."""
    if isinstance(dz, float):
        return math.sqrt(g / max(dz, MIN_HEIGHT))
    return np.sqrt(g / np.maximum(dz, MIN_HEIGHT))


def divergent_component(com_xy, com_vel_xy, omega0):
    """DCM (capture point) xi = c + c_dot / omega0 (S.3 eq. 2)."""
    return np.asarray(com_xy) + np.asarray(com_vel_xy) / omega0


def center_of_pressure(points, normal_forces, threshold: float = CONTACT_THRESHOLD):
    """Force-weighted mean of the contact points (N, 2 or 3) whose force exceeds `threshold`;
    None when nothing is loaded (airborne).  From contact results in simulation, from foot
    kinematics and foot-force sensors on hardware logs."""
    forces = np.where(np.asarray(normal_forces) > threshold, normal_forces, 0.0)
    total = forces.sum()
    if total <= 0.0:
        return None
    return forces @ np.asarray(points) / total


def dcm_state(com, com_vel, cop_point=None, ground_height_at_com: float = 0.0,
              g: float = GRAVITY) -> tuple[list, list, list]:
    """(dcm, cop, dcm_offset), horizontal [x, y] lists, from the CoM and the centre of pressure
    (x, y, z).

    dz is the CoM height above the CoP.  Airborne (cop_point None): the CoP is the CoM's ground
    projection and dz is measured from the terrain under the CoM, so the offset is then
    c_dot / omega0 (how far the DCM runs ahead of the body).  One sample, on Python floats (the
    estimator calls it at the policy rate).
    """
    cx, cy, cz = as_floats(com)[:3]
    vx, vy = as_floats(com_vel)[:2]
    if cop_point is None:
        px, py, support = cx, cy, float(ground_height_at_com)
    else:
        px, py, support = as_floats(cop_point)[:3]
    omega0 = natural_frequency(cz - support, g)
    xi_x, xi_y = cx + vx / omega0, cy + vy / omega0
    return [xi_x, xi_y], [px, py], [xi_x - px, xi_y - py]
