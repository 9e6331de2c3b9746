"""LIPM / DCM math against the closed form of Supplementary S.3."""

import numpy as np

from dt_drake.core import lipm


def test_dcm_of_a_lipm_trajectory_matches_closed_form():
    dz, p = 0.30, np.array([0.05, -0.02])
    omega0 = np.sqrt(9.81 / dz)
    c0, v0 = np.array([0.0, 0.01]), np.array([0.3, -0.1])
    t = np.linspace(0.0, 0.4, 41)[:, None]
    # Exact LIPM solution with a constant CoP p: c_ddot = omega0^2 (c - p).
    c = p + (c0 - p) * np.cosh(omega0 * t) + v0 / omega0 * np.sinh(omega0 * t)
    c_dot = (c0 - p) * omega0 * np.sinh(omega0 * t) + v0 * np.cosh(omega0 * t)
    xi = lipm.divergent_component(c, c_dot, lipm.natural_frequency(dz))
    xi0 = c0 + v0 / omega0
    np.testing.assert_allclose(xi, (xi0 - p) * np.exp(omega0 * t) + p, rtol=1e-12, atol=1e-12)


def test_cop_is_the_force_weighted_mean_of_loaded_feet():
    feet = np.array([[0.2, -0.1, 0.0], [0.2, 0.1, 0.01], [-0.2, -0.1, 0.0], [-0.2, 0.1, -0.01]])
    cop = lipm.center_of_pressure(feet, np.array([30.0, 10.0, 0.5, 60.0]))  # RR below 1 N
    np.testing.assert_allclose(cop, (30 * feet[0] + 10 * feet[1] + 60 * feet[3]) / 100.0)
    assert lipm.center_of_pressure(feet, np.zeros(4)) is None


def test_dcm_state_offsets():
    com, vel = np.array([0.05, 0.0, 0.3]), np.array([0.5, 0.1, 0.0])
    xi, cop, offset = lipm.dcm_state(com, vel, np.array([0.0, 0.02, -0.02]))
    omega0 = np.sqrt(9.81 / 0.32)
    np.testing.assert_allclose(cop, [0.0, 0.02])
    np.testing.assert_allclose(xi, com[:2] + vel[:2] / omega0)
    np.testing.assert_allclose(offset, com[:2] + vel[:2] / omega0 - [0.0, 0.02])
    # Airborne: CoP falls back to the CoM's ground projection, dz from the terrain under the CoM.
    xi, cop, offset = lipm.dcm_state(com, vel, None, ground_height_at_com=-0.1)
    np.testing.assert_allclose(cop, com[:2])
    np.testing.assert_allclose(offset, vel[:2] / np.sqrt(9.81 / 0.4))
