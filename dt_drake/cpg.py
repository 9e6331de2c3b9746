"""The CPG's math in plain numpy: rhythm generator (paper eqs. 1-2) and pattern formation (eqs. 3-4).

Shared by the `OscillatorNetwork` and `PatternFormation` LeafSystems, the tests, and anything that
replays hardware logs.  All arrays are per leg, legs FR, FL, RR, RL.
"""

from __future__ import annotations

import numpy as np

from dt_drake import a1

TWO_PI = 2.0 * np.pi
AMPLITUDE_LAWS = ("second_order", "hopf")
AMPLITUDE_TARGETS = ("mu", "sqrt_mu")
INTEGRATORS = ("trapezoidal", "euler")

# cpg_state layout (16): r, r_dot, theta, theta_dot, four values each.
R, R_DOT, THETA, THETA_DOT = (slice(0, 4), slice(4, 8), slice(8, 12), slice(12, 16))


def phase_velocity(theta, r, omega, weights, biases):
    """Eq. 1: theta_dot_i = omega_i + sum_j r_j w_ij sin(theta_j - theta_i - phi_ij)."""
    diff = theta[None, :] - theta[:, None] - biases
    return omega + (weights * np.sin(diff)) @ r


def amplitude_rates(r, r_dot, target, alpha, law):
    """(dr/dt, d r_dot/dt) for the amplitude law.

    second_order (paper eq. 2): r_ddot = alpha (alpha / 4 (target - r) - r_dot), critically damped.
    hopf (course code): first order r_dot = alpha (target^2 - r^2) r, so r -> target (the course
    uses alpha = 50 with target sqrt(mu), i.e. r_dot = alpha (mu - r^2) r); the returned
    second entry is the change of r_dot that makes the stored r_dot equal that rate.
    """
    if law == "second_order":
        return r_dot, alpha * (alpha / 4.0 * (target - r) - r_dot)
    rate = alpha * (target * target - r * r) * r
    return rate, np.zeros_like(r)


def amplitude_target(mu, mode):
    """The amplitude r converges to: mu (paper) or sqrt(mu) (official code)."""
    return mu if mode == "mu" else np.sqrt(np.maximum(mu, 0.0))


def oscillator_step(state, mu, omega, weights, biases, *, alpha, dt, law="second_order",
                    target_mode="mu", integrator="trapezoidal"):
    """One step of the four oscillators; returns the new 16-vector cpg_state.

    `trapezoidal` is Heun's method (the official code's trapezoidal rule with a predictor);
    `euler` is forward Euler.  For the hopf law r_dot is first order: it is re-evaluated, not
    integrated.  theta_dot is stored as the rate of the last step so it is part of the state (the
    output then has no direct feedthrough from the drive).  Phases are wrapped to [0, 2 pi).
    """
    r, r_dot, theta = state[R], state[R_DOT], state[THETA]
    target = amplitude_target(mu, target_mode)
    dr1, drdot1 = amplitude_rates(r, r_dot, target, alpha, law)
    dth1 = phase_velocity(theta, r, omega, weights, biases)
    if integrator == "euler":
        dr, drdot, dth = dr1, drdot1, dth1
    else:
        r_p, rdot_p, th_p = r + dt * dr1, r_dot + dt * drdot1, theta + dt * dth1
        dr2, drdot2 = amplitude_rates(r_p, rdot_p, target, alpha, law)
        dth2 = phase_velocity(th_p, r_p, omega, weights, biases)
        dr, drdot, dth = 0.5 * (dr1 + dr2), 0.5 * (drdot1 + drdot2), 0.5 * (dth1 + dth2)
    new = np.empty(16)
    new[R] = r + dt * dr
    new[R_DOT] = dr if law == "hopf" else r_dot + dt * drdot
    new[THETA] = np.mod(theta + dt * dth, TWO_PI)
    new[THETA_DOT] = dth
    return new


def initial_state(phases, amplitude_max=0.1, rng=None):
    """theta = the gait's phases, r ~ U(0, amplitude_max) (official code), rates zero."""
    rng = np.random.default_rng(0) if rng is None else rng
    state = np.zeros(16)
    state[R] = rng.uniform(0.0, amplitude_max, 4)
    state[THETA] = np.mod(phases, TWO_PI)
    return state


def foot_targets(cpg_state, x_offset, *, step_length, height, clearance, penetration):
    """Eqs. 3-4: desired foot positions (4, 3) in each leg's hip frame.

    x = x_off - L_step r cos(theta), with L_step(r) = step_length * r;
    z = -h + L_clrnc sin(theta) in swing (sin > 0), -h + L_pntr sin(theta) in stance;
    y = side * l1 (the foot stays under the thigh).
    """
    r, theta = cpg_state[R], cpg_state[THETA]
    s = np.sin(theta)
    feet = np.empty((4, 3))
    feet[:, 0] = x_offset - step_length * r * np.cos(theta)
    feet[:, 1] = a1.LEG_SIDE * a1.L_HIP
    feet[:, 2] = -height + np.where(s > 0.0, clearance, penetration) * s
    return feet


def in_swing(cpg_state):
    """Swing when sin(theta) > 0, stance otherwise."""
    return np.sin(cpg_state[THETA]) > 0.0
