"""The gait library: one phase vector per gait, and the coupling it implies (Supplementary S.4).

A gait is a per-leg phase vector p (legs FR, FL, RR, RL): once locked, leg i leads FR by p_i, i.e.
theta_i - theta_FR = p_i.  The oscillator coupling (paper eq. 1) uses phase biases
phi_ij = p_j - p_i, so that sin(theta_j - theta_i - phi_ij) = 0 at the lock.  This is the S.4 matrix
structure (antisymmetric, built from three numbers A, B, C) with A, B, C the phase lags of the other
legs behind the first: lag = -p (mod 2 pi).

`none` is the gap-crossing setting (paper, Methods "Action Space / Gap Crossing"): w_ij = 0 and
inter-limb coordination is left to the supraspinal drive.
"""

from __future__ import annotations

import numpy as np

PI = np.pi

# Phase of each leg relative to FR, legs FR, FL, RR, RL.
GAIT_PHASES: dict[str, tuple[float, float, float, float]] = {
    "walk": (0.0, PI, PI / 2, 3 * PI / 2),  # lateral-sequence walk: RL, FL, RR, FR footfalls
    "trot": (0.0, PI, PI, 0.0),  # diagonal pairs in phase
    "pace": (0.0, PI, 0.0, PI),  # lateral pairs in phase
    "bound": (0.0, 0.0, PI, PI),  # front pair, then rear pair
    "pronk": (0.0, 0.0, 0.0, 0.0),  # all four together
}
COUPLED_GAITS = tuple(GAIT_PHASES)
GAITS = COUPLED_GAITS + ("none",)


def check_gait(name: str) -> str:
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; expected one of {', '.join(GAITS)}")
    return name


def gait_phases(name: str) -> np.ndarray:
    """Phase vector p of a gait (`none` has no pattern: zeros, used only as initial phases)."""
    check_gait(name)
    return np.array(GAIT_PHASES.get(name, (0.0, 0.0, 0.0, 0.0)))


def phase_biases(name: str) -> np.ndarray:
    """phi_ij = p_j - p_i (4 x 4)."""
    p = gait_phases(name)
    return p[None, :] - p[:, None]


def coupling_weights(name: str, strength: float = 1.0) -> np.ndarray:
    """w_ij: `strength` between every pair of distinct legs, 0 for `none` (paper: w_ij = 1)."""
    check_gait(name)
    if name == "none":
        return np.zeros((4, 4))
    return strength * (np.ones((4, 4)) - np.eye(4))
