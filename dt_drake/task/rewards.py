"""Reward terms of Supplementary S.2 (r1 flat terrain, r2 gap crossing) as small named functions.

reward = sum_k weight_k * term_k(signals), over the terms with a non-zero weight
(`EnvConfig.reward.weights`).  Every term is evaluated once per 100 Hz control step from the
signals sampled at its end (and the step's base displacement):

    forward_progress    min(dx, d_max) - reward.overspeed_slope * max(0, dx - d_max): base x
                        displacement over the control step, clipped at d_max = v_max *
                        dt_control (v_max = reward.v_max, or v_des when 0); the slope is 0 by
                        default (the paper's clip), 0.13 in the official Isaac code
    velocity_tracking   exp(-|v_des - v|^2 / 0.25), v = dx / dt_control (mean forward velocity of
                        the control step, world x)
    power               reward.power_mode: "power" |tau . q_dot| (default), "abs_power"
                        sum_j |tau_j q_dot_j|, "paper_formula" |tau . (q_dot^t - q_dot^(t-1))|
                        (tau = applied joint torques, q_dot joint velocities at control steps)
    peak_contact_force  sum_i max(0, F_i - F_c,max), F_i the feet's normal forces, F_c,max = 180 N
    base_orientation    ||o_base - o_zero||: Euclidean norm of (roll, pitch), o_zero = 0
    action_rate         ||a_t - a_(t-1)||^2 on the policy's action scale (not in the paper; off by
                        default: a smoothness penalty as in legged_gym, for ablations)

The official Isaac code's terms (training/configs/gap_crossing_official.yaml), with g = (g_x, g_y,
g_z) gravity's unit vector in the base frame, = (sin p, -sin r cos p, -cos r cos p) of the base
roll r and pitch p (so no yaw enters either):

    gravity_xy              g_x^2 + g_y^2 = 1 - (cos r cos p)^2 (its `orientation`)
    gravity_z               (g_z + 1)^2 = (1 - cos r cos p)^2 (its `orientation_yaw`: a second
                            tilt term despite its name)
    base_velocity_tracking  exp(-|(v_des, 0) - v_xy|^2 / reward.velocity_tracking_scale), v the
                            base velocity in the base frame at the end of the step (its
                            `tracking_lin_vel`; velocity_tracking uses the step's mean world x
                            velocity instead)

Weights carry the sign (penalties are negative in Table S.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np


@dataclass
class RewardSignals:
    """What the terms need from one control step."""

    dx: float  # base x displacement over the control step, m
    dt: float  # control step, s
    v_des: float  # m/s
    d_max: float  # forward-progress clip, m
    joint_torque: np.ndarray  # (12,) applied torques, N m
    joint_vel: np.ndarray  # (12,) at the end of the step, rad/s
    prev_joint_vel: np.ndarray  # (12,) at the end of the previous step
    contact_forces: np.ndarray  # (4,) feet normal forces, N
    roll_pitch: np.ndarray  # (2,) base roll and pitch, rad
    base_velocity: np.ndarray  # (3,) base linear velocity in the base frame, m/s
    action: np.ndarray  # this step's action, clipped to the action space ([-1, 1] unscaled)
    prev_action: np.ndarray  # the previous step's (zeros at the first step)


# Every term also takes a batch (the batched engine: each field with a leading robot axis,
# scalars as (N,) arrays) and then returns (N,) values: the reductions run over the last axis.

def forward_progress(s: RewardSignals, cfg) -> float:
    return np.minimum(s.dx, s.d_max) - cfg.overspeed_slope * np.maximum(0.0, s.dx - s.d_max)


def velocity_tracking(s: RewardSignals, cfg) -> float:
    v = s.dx / s.dt
    return np.exp(-((s.v_des - v) ** 2) / cfg.velocity_tracking_scale)


def power(s: RewardSignals, cfg) -> float:
    tau = s.joint_torque
    mode = cfg.power_mode
    if mode == "power":
        return np.abs((tau * s.joint_vel).sum(axis=-1))
    if mode == "abs_power":
        return np.abs(tau * s.joint_vel).sum(axis=-1)
    return np.abs((tau * (s.joint_vel - s.prev_joint_vel)).sum(axis=-1))


def peak_contact_force(s: RewardSignals, cfg) -> float:
    return np.maximum(0.0, s.contact_forces - cfg.contact_force_threshold).sum(axis=-1)


def base_orientation(s: RewardSignals, cfg) -> float:
    return np.hypot(s.roll_pitch[..., 0], s.roll_pitch[..., 1])


def action_rate(s: RewardSignals, cfg) -> float:
    d = s.action - s.prev_action
    return (d * d).sum(axis=-1)


def _level(s: RewardSignals):
    """cos r cos p = -g_z: 1 when the base is level."""
    return np.cos(s.roll_pitch[..., 0]) * np.cos(s.roll_pitch[..., 1])


def gravity_xy(s: RewardSignals, cfg) -> float:
    return 1.0 - _level(s) ** 2


def gravity_z(s: RewardSignals, cfg) -> float:
    return (1.0 - _level(s)) ** 2


def base_velocity_tracking(s: RewardSignals, cfg) -> float:
    ex = s.v_des - s.base_velocity[..., 0]
    ey = s.base_velocity[..., 1]
    return np.exp(-(ex * ex + ey * ey) / cfg.velocity_tracking_scale)


TERMS: dict[str, Callable[[RewardSignals, object], float]] = {
    "forward_progress": forward_progress,
    "velocity_tracking": velocity_tracking,
    "power": power,
    "peak_contact_force": peak_contact_force,
    "base_orientation": base_orientation,
    "action_rate": action_rate,
    "gravity_xy": gravity_xy,
    "gravity_z": gravity_z,
    "base_velocity_tracking": base_velocity_tracking,
}


def compute_reward(weights: Mapping[str, float], signals: RewardSignals, cfg
                   ) -> tuple[float, dict[str, float]]:
    """(total, {term: weight * value}) over the terms with a non-zero weight: floats for one
    robot's signals, (N,) arrays for a batch's."""
    terms = {}
    total = 0.0
    for name, w in weights.items():
        if w == 0.0:
            continue
        value = w * TERMS[name](signals, cfg)
        if np.ndim(value) == 0:
            value = float(value)
        terms[name] = value
        total += value
    return total, terms


__all__ = ["RewardSignals", "TERMS", "compute_reward", *TERMS]
