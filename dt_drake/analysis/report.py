"""From a locomotion diagram's logged ports to the paper's metrics (dt_drake.analysis.metrics)."""

from __future__ import annotations

from collections import Counter

import numpy as np

from dt_drake.core import a1, gaits, robot_state
from dt_drake.analysis import metrics


def body_angular_velocity(x: np.ndarray) -> np.ndarray:
    """(N, 3) base angular velocity in the base frame from logged robot_state rows."""
    out = np.empty((len(x), 3))
    for k, row in enumerate(x):
        out[k] = robot_state.quat_to_rotation(row[robot_state.QUAT]).T @ row[robot_state.ANG_VEL]
    return out


def signals_from_logs(logs: dict, mass: float) -> metrics.EpisodeSignals:
    x = logs["robot_state"]
    from dt_drake.core import kinematics

    feet = np.stack([kinematics.feet_in_world(r[robot_state.POS], r[robot_state.QUAT],
                                              r[robot_state.JOINT_Q]) for r in x]) if len(x) else \
        np.zeros((0, 4, 3))
    return metrics.EpisodeSignals(
        t=logs["t"], base_pos=x[:, robot_state.POS], base_ang_vel=body_angular_velocity(x),
        joint_torque=logs["applied_torques"], joint_vel=x[:, robot_state.JOINT_V],
        contact_force=logs["contact_forces"], foot_pos=feet,
        dcm_offset=logs.get("dcm_offset"), mass=mass,
        trunk_force=(None if logs.get("trunk_contact_force") is None
                     else np.asarray(logs["trunk_contact_force"], dtype=float).reshape(-1)))


def metrics_from_logs(logs: dict, mass: float, gaps, fell: bool = False, **kwargs) -> dict:
    """metrics.episode_metrics of logged ports (robot_state, applied_torques, contact_forces and
    optionally dcm_offset and trunk_contact_force, which ends the measurement at a trunk contact),
    with this project's stride debounce (metrics.MIN_SWING_S and MIN_STANCE_S, the same as for
    hardware logs); used by simulate, the envs and evaluate."""
    kwargs.setdefault("min_swing", metrics.MIN_SWING_S)
    kwargs.setdefault("min_stance", metrics.MIN_STANCE_S)
    return metrics.episode_metrics(signals_from_logs(logs, mass), gaps=gaps, fell=fell, **kwargs)


def add_metrics(d, logs: dict, report: dict) -> dict:
    """The metrics keys of the simulate report (needs the sensors' logged ports), over the time
    before the fall the basic report found."""
    if "contact_forces" not in logs:
        return {}
    mass = d.plant.CalcTotalMass(d.plant.CreateDefaultContext())
    values = metrics_from_logs(logs, mass, d.terrain.gaps, fall_time=report.get("fall_time_s"),
                               fall_cause=report.get("fall_cause"))
    # The basic report already has these from the same logs; keep one definition of each.
    for key in ("distance_m", "mean_forward_speed_mps", "min_base_height_m", "fell", "duration_s",
                "fall_time_s", "fall_cause"):
        values.pop(key, None)
    return values


# Table 1's quantities; strides from a standstill are the start-up, not the first gait: its
# "before" window starts at SETTLE_S (evaluate's run-up gait too).
TABLE1_KEYS = ("cv_stride_duration", "cv_stride_length", "cot")
SETTLE_S = 1.0


def window_metrics(signals: metrics.EpisodeSignals, start: float, end: float,
                   keys=TABLE1_KEYS) -> dict:
    """`keys` of metrics.episode_metrics over start <= t < end (Table 1's before / after), with
    the window's start_s, end_s and whole FR strides; a window without a whole FR stride reports
    None for its CVs (and every key when it holds under two samples), never a CV of nothing."""
    w = signals.window(start, end)
    out = metrics.episode_metrics(w) if len(w.t) >= 2 else {}
    strides = len(out.get("gait_per_stride", ()))
    values = {k: out.get(k) for k in keys}
    if not strides:
        values.update({k: None for k in keys if k.startswith("cv_")})
    return values | {"start_s": float(start), "end_s": float(end), "strides": strides}


def schedule_report(signals: metrics.EpisodeSignals, schedule_log: np.ndarray,
                    end_s: float | None = None) -> dict:
    """How a scenario's scheduled changes went, from the DriveSchedule's logged `schedule` port
    (rows at `signals.t`): per change its time, base x and the coupling it came to, the FR strides
    from it to the next change (or `end_s`, the end of the measurement) counted by label, and
    the gait transitions among them; Table 1 (`window_metrics`) split at the first change, "before"
    from SETTLE_S, "after" up to the next change."""
    t = np.asarray(signals.t, dtype=float)
    log = np.asarray(schedule_log, dtype=float)[:len(t)]
    end_s = float(t[-1]) + 1e-9 if end_s is None else float(end_s)
    contact = np.asarray(signals.contact_force) > a1.CONTACT_THRESHOLD
    labels = metrics.classify_strides(t, contact, min_swing=metrics.MIN_SWING_S,
                                      min_stance=metrics.MIN_STANCE_S)
    transitions = metrics.gait_transitions(labels)
    bx = np.asarray(signals.base_pos)[:, 0]
    made = int(log[:, 0].max()) if len(log) else 0
    times = [float(log[np.argmax(log[:, 0] >= k), 1]) for k in range(1, made + 1)]
    changes = []
    for k, start in enumerate(times):
        stop = times[k + 1] if k + 1 < made else end_s
        counts = Counter(lab for ts, lab in labels if start <= ts < stop)
        last = log[max(int(np.searchsorted(t, stop)) - 1, 0)]  # the coupling it came to
        changes.append({
            "time_s": start, "base_x_m": float(np.interp(start, t, bx)),
            "coupling": [gaits.GAITS[int(last[3])], float(last[4])],
            "strides": sum(counts.values()), "stride_labels": dict(counts),
            "transitions": [tr for tr in transitions if start <= tr["time"] < stop]})
    table1 = None
    if times:
        after_end = times[1] if len(times) > 1 else end_s
        table1 = {"split_by": "schedule", "split_s": times[0],
                  "before": window_metrics(signals, min(SETTLE_S, times[0]), times[0]),
                  "after": window_metrics(signals, times[0], after_end)}
    return {"changes": changes, "table1": table1}
