"""From a locomotion diagram's logged ports to the paper's metrics (dt_drake.analysis.metrics)."""

from __future__ import annotations

import numpy as np

from dt_drake import robot_state
from dt_drake.analysis import metrics


def body_angular_velocity(x: np.ndarray) -> np.ndarray:
    """(N, 3) base angular velocity in the base frame from logged robot_state rows."""
    out = np.empty((len(x), 3))
    for k, row in enumerate(x):
        out[k] = robot_state.quat_to_rotation(row[robot_state.QUAT]).T @ row[robot_state.ANG_VEL]
    return out


def signals_from_logs(logs: dict, mass: float) -> metrics.EpisodeSignals:
    x = logs["robot_state"]
    from dt_drake import kinematics

    feet = np.stack([kinematics.feet_in_world(r[robot_state.POS], r[robot_state.QUAT],
                                              r[robot_state.JOINT_Q]) for r in x]) if len(x) else \
        np.zeros((0, 4, 3))
    return metrics.EpisodeSignals(
        t=logs["t"], base_pos=x[:, robot_state.POS], base_ang_vel=body_angular_velocity(x),
        joint_torque=logs["applied_torques"], joint_vel=x[:, robot_state.JOINT_V],
        contact_force=logs["contact_forces"], foot_pos=feet,
        dcm_offset=logs.get("dcm_offset"), mass=mass)


def metrics_from_logs(logs: dict, mass: float, gaps, fell: bool = False, **kwargs) -> dict:
    """metrics.episode_metrics of logged ports (robot_state, applied_torques, contact_forces and
    optionally dcm_offset), with this project's stride debounce (metrics.MIN_SWING_S and
    MIN_STANCE_S, the same as for hardware logs); used by simulate, the envs and evaluate."""
    kwargs.setdefault("min_swing", metrics.MIN_SWING_S)
    kwargs.setdefault("min_stance", metrics.MIN_STANCE_S)
    return metrics.episode_metrics(signals_from_logs(logs, mass), gaps=gaps, fell=fell, **kwargs)


def add_metrics(d, logs: dict, report: dict) -> dict:
    """The metrics keys of the simulate report (needs the sensors' logged ports)."""
    if "contact_forces" not in logs:
        return {}
    mass = d.plant.CalcTotalMass(d.plant.CreateDefaultContext())
    values = metrics_from_logs(logs, mass, d.terrain.gaps, fell=report.get("fell", False))
    # The basic report already has these from the same logs; keep one definition of each.
    for key in ("distance_m", "mean_forward_speed_mps", "min_base_height_m", "fell", "duration_s"):
        values.pop(key, None)
    return values
