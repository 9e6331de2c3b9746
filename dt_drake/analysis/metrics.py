"""Locomotion metrics of the DeepTransition paper, computed from logged signals (pure numpy).

The same functions serve simulation logs and hardware logs: every input is a plain array sampled at
times `t` (uniform sampling is assumed wherever a "mean over samples" appears).  Paper references:
Methods "Locomotion Metrics" (viability / success rate, CV of stride duration and length, CoT, gait
smoothness, peak force), Results "Emergence of Gait Transitions in Gap Crossing Scenarios" (trot ->
pronk transition, Table of CV / CoT before and after it) and Supplementary S.3 (DCM offset).

Conventions
-----------
* Legs are in the `dt_drake.core.a1` order FR, FL, RR, RL (columns of every (N, 4) array).
* A metric that is undefined for the data (no strides, fewer than two strides, zero mean, no forward
  progress, no gaps, no DCM signal, empty input) is ``None`` -- never NaN or inf -- so that
  `episode_metrics` output goes through ``json.dumps(..., allow_nan=False)``.
* Every returned number is a plain Python ``float`` / ``int`` / ``bool`` (not a numpy scalar).
* A touchdown is a rising edge of the boolean contact signal (False at sample k-1, True at sample k,
  k >= 1; a foot already in contact at the first sample has no touchdown there).  A stride of a foot
  is the interval between two of its consecutive touchdowns ("whole strides").
* Debounce (`debounce_contact`): an airborne interval shorter than `min_swing` is a bounce and
  is filled (the foot stayed down), then a contact shorter than `min_stance` is a scuff and is
  dropped (the foot stayed up).  The low-level functions default to no debounce (every rising edge);
  `episode_metrics` uses this project's constants MIN_SWING_S and MIN_STANCE_S, the same for
  simulation logs (`dt_drake.analysis.report`) and hardware logs (`dt_drake.diagrams.hardware`).
* Gait labels come from `dt_drake.core.gaits.GAIT_PHASES` (walk, trot, pace, bound, pronk), plus
  ``"ambiguous"`` for a stride whose footfalls are near a library pattern but not clearly one
  (between two patterns, a foot touching down twice, feet not stepping at one rhythm) and
  ``"other"`` for strides that match none of them (a foot that skipped its step, or footfalls far
  from every pattern).  Neither is ever counted as a gait (`gait_transitions` drops them).
* A fall ends the measurement (`find_fall`: base below a1.FALL_HEIGHT or trunk contact):
  `episode_metrics` computes every metric over the samples before it, so strides taken lying in a
  gap count for nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from dt_drake.core import a1, gaits

OTHER = "other"
AMBIGUOUS = "ambiguous"
NOT_A_GAIT = (OTHER, AMBIGUOUS)
# Stride classification: a foot may be this far (fraction of a cycle) from the pattern, after the
# best common time shift of the four footfalls; the best pattern must beat the runner-up by the
# margin, or the stride is ambiguous.
DEFAULT_GAIT_TOLERANCE = 0.1
DEFAULT_GAIT_MARGIN = 0.05
# ... and no foot's own stride may be more than this many times longer or shorter than the reference
# foot's (the trained trot's strides vary by up to 1.33 from one to the next; a landing from the
# initial pose or a bounced half-stride is 1.6-2).
DEFAULT_PERIOD_RATIO = 1.5
REFERENCE_FOOT = 0  # FR
# The stride debounce of simulation and hardware logs alike.  A foot that leaves the ground for less
# than MIN_SWING_S is bouncing, not swinging (the shortest real swing of the shipped gaits, the
# pronk's, is 50 ms; the trained trot's about 90 ms); a contact shorter than MIN_STANCE_S is a
# scuff, not a stance (the shortest real stance, the bound's, is 40 ms).  At 100 Hz logging:
# airborne gaps of up to 3 samples are filled, contacts of up to 2 samples dropped; the values lie
# half-way between sample multiples so that the rounding of logged times never decides.
MIN_SWING_S = 0.035
MIN_STANCE_S = 0.025

__all__ = [
    "OTHER",
    "AMBIGUOUS",
    "MIN_SWING_S",
    "MIN_STANCE_S",
    "debounce_contact",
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
    "circular_mean_phase",
    "circular_means",
    "mean_touchdown_phases",
    "gait_scores",
    "StrideScores",
    "label_stride",
    "classify_strides",
    "gait_transitions",
    "find_fall",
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


def cost_of_transport(tau, qdot, t, base_x, mass: float, g: float = a1.GRAVITY) -> float | None:
    """Dimensionless Cost of Transport, CoT = P / (m g v) (Methods, "Energy Efficiency").

    P = mean over samples of sum_j |tau_j * qdot_j| (mechanical joint power, negative work counted
    as spent), v = (base_x[-1] - base_x[0]) / (t[-1] - t[0]) (average forward velocity from the net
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
    lengths (m, difference of the foot's world x at consecutive touchdowns).  All arrays have the
    same length (number of touchdowns - 1, or 0).
    """

    start: np.ndarray
    duration: np.ndarray
    length: np.ndarray


def _runs(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run-length encoding of a boolean vector: (start index, end index (exclusive), value)."""
    change = np.flatnonzero(c[1:] != c[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(c)]])
    return starts, ends, c[starts]


def debounce_contact(t, contact, min_swing: float = 0.0, min_stance: float = 0.0) -> np.ndarray:
    """Contact (N, n_feet) booleans with bounces filled and scuffs dropped.

    First every airborne interval between a lift-off and the next touchdown that lasts less than
    `min_swing` s (t of the touchdown sample minus t of the first airborne sample) is filled: the
    foot bounced and stayed in stance.  Then every contact interval between a touchdown and the next
    lift-off that lasts less than `min_stance` s is dropped: the foot scuffed the ground in swing.
    Intervals cut by the ends of the record (a foot airborne or in contact from the first sample, or
    until the last) are kept as they are.  0 for both returns the input unchanged.
    """
    t = np.asarray(t, dtype=float)
    c = _as_contact(contact).copy()
    if len(t) != len(c):
        raise ValueError(f"t has {len(t)} samples, contact {len(c)}")
    if len(c) < 2 or (min_swing <= 0 and min_stance <= 0):
        return c
    n = len(c)
    for i in range(c.shape[1]):
        col = c[:, i]
        for value, limit in ((False, min_swing), (True, min_stance)):
            if limit <= 0:
                continue
            starts, ends, values = _runs(col)
            for a, b, v in zip(starts, ends, values):
                # only intervals bounded on both sides by the other state
                if v == value and a > 0 and b < n and t[b] - t[a] < limit:
                    col[a:b] = not value
        c[:, i] = col
    return c


def touchdown_indices(t, contact, min_swing: float = 0.0, min_stance: float = 0.0
                      ) -> list[np.ndarray]:
    """Per foot, the sample indices k of touchdowns: contact[k - 1] False and contact[k] True,
    k >= 1.

    The first sample's state is ignored (a foot in contact at k = 0 has no touchdown there).
    `min_swing` (s) debounces chattering contact (hardware, or bouncing in simulation): a rising
    edge counts only if the foot was airborne for at least `min_swing` before it (time from its
    lift-off sample to the rising edge).  A foot airborne since the first sample always counts.
    `min_stance` (s) drops scuffs: a contact shorter than it is no touchdown (see
    `debounce_contact`, applied first).  The defaults 0 keep every rising edge.
    """
    t = np.asarray(t, dtype=float)
    c = debounce_contact(t, contact, min_swing, min_stance)
    out = []
    for i in range(c.shape[1]):
        ci = c[:, i]
        out.append((np.flatnonzero(~ci[:-1] & ci[1:]) + 1).astype(int))
    return out


def touchdowns(t, contact, min_swing: float = 0.0, min_stance: float = 0.0) -> list[np.ndarray]:
    """Per foot, the touchdown times t[k] (rising edges of contact, see `touchdown_indices`)."""
    t = np.asarray(t, dtype=float)
    return [t[k] for k in touchdown_indices(t, contact, min_swing, min_stance)]


def strides(t, contact, foot_x, min_swing: float = 0.0, min_stance: float = 0.0
            ) -> list[FootStrides]:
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
    for i, k in enumerate(touchdown_indices(t, c, min_swing, min_stance)):
        out.append(FootStrides(start=t[k[:-1]], duration=np.diff(t[k]), length=np.diff(fx[k, i])))
    return out


def coefficient_of_variation(values: Iterable[float]) -> float | None:
    """CV = std / mean (Methods, "Stride Duration Variability"), std the population std (ddof = 0).

    Returns None for fewer than two values or a zero mean.  The sign follows the mean (stride
    lengths of a robot walking backwards give a negative CV).
    """
    v = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float)
    v = v.ravel()
    if v.size < 2:
        return None
    mean = v.mean()
    if mean == 0:
        return None
    return _finite_or_none(v.std() / mean)


def cv_stride_duration(t, contact, min_swing: float = 0.0, min_stance: float = 0.0
                       ) -> float | None:
    """CV of the stride duration pooled over all whole strides of all limbs in the episode.

    Paper (Methods): "The CV is calculated for all whole strides by all limbs".  None when fewer
    than two strides exist.
    """
    c = _as_contact(contact)
    fs = strides(t, c, np.zeros(c.shape, dtype=float), min_swing, min_stance)
    return coefficient_of_variation(np.concatenate([s.duration for s in fs]))


def cv_stride_length(t, contact, foot_x, min_swing: float = 0.0, min_stance: float = 0.0
                     ) -> float | None:
    """CV of the stride length (foot world x between touchdowns), pooled over all limbs' strides."""
    fs = strides(t, contact, foot_x, min_swing, min_stance)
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
    """Peak ground reaction force: max over samples and feet of the normal contact force (Methods).
    """
    f = np.asarray(fn, dtype=float)
    if f.size == 0:
        return None
    return _finite_or_none(f.max())


def mean_force_excess(fn, threshold: float = a1.PEAK_FORCE_THRESHOLD) -> float | None:
    """Mean over samples of sum_i max(0, F_i - threshold): the quantity the peak-force reward
    penalises.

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

    `dcm_offset` (N, 2) horizontal DCM offset (x, y) in metres, or None
    (metric unavailable -> None).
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

    `gaps` is a list of (x_start, x_end) in travel order; every gap of the course counts as
    encountered in one attempt, so gaps_total = len(gaps).  A gap is crossed when the base x passes
    (strictly exceeds) its far edge x_end at a sample before the fall.  `fell` is either a bool for
    the whole episode or a per-sample boolean array (N,) marking fallen samples: with an array, only
    samples before the first fallen one count; with a bool the fall time is unknown and every sample
    counts (a fallen robot does not advance, so the gaps whose x_end was passed are those crossed).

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
# falls

BASE_HEIGHT = "base_height"
TRUNK_CONTACT = "trunk_contact"


def find_fall(t, base_z, trunk_force=None, fall_height: float = a1.FALL_HEIGHT,
              trunk_threshold: float = a1.CONTACT_THRESHOLD) -> tuple[float, str] | None:
    """(time, cause) of the first fallen sample, or None: the base below `fall_height`
    (BASE_HEIGHT) or the trunk's normal contact force above `trunk_threshold` (TRUNK_CONTACT;
    not checked without `trunk_force` or with a negative threshold), the env's termination
    (paper Methods "Training ... Gap Crossing").  A sample where both hold counts as BASE_HEIGHT."""
    t = np.asarray(t, dtype=float).ravel()
    fallen = np.asarray(base_z, dtype=float).ravel() < fall_height
    trunk = np.zeros_like(fallen)
    if trunk_force is not None and trunk_threshold >= 0:
        trunk = np.asarray(trunk_force, dtype=float).ravel() > trunk_threshold
    first = np.flatnonzero(fallen | trunk)
    if not first.size:
        return None
    k = int(first[0])
    return float(t[k]), BASE_HEIGHT if fallen[k] else TRUNK_CONTACT


# --------------------------------------------------------------------------------------------------
# gait classification


# An oscillator sample is in a library gait when every leg's phase relative to FR lies within this
# many rad of the gait's; the patterns differ by at least pi/2 on some leg, so under pi/4 at most one
# gait fits.
OSCILLATOR_TOLERANCE = 0.5


def oscillator_gaits(theta, tolerance: float = OSCILLATOR_TOLERANCE) -> list[str]:
    """Per sample of the four oscillator phases `theta` (T x 4, legs FR, FL, RR, RL, rad): the
    library gait (gaits.GAIT_PHASES) whose pattern every leg's phase relative to FR lies within
    `tolerance` of, else OTHER.  What the CPG sets the legs to, whatever the feet then do: a
    coupled CPG that the drive overrides shows here (docs/training.md)."""
    theta = np.asarray(theta, dtype=float).reshape(-1, 4)
    rel = theta - theta[:, :1]
    out = np.full(len(theta), OTHER, dtype=object)
    for g, p in gaits.GAIT_PHASES.items():
        error = np.abs(np.angle(np.exp(1j * (rel - np.asarray(p)[None, :])))).max(axis=1)
        out[(error <= tolerance) & (out == OTHER)] = g
    return out.tolist()


def expected_relative_phases(gait: str) -> np.ndarray:
    """Touchdown phase of each leg within FR's cycle (fraction in [0, 1)) for a library gait.

    A leg with phase p_i (gaits.GAIT_PHASES) leads FR by p_i, so it touches down p_i / (2 pi) of a
    cycle earlier than FR: its relative touchdown phase in FR's cycle is (-p_i / (2 pi)) mod 1.
    """
    p = np.asarray(gaits.GAIT_PHASES[gait], dtype=float)
    return np.mod(-p / (2 * np.pi), 1.0)


def _circ_dist(a, b):
    d = np.abs(np.mod(np.asarray(a) - np.asarray(b), 1.0))
    return np.minimum(d, 1.0 - d)


def relative_touchdown_phases(
    t, contact, reference: int = REFERENCE_FOOT, min_swing: float = 0.0, min_stance: float = 0.0
) -> list[tuple[float, float, list[np.ndarray]]]:
    """Per whole stride [td_k, td_{k+1}) of the reference foot: (start, end, phases per foot).

    phases[i] holds the touchdown phases (t_td - td_k) / (td_{k+1} - td_k) in [0, 1) of foot i
    within the stride (empty when the foot did not touch down in it; the reference foot itself
    gives [0]).
    """
    t = np.asarray(t, dtype=float)
    tds = touchdowns(t, contact, min_swing, min_stance)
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


def circular_mean_phase(phases) -> tuple[float, float] | None:
    """(mean, concentration) of phases given as fractions of a cycle: the mean in [0, 1) and the
    mean resultant length in [0, 1] (1 when every phase is the same, about 0 when they spread over
    the whole cycle); None for no finite phase.  0.95 and 0.05 average to 0, not 0.5."""
    p = np.asarray(phases, dtype=float).ravel()
    p = p[np.isfinite(p)]
    if not len(p):
        return None
    z = np.exp(2j * np.pi * p).mean()
    return float(np.mod(np.angle(z) / (2 * np.pi), 1.0)), float(abs(z))


def circular_means(rows) -> dict:
    """`circular_mean_phase` of each column of `rows` (one row per sample, a column per foot):
    {"phases": [mean or None per column], "concentration": [...]}."""
    per_column = [circular_mean_phase(col) for col in np.asarray(rows, dtype=float).T]
    return {"phases": [None if c is None else c[0] for c in per_column],
            "concentration": [None if c is None else c[1] for c in per_column]}


def mean_touchdown_phases(strides_phases) -> dict | None:
    """Each foot's touchdown phase within the reference foot's strides, averaged over the strides
    (`circular_mean_phase` of each foot's first touchdown in each stride).  `strides_phases` are
    the phase lists of `relative_touchdown_phases`.  {"phases": [4 means], "concentration": [4],
    "strides": n}, or None without strides; a foot that never touched down gives None.  A trot
    reads [0, 0.5, 0.5, 0], a pronk [0, 0, 0, 0] (`expected_relative_phases`)."""
    firsts = [[p[0] if len(p) else np.nan for p in phases] for phases in strides_phases]
    return circular_means(firsts) | {"strides": len(firsts)} if firsts else None


@dataclass(frozen=True)
class StrideScores:
    """How well one stride [start, end) of the reference foot fits each library gait.

    score[g]: the largest phase error (fraction of the stride) of the four footfalls from gait g's
    pattern after the best common time shift, inf when a foot did not touch down in its window;
    irregular[g]: some foot touched down more than once in its window, or the stride of that foot
    around its matched touchdown is more than DEFAULT_PERIOD_RATIO times longer or shorter than the
    reference foot's (the feet are not stepping at one rhythm: a landing, a stumble, a switch).
    """

    start: float
    end: float
    score: dict
    irregular: dict


def _own_period(ti: np.ndarray, j: int) -> float | None:
    """The stride of a foot around its touchdown j: to the next touchdown, else from the previous.
    """
    if j + 1 < len(ti):
        return float(ti[j + 1] - ti[j])
    if j >= 1:
        return float(ti[j] - ti[j - 1])
    return None


def gait_scores(
    t, contact, reference: int = REFERENCE_FOOT, min_swing: float = 0.0, min_stance: float = 0.0,
    period_ratio: float = DEFAULT_PERIOD_RATIO,
) -> list[StrideScores]:
    """Per whole stride [t0, t1) of the reference foot (period T = t1 - t0), its fit to every gait.

    For gait g, foot i is expected to touch down at c_i = t0 + e_i T
    (e = `expected_relative_phases`; the reference foot at t0 itself).  Its window is the cycle
    centred there, [c_i - T/2, c_i + T/2), so a synchronous foot landing just before the reference
    foot is found as well as one landing just after.  The error d_i = (t_td - c_i) / T of the
    touchdown nearest c_i (d_ref = 0) is a phase error; the reference foot's own timing is no better
    a clock than any other foot's, so the score is the error left after the best common shift of all
    four footfalls, (max d - min d) / 2.
    A foot with more than one touchdown in its window, or whose own stride there is more than
    `period_ratio` times longer or shorter than T, makes the stride irregular for g.
    """
    t = np.asarray(t, dtype=float)
    tds = touchdowns(t, contact, min_swing, min_stance)
    ref = tds[reference]
    expected = {g: expected_relative_phases(g) for g in gaits.GAIT_PHASES}
    out = []
    for k in range(len(ref) - 1):
        t0, t1 = float(ref[k]), float(ref[k + 1])
        period = t1 - t0
        score, irregular = {}, {}
        for g, e in expected.items():
            d = [0.0]
            odd = False
            for i, ti in enumerate(tds):
                if i == reference:
                    continue
                c = t0 + e[i] * period
                inside = np.flatnonzero((ti >= c - 0.5 * period) & (ti < c + 0.5 * period))
                if len(inside) == 0:
                    d = None
                    break
                j = int(inside[np.argmin(np.abs(ti[inside] - c))])
                own = _own_period(ti, j)
                odd |= (len(inside) > 1 or own is None
                        or max(own, period) > period_ratio * min(own, period))
                d.append(float((ti[j] - c) / period))
            score[g] = math.inf if d is None else 0.5 * (max(d) - min(d))
            irregular[g] = odd
        out.append(StrideScores(t0, t1, score, irregular))
    return out


def label_stride(s: StrideScores, tolerance: float = DEFAULT_GAIT_TOLERANCE,
                 margin: float = DEFAULT_GAIT_MARGIN) -> str:
    """The gait of one scored stride: the best-fitting gait g when score[g] <= `tolerance`, the feet
    step at one rhythm (not irregular[g]), and every other gait scores at least `margin` worse;
    AMBIGUOUS when the best fit is within `tolerance` but not clear (the stride lies between two
    patterns, or a foot stepped twice or at another rhythm); OTHER when no gait is within
    `tolerance` (a foot skipped its step, or the footfalls are far from every pattern)."""
    ranked = sorted(s.score.items(), key=lambda kv: kv[1])
    best, best_score = ranked[0]
    if not best_score <= tolerance:
        return OTHER
    runner_up = ranked[1][1] if len(ranked) > 1 else math.inf
    if s.irregular[best] or runner_up - best_score < margin:
        return AMBIGUOUS
    return best


def classify_strides(
    t,
    contact,
    tolerance: float = DEFAULT_GAIT_TOLERANCE,
    reference: int = REFERENCE_FOOT,
    min_swing: float = 0.0,
    min_stance: float = 0.0,
    margin: float = DEFAULT_GAIT_MARGIN,
) -> list[tuple[float, str]]:
    """Gait label per whole stride of the reference foot (FR): list of (stride start time, label).

    Each stride is scored against every gait of gaits.GAIT_PHASES (`gait_scores`: every foot's
    touchdown nearest its expected phase, the phase errors left after the best common time shift)
    and labelled by `label_stride`: the gait, AMBIGUOUS or OTHER.  Touchdowns are debounced with
    `min_swing` and `min_stance` (`debounce_contact`).

    The library patterns are at least 1/8 cycle apart in this score (walk from trot or pace), so a
    stride half-way between two of them scores 1/16 on both and is ambiguous, never the wrong gait.
    """
    return [(s.start, label_stride(s, tolerance, margin))
            for s in gait_scores(t, contact, reference, min_swing, min_stance)]


def gait_transitions(strides_labels: Sequence[tuple[float, str]], min_strides: int = 2
                     ) -> list[dict]:
    """Gait transitions from per-stride labels: list of {"time", "from", "to"}.

    "other" and "ambiguous" strides are dropped first (they neither start nor break a gait).  A gait
    is established when its label persists for at least `min_strides` consecutive (non-"other")
    strides; the first established gait is the initial one, and every later run of a different label
    lasting at least `min_strides` strides is a transition from the current gait, timed at the start
    of its first stride.  Shorter runs are ignored (the current gait continues through them).
    """
    if min_strides < 1:
        raise ValueError("min_strides must be >= 1")
    kept = [(float(tm), lab) for tm, lab in strides_labels if lab not in NOT_A_GAIT]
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
    (N, 4, 3) world foot positions, m; dcm_offset (N, 2) horizontal DCM offset, m, or None;
    mass, kg; trunk_force (N,) the trunk's normal contact force, N, or None (not logged).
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
    trunk_force: np.ndarray | None = None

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
            trunk_force=cut(self.trunk_force),
        )


def episode_metrics(
    signals: EpisodeSignals,
    gaps: Sequence[tuple[float, float]] = (),
    fall_height: float = a1.FALL_HEIGHT,
    fell: bool = False,
    contact_threshold: float = a1.CONTACT_THRESHOLD,
    force_threshold: float = a1.PEAK_FORCE_THRESHOLD,
    gait_tolerance: float = DEFAULT_GAIT_TOLERANCE,
    min_strides: int = 2,
    min_swing: float = MIN_SWING_S,
    min_stance: float = MIN_STANCE_S,
    g: float = a1.GRAVITY,
    trunk_threshold: float = a1.CONTACT_THRESHOLD,
    fall_time: float | None = None,
    fall_cause: str | None = None,
) -> dict:
    """All metrics of one episode as a JSON-serialisable dict (plain floats / ints / lists / None).

    contact = contact_force > contact_threshold (N).  A fall ends the measurement: the first
    sample with base z < fall_height or (with `signals.trunk_force`) a trunk force above
    `trunk_threshold` (`find_fall`), or `fall_time` (s, with `fall_cause`) when the caller knows
    it (the env's termination), whichever comes first, is `fall_time_s` / `fall_cause`, and every
    metric is computed over the samples before it only.  `fell` (a bool without a time, e.g. a
    hardware log) marks a fall whose time is unknown: nothing is cut.  Undefined metrics are None
    (no NaN / inf).  Keys: cot, cv_stride_duration, cv_stride_length, mean_angular_velocity,
    peak_force_n, mean_force_excess_n (mean over samples of the summed excess over
    `force_threshold`), mean_abs_dcm_offset_y, gaps_total, gaps_crossed, success_rate,
    gait_per_stride (labels of FR's whole strides), transitions ([{time, from, to}]), distance_m,
    mean_forward_speed_mps, min_base_height_m, fell, fall_time_s, fall_cause, duration_s (the
    measured time).  Strides use the debounce `min_swing`, `min_stance` (this project's
    MIN_SWING_S, MIN_STANCE_S by default).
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
    fall = find_fall(t, base[:, 2], s.trunk_force, fall_height, trunk_threshold) if n else None
    if fall_time is not None and (fall is None or fall_time < fall[0]):
        fall = (float(fall_time), fall_cause)
    if fall is not None:
        s = s.window(-math.inf, fall[0])
        t, n = np.asarray(s.t, dtype=float).ravel(), len(s.t)
        base, fn = _as_2d(s.base_pos, 3, "base_pos"), _as_2d(s.contact_force, 4, "contact_force")
        feet = np.asarray(s.foot_pos, dtype=float)
    contact = fn > contact_threshold
    bx, bz = base[:, 0], base[:, 2]

    duration = float(t[-1] - t[0]) if n else 0.0
    distance = float(bx[-1] - bx[0]) if n else 0.0

    labels = (classify_strides(t, contact, gait_tolerance, REFERENCE_FOOT, min_swing, min_stance)
              if n else [])
    gap = gap_success(bx, False, gaps)

    return {
        "cot": cost_of_transport(s.joint_torque, s.joint_vel, t, bx, s.mass, g) if n else None,
        "cv_stride_duration": cv_stride_duration(t, contact, min_swing, min_stance) if n else None,
        "cv_stride_length": (cv_stride_length(t, contact, feet[:, :, 0], min_swing, min_stance)
                             if n else None),
        "mean_angular_velocity": mean_body_angular_velocity(s.base_ang_vel),
        "peak_force_n": peak_force(fn),
        "mean_force_excess_n": mean_force_excess(fn, force_threshold),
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
        "fell": bool(fell) or fall is not None,
        "fall_time_s": None if fall is None else fall[0],
        "fall_cause": None if fall is None else fall[1],
        "duration_s": _finite_or_none(duration),
    }
