"""Locomotion metrics of the DeepTransition paper, computed from logged signals (pure numpy).

The same functions serve simulation logs and hardware logs: every input is a plain array sampled at
times `t` (uniform sampling is assumed wherever a "mean over samples" appears).  Paper references:
Methods "Locomotion Metrics" (viability / success rate, CV of stride duration and length, CoT, gait
smoothness, peak force), Results "Emergence of Gait Transitions in Gap Crossing Scenarios" (trot ->
pronk transition, Table of CV / CoT before and after it) and Supplementary S.3 (DCM offset).

Conventions
-----------
* Legs are in the `dt_drake.a1` order FR, FL, RR, RL (columns of every (N, 4) array).
* A metric that is undefined for the data (no strides, fewer than two strides, zero mean, no forward
  progress, no gaps, no DCM signal, empty input) is ``None`` -- never NaN or inf -- so that
  `episode_metrics` output goes through ``json.dumps(..., allow_nan=False)``.
* Every returned number is a plain Python ``float`` / ``int`` / ``bool`` (not a numpy scalar).
* A touchdown is a rising edge of the boolean contact signal (False at sample k-1, True at sample k,
  k >= 1; a foot already in contact at the first sample has no touchdown there).  A stride of a foot
  is the interval between two of its consecutive touchdowns ("whole strides").
* Gait labels come from `dt_drake.gaits.GAIT_PHASES` (walk, trot, pace, bound, pronk), plus
  ``"other"`` for strides that match none of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from dt_drake import a1, gaits

OTHER = "other"
DEFAULT_CONTACT_THRESHOLD = 1.0  # N: contact boolean = normal force > this
DEFAULT_FORCE_THRESHOLD = 180.0  # N: peak-force threshold (same as the peak-force reward term)
DEFAULT_GAIT_TOLERANCE = 0.1  # fraction of a cycle, per foot (circular distance)
REFERENCE_FOOT = 0  # FR

__all__ = [
    "OTHER",
    "EpisodeSignals",
    "FootStrides",
    "coefficient_of_variation",
    "cost_of_transport",
    "touchdown_indices",
    "touchdowns",
    "strides",
    "cv_stride_duration",
    "cv_stride_length",
    "mean_body_angular_velocity",
    "peak_force",
    "mean_force_excess",
    "gap_success",
    "mean_abs_dcm_offset_y",
    "expected_relative_phases",
    "relative_touchdown_phases",
    "classify_strides",
    "gait_transitions",
    "episode_metrics",
]


# --------------------------------------------------------------------------------------------------
# helpers


def _finite_or_none(x) -> float | None:
    """float(x), or None when x is None / NaN / inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _as_2d(a, cols: int, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1 and cols == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] != cols:
        raise ValueError(f"{name} must have shape (N, {cols}), got {a.shape}")
    return a


def _as_contact(contact) -> np.ndarray:
    c = np.asarray(contact, dtype=bool)
    if c.ndim != 2:
        raise ValueError(f"contact must have shape (N, n_feet), got {c.shape}")
    return c


# --------------------------------------------------------------------------------------------------
# energy


def cost_of_transport(tau, qdot, t, base_x, mass: float, g: float = 9.81) -> float | None:
    """Dimensionless Cost of Transport, CoT = P / (m g v) (Methods, "Energy Efficiency").

    P = mean over samples of sum_j |tau_j * qdot_j| (mechanical joint power, negative work counted as
    spent), v = (base_x[-1] - base_x[0]) / (t[-1] - t[0]) (average forward velocity from the net
    displacement).  `tau`, `qdot` are (N, n_joints); `t`, `base_x` are (N,).

    Returns None (not inf) when v <= 0 or the duration is not positive: without forward progress the
    CoT is undefined.
    """
    tau = np.asarray(tau, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    t = np.asarray(t, dtype=float)
    base_x = np.asarray(base_x, dtype=float)
    if tau.shape != qdot.shape:
        raise ValueError(f"tau {tau.shape} and qdot {qdot.shape} must have the same shape")
    if len(t) != len(base_x) or len(tau) != len(t):
        raise ValueError(f"t ({len(t)}), base_x ({len(base_x)}), tau ({len(tau)}) lengths differ")
    if len(t) < 2:
        return None
    duration = t[-1] - t[0]
    if not duration > 0:
        return None
    v = (base_x[-1] - base_x[0]) / duration
    if not v > 0:
        return None
    power = np.abs(tau * qdot).reshape(len(t), -1).sum(axis=1).mean()
    return _finite_or_none(power / (mass * g * v))


# --------------------------------------------------------------------------------------------------
# strides


@dataclass(frozen=True)
class FootStrides:
    """Whole strides of one foot: stride k runs from touchdown k to touchdown k + 1.

    start: touchdown time opening each stride (s); duration: stride durations (s); length: stride
    lengths (m, difference of the foot's world x at consecutive touchdowns).  All arrays have the same
    length (number of touchdowns - 1, or 0).
    """

    start: np.ndarray
    duration: np.ndarray
    length: np.ndarray


def touchdown_indices(t, contact, min_swing: float = 0.0) -> list[np.ndarray]:
    """Per foot, the sample indices k of touchdowns: contact[k - 1] False and contact[k] True, k >= 1.

    The first sample's state is ignored (a foot in contact at k = 0 has no touchdown there).
    `min_swing` (s) debounces chattering contact (hardware, or bouncing in simulation): a rising edge
    counts only if the foot was airborne for at least `min_swing` before it (time from its lift-off
    sample to the rising edge).  A foot airborne since the first sample always counts.  The default
    0 keeps every rising edge.
    """
    t = np.asarray(t, dtype=float)
    c = _as_contact(contact)
    if len(t) != len(c):
        raise ValueError(f"t has {len(t)} samples, contact {len(c)}")
    out = []
    for i in range(c.shape[1]):
        ci = c[:, i]
        rising = np.flatnonzero(~ci[:-1] & ci[1:]) + 1
        if min_swing > 0 and len(rising):
            falling = np.flatnonzero(ci[:-1] & ~ci[1:]) + 1  # first airborne sample
            keep = []
            for k in rising:
                before = falling[falling < k]
                if len(before) == 0 or t[k] - t[before[-1]] >= min_swing:
                    keep.append(k)
            rising = np.asarray(keep, dtype=int)
        out.append(rising.astype(int))
    return out


def touchdowns(t, contact, min_swing: float = 0.0) -> list[np.ndarray]:
    """Per foot, the touchdown times t[k] (rising edges of contact, see `touchdown_indices`)."""
    t = np.asarray(t, dtype=float)
    return [t[k] for k in touchdown_indices(t, contact, min_swing)]


def strides(t, contact, foot_x, min_swing: float = 0.0) -> list[FootStrides]:
    """Per foot, whole strides between consecutive touchdowns (Methods, stride variability).

    duration_k = t[td_{k+1}] - t[td_k];  length_k = foot_x[td_{k+1}] - foot_x[td_k] (foot world x at
    touchdown).  `contact` (N, 4) booleans, `foot_x` (N, 4) world x of each foot.
    """
    t = np.asarray(t, dtype=float)
    c = _as_contact(contact)
    fx = _as_2d(foot_x, c.shape[1], "foot_x")
    if len(fx) != len(t):
        raise ValueError(f"foot_x has {len(fx)} samples, t {len(t)}")
    out = []
    for i, k in enumerate(touchdown_indices(t, c, min_swing)):
        out.append(FootStrides(start=t[k[:-1]], duration=np.diff(t[k]), length=np.diff(fx[k, i])))
    return out


def coefficient_of_variation(values: Iterable[float]) -> float | None:
    """CV = std / mean (Methods, "Stride Duration Variability"), std the population std (ddof = 0).

    Returns None for fewer than two values or a zero mean.  The sign follows the mean (stride lengths
    of a robot walking backwards give a negative CV).
    """
    v = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float)
    v = v.ravel()
    if v.size < 2:
        return None
    mean = v.mean()
    if mean == 0:
        return None
    return _finite_or_none(v.std() / mean)


def cv_stride_duration(t, contact, min_swing: float = 0.0) -> float | None:
    """CV of the stride duration pooled over all whole strides of all limbs in the episode.

    Paper (Methods): "The CV is calculated for all whole strides by all limbs".  None when fewer than
    two strides exist.
    """
    c = _as_contact(contact)
    fs = strides(t, c, np.zeros(c.shape, dtype=float), min_swing)
    return coefficient_of_variation(np.concatenate([s.duration for s in fs]))


def cv_stride_length(t, contact, foot_x, min_swing: float = 0.0) -> float | None:
    """CV of the stride length (foot world x between touchdowns), pooled over all limbs' strides."""
    fs = strides(t, contact, foot_x, min_swing)
    return coefficient_of_variation(np.concatenate([s.length for s in fs]))


# --------------------------------------------------------------------------------------------------
# smoothness, forces, DCM


def mean_body_angular_velocity(omega) -> float | None:
    """Gait smoothness, w_body = (sum_t |w_x,t| + |w_y,t| + |w_z,t|) / (3 N) (Methods).

    `omega` (N, 3) base angular velocity (rad/s).  None when N = 0.
    """
    w = _as_2d(omega, 3, "omega")
    if len(w) == 0:
        return None
    return _finite_or_none(np.abs(w).sum() / (3 * len(w)))


def peak_force(fn) -> float | None:
    """Peak ground reaction force: max over samples and feet of the normal contact force (Methods)."""
    f = np.asarray(fn, dtype=float)
    if f.size == 0:
        return None
    return _finite_or_none(f.max())


def mean_force_excess(fn, threshold: float = DEFAULT_FORCE_THRESHOLD) -> float | None:
    """Mean over samples of sum_i max(0, F_i - threshold): the quantity the peak-force reward penalises.

    `fn` (N, n_feet) normal contact forces (N); `threshold` 180 N by default.  None when N = 0.
    """
    f = np.asarray(fn, dtype=float)
    if f.ndim == 1:
        f = f[:, None]
    if len(f) == 0:
        return None
    return _finite_or_none(np.maximum(0.0, f - threshold).sum(axis=1).mean())


def mean_abs_dcm_offset_y(dcm_offset) -> float | None:
    """Average lateral DCM offset, mean_t |b_xi,y| (Supplementary S.3, b_xi = xi - r_CoP).

    `dcm_offset` (N, 2) horizontal DCM offset (x, y) in metres, or None (metric unavailable -> None).
    """
    if dcm_offset is None:
        return None
    d = _as_2d(dcm_offset, 2, "dcm_offset")
    if len(d) == 0:
        return None
    return _finite_or_none(np.abs(d[:, 1]).mean())


# --------------------------------------------------------------------------------------------------
# viability: gap crossing success


def gap_success(base_x, fell, gaps: Sequence[tuple[float, float]]) -> dict:
    """Success rate of gap crossing (Methods, "Viability": gaps crossed / gaps encountered).

    `gaps` is a list of (x_start, x_end) in travel order; every gap of the course counts as encountered
    in one attempt, so gaps_total = len(gaps).  A gap is crossed when the base x passes (strictly
    exceeds) its far edge x_end at a sample before the fall.  `fell` is either a bool for the whole
    episode or a per-sample boolean array (N,) marking fallen samples: with an array, only samples
    before the first fallen one count; with a bool the fall time is unknown and every sample counts
    (a fallen robot does not advance, so the gaps whose x_end was passed are those crossed).

    Returns {"gaps_total": int, "gaps_crossed": int, "success_rate": crossed / total or None when
    there are no gaps}.  A run that falls into gap 2 of 4 scores 1 / 4 = 0.25.
    """
    x = np.asarray(base_x, dtype=float).ravel()
    fell_arr = np.asarray(fell, dtype=bool)
    if fell_arr.ndim == 1 and fell_arr.size:
        if fell_arr.size != x.size:
            raise ValueError(f"fell has {fell_arr.size} samples, base_x {x.size}")
        fallen = np.flatnonzero(fell_arr)
        if fallen.size:
            x = x[: fallen[0]]
    gaps = [(float(a), float(b)) for a, b in gaps]
    total = len(gaps)
    reach = x.max() if x.size else -math.inf
    crossed = sum(1 for _, x_end in gaps if reach > x_end)
    return {
        "gaps_total": int(total),
        "gaps_crossed": int(crossed),
        "success_rate": (crossed / total) if total else None,
    }


# --------------------------------------------------------------------------------------------------
# gait classification


def expected_relative_phases(gait: str) -> np.ndarray:
    """Touchdown phase of each leg within FR's cycle (fraction in [0, 1)) for a library gait.

    A leg with phase p_i (gaits.GAIT_PHASES) leads FR by p_i, so it touches down p_i / (2 pi) of a cycle
    earlier than FR: its relative touchdown phase in FR's cycle is (-p_i / (2 pi)) mod 1.
    """
    p = np.asarray(gaits.GAIT_PHASES[gait], dtype=float)
    return np.mod(-p / (2 * np.pi), 1.0)


def _circ_dist(a, b):
    d = np.abs(np.mod(np.asarray(a) - np.asarray(b), 1.0))
    return np.minimum(d, 1.0 - d)


def relative_touchdown_phases(
    t, contact, reference: int = REFERENCE_FOOT, min_swing: float = 0.0
) -> list[tuple[float, float, list[np.ndarray]]]:
    """Per whole stride [td_k, td_{k+1}) of the reference foot: (start, end, phases per foot).

    phases[i] holds the touchdown phases (t_td - td_k) / (td_{k+1} - td_k) in [0, 1) of foot i within
    the stride (empty when the foot did not touch down in it; the reference foot itself gives [0]).
    """
    t = np.asarray(t, dtype=float)
    tds = touchdowns(t, contact, min_swing)
    ref = tds[reference]
    out = []
    for k in range(len(ref) - 1):
        t0, t1 = ref[k], ref[k + 1]
        phases = []
        for i, ti in enumerate(tds):
            inside = ti[(ti >= t0) & (ti < t1)]
            phases.append((inside - t0) / (t1 - t0))
        out.append((float(t0), float(t1), phases))
    return out


def classify_strides(
    t,
    contact,
    tolerance: float = DEFAULT_GAIT_TOLERANCE,
    reference: int = REFERENCE_FOOT,
    min_swing: float = 0.0,
) -> list[tuple[float, str]]:
    """Gait label per whole stride of the reference foot (FR): list of (stride start time, label).

    For the stride [td_k, td_{k+1}) of FR, each other foot's touchdowns in the stride give relative
    phases (see `relative_touchdown_phases`).  A gait of gaits.GAIT_PHASES matches when every other
    foot touches down at least once in the stride and every one of its touchdowns lies within
    `tolerance` (circular distance, fraction of a cycle) of the gait's expected phase
    (`expected_relative_phases`); the score is the max distance over feet and touchdowns, and the
    best-scoring matching gait is the label.  No match -- including any foot that stays airborne or in
    stance through the stride (no touchdown) -- gives "other".

    Allowing several touchdowns per foot, all near the expected phase, keeps jittered synchronous
    gaits (a foot landing just after FR at td_k and just before it at td_{k+1}) classified.  The
    library patterns differ by at least 0.25 cycle on some foot, so any tolerance below 0.125 is
    unambiguous.
    """
    expected = {g: expected_relative_phases(g) for g in gaits.GAIT_PHASES}
    out = []
    for t0, _t1, phases in relative_touchdown_phases(t, contact, reference, min_swing):
        others = [i for i in range(len(phases)) if i != reference]
        label = OTHER
        if all(len(phases[i]) for i in others):
            best = math.inf
            for g, e in expected.items():
                score = max(float(_circ_dist(phases[i], e[i]).max()) for i in others)
                if score <= tolerance and score < best:
                    best, label = score, g
        out.append((t0, label))
    return out


def gait_transitions(strides_labels: Sequence[tuple[float, str]], min_strides: int = 2) -> list[dict]:
    """Gait transitions from per-stride labels: list of {"time", "from", "to"}.

    "other" strides are dropped first (they neither start nor break a gait).  A gait is established
    when its label persists for at least `min_strides` consecutive (non-"other") strides; the first
    established gait is the initial one, and every later run of a different label lasting at least
    `min_strides` strides is a transition from the current gait, timed at the start of its first
    stride.  Shorter runs are ignored (the current gait continues through them).
    """
    if min_strides < 1:
        raise ValueError("min_strides must be >= 1")
    kept = [(float(tm), lab) for tm, lab in strides_labels if lab != OTHER]
    runs: list[tuple[float, str, int]] = []  # (start time, label, length)
    for tm, lab in kept:
        if runs and runs[-1][1] == lab:
            runs[-1] = (runs[-1][0], lab, runs[-1][2] + 1)
        else:
            runs.append((tm, lab, 1))
    current = None
    out = []
    for start, lab, n in runs:
        if n < min_strides or lab == current:
            continue
        if current is not None:
            out.append({"time": start, "from": current, "to": lab})
        current = lab
    return out


# --------------------------------------------------------------------------------------------------
# one episode


@dataclass
class EpisodeSignals:
    """Logged signals of one episode (simulation or hardware), N samples at times t (s).

    base_pos (N, 3) world, m; base_ang_vel (N, 3) rad/s; joint_torque, joint_vel (N, 12) in the
    a1.JOINT_NAMES order; contact_force (N, 4) normal foot forces, N (legs FR, FL, RR, RL); foot_pos
    (N, 4, 3) world foot positions, m; dcm_offset (N, 2) horizontal DCM offset, m, or None; mass, kg.
    """

    t: np.ndarray
    base_pos: np.ndarray
    base_ang_vel: np.ndarray
    joint_torque: np.ndarray
    joint_vel: np.ndarray
    contact_force: np.ndarray
    foot_pos: np.ndarray
    dcm_offset: np.ndarray | None = None
    mass: float = a1.TOTAL_MASS

    def window(self, t_start: float, t_end: float) -> "EpisodeSignals":
        """The samples with t_start <= t < t_end (e.g. before / after a gait transition)."""
        t = np.asarray(self.t, dtype=float)
        m = (t >= t_start) & (t < t_end)

        def cut(a):
            return None if a is None else np.asarray(a)[m]

        return EpisodeSignals(
            t=t[m],
            base_pos=cut(self.base_pos),
            base_ang_vel=cut(self.base_ang_vel),
            joint_torque=cut(self.joint_torque),
            joint_vel=cut(self.joint_vel),
            contact_force=cut(self.contact_force),
            foot_pos=cut(self.foot_pos),
            dcm_offset=cut(self.dcm_offset),
            mass=self.mass,
        )


def episode_metrics(
    signals: EpisodeSignals,
    gaps: Sequence[tuple[float, float]] = (),
    fall_height: float = a1.FALL_HEIGHT,
    fell: bool = False,
    contact_threshold: float = DEFAULT_CONTACT_THRESHOLD,
    force_threshold: float = DEFAULT_FORCE_THRESHOLD,
    gait_tolerance: float = DEFAULT_GAIT_TOLERANCE,
    min_strides: int = 2,
    min_swing: float = 0.0,
    g: float = 9.81,
) -> dict:
    """All metrics of one episode as a JSON-serialisable dict (plain floats / ints / lists / None).

    contact = contact_force > contact_threshold (N).  fell = min base z < fall_height OR the explicit
    `fell` flag; for the gap success rate, the samples from the first one with base z < fall_height on
    are excluded.  Undefined metrics are None (no NaN / inf).  Keys: cot, cv_stride_duration,
    cv_stride_length, mean_angular_velocity, peak_force_n, peak_force_excess_n (mean excess over
    `force_threshold`), mean_abs_dcm_offset_y, gaps_total, gaps_crossed, success_rate, gait_per_stride
    (labels of FR's whole strides), transitions ([{time, from, to}]), distance_m,
    mean_forward_speed_mps, min_base_height_m, fell, duration_s.
    """
    s = signals
    t = np.asarray(s.t, dtype=float).ravel()
    n = len(t)
    base = _as_2d(s.base_pos, 3, "base_pos")
    fn = _as_2d(s.contact_force, 4, "contact_force")
    feet = np.asarray(s.foot_pos, dtype=float)
    if feet.shape != (n, 4, 3):
        raise ValueError(f"foot_pos must have shape ({n}, 4, 3), got {feet.shape}")
    for name, a in (("base_pos", base), ("contact_force", fn)):
        if len(a) != n:
            raise ValueError(f"{name} has {len(a)} samples, t {n}")
    contact = fn > contact_threshold
    bx, bz = base[:, 0], base[:, 2]

    below = bz < fall_height
    did_fall = bool(fell) or bool(below.any())
    duration = float(t[-1] - t[0]) if n else 0.0
    distance = float(bx[-1] - bx[0]) if n else 0.0

    labels = classify_strides(t, contact, gait_tolerance, REFERENCE_FOOT, min_swing) if n else []
    gap = gap_success(bx, below if below.any() else did_fall, gaps)

    return {
        "cot": cost_of_transport(s.joint_torque, s.joint_vel, t, bx, s.mass, g) if n else None,
        "cv_stride_duration": cv_stride_duration(t, contact, min_swing) if n else None,
        "cv_stride_length": cv_stride_length(t, contact, feet[:, :, 0], min_swing) if n else None,
        "mean_angular_velocity": mean_body_angular_velocity(s.base_ang_vel),
        "peak_force_n": peak_force(fn),
        "peak_force_excess_n": mean_force_excess(fn, force_threshold),
        "mean_abs_dcm_offset_y": mean_abs_dcm_offset_y(s.dcm_offset),
        "gaps_total": gap["gaps_total"],
        "gaps_crossed": gap["gaps_crossed"],
        "success_rate": _finite_or_none(gap["success_rate"]),
        "gait_per_stride": [lab for _, lab in labels],
        "transitions": [
            {"time": float(d["time"]), "from": str(d["from"]), "to": str(d["to"])}
            for d in gait_transitions(labels, min_strides)
        ],
        "distance_m": _finite_or_none(distance),
        "mean_forward_speed_mps": _finite_or_none(distance / duration) if duration > 0 else None,
        "min_base_height_m": _finite_or_none(bz.min()) if n else None,
        "fell": did_fall,
        "duration_s": _finite_or_none(duration),
    }
