"""Locomotion metrics on synthetic signals with known answers (pure numpy)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from dt_drake.core import a1, gaits
from dt_drake.analysis import metrics as m

DT = 0.001


def gait_contact(t, gait, freq=2.0, duty=0.6, phase0=0.05):
    """Contacts (N, 4) for a library gait: leg i leads FR by p_i, stance while its phase is < duty.

    Leg phase (fraction of a cycle) = freq t + p_i / 2 pi + phase0; touchdown when it wraps to 0.
    `gait` may be a name or, per sample, an (N, 4) array of phase vectors (for transitions).
    """
    p = np.asarray(gaits.GAIT_PHASES[gait]) if isinstance(gait, str) else np.asarray(gait)
    phase = np.mod(freq * np.asarray(t)[:, None] + p / (2 * np.pi) + phase0, 1.0)
    return phase < duty


# ----------------------------------------------------------------------------------------- CoT


def test_cot_constant_power_and_velocity():
    n = 1001
    t = np.arange(n) * DT
    tau = np.full((n, 12), 2.0) * np.where(np.arange(12) % 2, -1.0, 1.0)  # signs: |.| must be used
    qdot = np.full((n, 12), 3.0)
    base_x = 0.5 * t + 0.2  # 0.5 m/s
    # P = 12 * 2 * 3 = 72 W; m g v = 12 * 9.81 * 0.5 = 58.86
    assert m.cost_of_transport(tau, qdot, t, base_x, mass=12.0) == pytest.approx(
        72.0 / 58.86, rel=1e-12)
    assert m.cost_of_transport(tau, qdot, t, base_x, mass=12.0, g=10.0) == pytest.approx(
        1.2, rel=1e-12)


def test_cot_undefined_without_forward_progress():
    n = 100
    t = np.arange(n) * DT
    tau = np.ones((n, 12))
    assert m.cost_of_transport(tau, tau, t, np.zeros(n), mass=12.0) is None
    assert m.cost_of_transport(tau, tau, t, -0.3 * t, mass=12.0) is None
    assert m.cost_of_transport(tau[:1], tau[:1], t[:1], np.zeros(1), mass=12.0) is None


# ----------------------------------------------------------------------------------------- CV


def test_coefficient_of_variation_population_std():
    # mean 2.5, population std sqrt(1.25)
    assert m.coefficient_of_variation([1.0, 2.0, 3.0, 4.0]) == pytest.approx(math.sqrt(1.25) / 2.5)
    assert m.coefficient_of_variation([0.5, 0.5, 0.5]) == 0.0
    assert m.coefficient_of_variation([0.4]) is None
    assert m.coefficient_of_variation([]) is None
    assert m.coefficient_of_variation([-1.0, 1.0]) is None  # zero mean


def square_wave(n, period, duty, first_td):
    """Contact (n,) True for `duty` samples of every `period`, touchdowns at first_td + j period."""
    k = np.arange(n)
    return ((k - first_td) % period < duty) & (k >= first_td)


def test_strides_from_square_wave():
    n = 2400
    t = np.arange(n) * DT
    contact = np.zeros((n, 4), dtype=bool)
    contact[:, 0] = square_wave(n, 400, 240, 100)  # touchdowns 100, 500, ..., 2100:
                                                   # 5 strides of 0.4 s
    contact[:, 1] = square_wave(n, 600, 300, 100)  # 100, 700, 1300, 1900: 3 strides of 0.6 s
    contact[:, 2] = True  # in contact from the first sample: no touchdown, no stride
    contact[:, 3] = square_wave(n, 400, 240, 300)
    contact[:, 3] |= np.arange(n) < 50  # in contact at sample 0, lifts at 50: not a touchdown
    foot_x = np.stack([0.8 * t, 0.8 * t + 0.1, 0.8 * t, 0.8 * t - 0.3], axis=1)

    td = m.touchdowns(t, contact)
    np.testing.assert_allclose(td[0], [0.1, 0.5, 0.9, 1.3, 1.7, 2.1])
    np.testing.assert_allclose(td[1], [0.1, 0.7, 1.3, 1.9])
    assert len(td[2]) == 0
    np.testing.assert_allclose(td[3], [0.3, 0.7, 1.1, 1.5, 1.9, 2.3])

    fs = m.strides(t, contact, foot_x)
    np.testing.assert_allclose(fs[0].duration, [0.4] * 5)
    np.testing.assert_allclose(fs[0].length, [0.32] * 5)  # 0.8 m/s * 0.4 s
    np.testing.assert_allclose(fs[0].start, [0.1, 0.5, 0.9, 1.3, 1.7])
    np.testing.assert_allclose(fs[1].duration, [0.6] * 3)
    np.testing.assert_allclose(fs[1].length, [0.48] * 3)
    assert len(fs[2].duration) == 0
    np.testing.assert_allclose(fs[3].duration, [0.4] * 5)

    # pooled over limbs: 10 strides of 0.4 s and 3 of 0.6 s
    durs = [0.4] * 10 + [0.6] * 3
    mean = sum(durs) / 13  # 5.8 / 13
    std = math.sqrt(sum((d - mean) ** 2 for d in durs) / 13)
    assert m.cv_stride_duration(t, contact) == pytest.approx(std / mean, rel=1e-9)
    lens = [0.32] * 10 + [0.48] * 3
    mean_l = sum(lens) / 13
    std_l = math.sqrt(sum((x - mean_l) ** 2 for x in lens) / 13)
    assert m.cv_stride_length(t, contact, foot_x) == pytest.approx(std_l / mean_l, rel=1e-9)
    # a single limb with identical strides has zero variability
    assert m.cv_stride_duration(t, contact[:, :1]) == pytest.approx(0.0, abs=1e-9)


def test_touchdown_debounce():
    n = 1000
    t = np.arange(n) * DT
    c = square_wave(n, 400, 240, 100)
    c[105:110] = False  # 5 ms bounce after the touchdown at 100
    contact = np.stack([c, c, c, c], axis=1)
    np.testing.assert_allclose(m.touchdowns(t, contact)[0], [0.1, 0.11, 0.5, 0.9])
    np.testing.assert_allclose(m.touchdowns(t, contact, min_swing=0.02)[0], [0.1, 0.5, 0.9])


def test_debounce_fills_bounces_then_drops_scuffs():
    n = 1000
    t = np.arange(n) * 0.01  # 100 Hz, as the reports log
    c = np.zeros(n, dtype=bool)
    c[100:130] = True
    c[130:133] = False  # 30 ms bounce: filled (3 samples at 100 Hz)
    c[133:160] = True
    c[200:202] = True  # 20 ms scuff in swing: dropped (2 samples)
    c[250:300] = True  # a stance, then a 50 ms lift: a real (short) swing, not filled
    c[305:340] = True
    out = m.debounce_contact(t, c[:, None], m.MIN_SWING_S, m.MIN_STANCE_S)[:, 0]
    assert out[130:133].all() and not out[200:202].any() and not out[300:305].any()
    np.testing.assert_allclose(m.touchdowns(t, c[:, None], m.MIN_SWING_S, m.MIN_STANCE_S)[0],
                               [1.0, 2.5, 3.05])
    np.testing.assert_allclose(m.touchdowns(t, c[:, None])[0], [1.0, 1.33, 2.0, 2.5, 3.05])
    # at 100 Hz a 4-sample (40 ms) lift is a swing and a 3-sample (30 ms) contact a stance, wherever
    # they fall (the constants lie between sample multiples: float rounding of t does not decide)
    for start in range(400, 900, 37):
        c4 = np.zeros(n, dtype=bool)
        c4[start - 40:start] = True
        c4[start + 4:start + 7] = True
        np.testing.assert_allclose(m.touchdowns(t, c4[:, None], m.MIN_SWING_S, m.MIN_STANCE_S)[0],
                                   [t[start - 40], t[start + 4]])
    # no debounce: unchanged; a foot in contact from the first sample keeps its (short) contact
    np.testing.assert_array_equal(m.debounce_contact(t, c[:, None])[:, 0], c)
    c2 = np.zeros(n, dtype=bool)
    c2[:2] = True
    c2[500:501] = True
    out2 = m.debounce_contact(t, c2[:, None], m.MIN_SWING_S, m.MIN_STANCE_S)[:, 0]
    assert out2[:2].all() and not out2[500]


def test_no_strides_gives_none():
    t = np.arange(10) * DT
    contact = np.zeros((10, 4), dtype=bool)
    assert m.cv_stride_duration(t, contact) is None
    assert m.cv_stride_length(t, contact, np.zeros((10, 4))) is None


# ------------------------------------------------------------------------ smoothness, forces, DCM


def test_mean_body_angular_velocity_formula():
    omega = np.array([[1.0, -2.0, 3.0], [0.0, 0.0, -3.0]])
    assert m.mean_body_angular_velocity(omega) == pytest.approx(9.0 / 6.0)
    assert m.mean_body_angular_velocity(np.zeros((0, 3))) is None


def test_peak_force_and_excess():
    fn = np.array([[100.0, 200.0, 0.0, 0.0], [250.0, 190.0, 181.0, 0.0]])
    assert m.peak_force(fn) == 250.0
    # sample 0: 20; sample 1: 70 + 10 + 1 = 81; mean 50.5
    assert m.mean_force_excess(fn) == pytest.approx(50.5)
    assert m.mean_force_excess(fn, threshold=240.0) == pytest.approx(5.0)
    assert m.mean_force_excess(fn, threshold=300.0) == 0.0


def test_mean_abs_dcm_offset_y():
    assert m.mean_abs_dcm_offset_y(np.array([[0.1, -0.2], [5.0, 0.4]])) == pytest.approx(0.3)
    assert m.mean_abs_dcm_offset_y(None) is None


# ---------------------------------------------------------------------------------------- gaps

GAPS4 = [(1.0, 1.17), (1.31, 1.5), (1.64, 1.8), (1.94, 2.12)]


def test_gap_success_falls_into_gap_2_of_4():
    x = np.linspace(0.0, 1.4, 200)  # stops inside gap 2
    r = m.gap_success(x, True, GAPS4)
    assert r == {"gaps_total": 4, "gaps_crossed": 1, "success_rate": 0.25}


def test_gap_success_full_run_and_fall_in_gap_1():
    full = m.gap_success(np.linspace(0.0, 2.5, 300), False, GAPS4)
    assert full == {"gaps_total": 4, "gaps_crossed": 4, "success_rate": 1.0}
    first = m.gap_success(np.linspace(0.0, 1.1, 300), True, GAPS4)
    assert first == {"gaps_total": 4, "gaps_crossed": 0, "success_rate": 0.0}
    # stopping on the platform before the gaps (no fall) crosses none
    assert m.gap_success(np.linspace(0.0, 0.9, 50), False, GAPS4)["success_rate"] == 0.0
    assert m.gap_success(np.linspace(0.0, 2.5, 30), False, [])["success_rate"] is None


def test_gap_success_ignores_motion_after_a_per_sample_fall():
    x = np.linspace(0.0, 2.0, 201)
    fallen = x > 1.4  # fell in gap 2, then the base slid on past gap 3's far edge
    assert m.gap_success(x, fallen, GAPS4)["gaps_crossed"] == 1
    assert m.gap_success(x, True, GAPS4)["gaps_crossed"] == 3


# ------------------------------------------------------------------------------- classification


def test_expected_relative_phases_follow_the_library():
    np.testing.assert_allclose(m.expected_relative_phases("trot"), [0.0, 0.5, 0.5, 0.0])
    # lateral-sequence walk: FR 0, RL 1/4, FL 1/2, RR 3/4
    np.testing.assert_allclose(m.expected_relative_phases("walk"), [0.0, 0.5, 0.75, 0.25])
    np.testing.assert_allclose(m.expected_relative_phases("bound"), [0.0, 0.0, 0.5, 0.5])


def test_circular_mean_phase_wraps_and_measures_spread():
    mean, conc = m.circular_mean_phase([0.95, 0.05])
    assert min(mean, 1.0 - mean) == pytest.approx(0.0, abs=1e-12)  # not 0.5
    assert conc == pytest.approx(np.cos(0.1 * np.pi))
    mean, conc = m.circular_mean_phase([0.2, 0.3, np.nan])
    assert mean == pytest.approx(0.25) and conc == pytest.approx(np.cos(0.1 * np.pi))
    assert m.circular_mean_phase([0.0, 0.25, 0.5, 0.75])[1] == pytest.approx(0.0, abs=1e-12)
    assert m.circular_mean_phase([np.nan]) is None


@pytest.mark.parametrize("gait", ["walk", "trot", "bound", "pronk"])
def test_mean_touchdown_phases_read_the_library_pattern(gait):
    t = np.arange(int(3.0 / DT)) * DT
    out = m.mean_touchdown_phases(
        p for _, _, p in m.relative_touchdown_phases(t, gait_contact(t, gait, freq=2.0, duty=0.5)))
    assert out["strides"] == 5
    err = m._circ_dist(out["phases"], m.expected_relative_phases(gait))
    assert np.all(err <= DT * 2.0 + 1e-9)  # within the 10 ms sampling of a 0.5 s stride
    assert min(out["concentration"]) == pytest.approx(1.0)
    assert m.mean_touchdown_phases([]) is None


@pytest.mark.parametrize(
    "gait,duty", [("walk", 0.75), ("trot", 0.6), ("pace", 0.55), ("bound", 0.5), ("pronk", 0.5)]
)
def test_classifier_on_every_library_gait(gait, duty):
    t = np.arange(int(3.0 / DT)) * DT
    contact = gait_contact(t, gait, freq=2.0, duty=duty)
    labels = m.classify_strides(t, contact)
    assert len(labels) == 5  # 6 FR touchdowns in 3 s at 2 Hz -> 5 whole strides
    assert [lab for _, lab in labels] == [gait] * 5
    np.testing.assert_allclose([tm for tm, _ in labels], 0.475 + 0.5 * np.arange(5), atol=DT)
    assert m.gait_transitions(labels) == []


def test_classifier_rejects_off_pattern_and_airborne_feet():
    t = np.arange(int(3.0 / DT)) * DT
    # FL a quarter cycle early on the trot (at 1/4 of FR's cycle): no pattern is within 0.1 cycle
    # of it after the best common shift -> "other"
    p = np.array(gaits.GAIT_PHASES["trot"]) + np.array([0, 0.5 * np.pi, 0, 0])
    labels = m.classify_strides(t, gait_contact(t, p))
    assert {lab for _, lab in labels} == {m.OTHER} and len(labels) == 5
    # a tolerance wide enough accepts it (the nearest pattern wins: trot and walk both score 1/8,
    # so even then it is ambiguous rather than either)
    wide = m.classify_strides(t, gait_contact(t, p), tolerance=0.13)
    assert {lab for _, lab in wide} == {m.AMBIGUOUS}
    # RL never touches down (held in the air)
    contact = gait_contact(t, "trot")
    contact[:, 3] = False
    assert {lab for _, lab in m.classify_strides(t, contact)} == {m.OTHER}
    # RL held in stance the whole time: no touchdown either
    contact[:, 3] = True
    assert {lab for _, lab in m.classify_strides(t, contact)} == {m.OTHER}


def test_classifier_half_way_between_trot_and_walk_is_ambiguous():
    t = np.arange(int(3.0 / DT)) * DT
    # hind pair 1/8 cycle later than the trot: RR at 0.625, RL at 0.125 of FR's cycle, exactly
    # between trot (0.5, 0) and the lateral-sequence walk (0.75, 0.25)
    p = np.array(gaits.GAIT_PHASES["trot"]) - 2 * np.pi * np.array([0, 0, 0.125, 0.125])
    scores = m.gait_scores(t, gait_contact(t, p))
    assert len(scores) == 5
    for s in scores:
        assert s.score["trot"] == pytest.approx(0.0625, abs=2e-3)
        assert s.score["walk"] == pytest.approx(0.0625, abs=2e-3)
    assert {lab for _, lab in m.classify_strides(t, gait_contact(t, p))} == {m.AMBIGUOUS}
    # 3/16 later (closer to the walk by 1/16 of a cycle on each hind foot): the walk, clearly
    p = np.array(gaits.GAIT_PHASES["trot"]) - 2 * np.pi * np.array([0, 0, 0.1875, 0.1875])
    assert [lab for _, lab in m.classify_strides(t, gait_contact(t, p))] == ["walk"] * 5
    # 1/16 later: still a trot
    p = np.array(gaits.GAIT_PHASES["trot"]) - 2 * np.pi * np.array([0, 0, 0.0625, 0.0625])
    assert [lab for _, lab in m.classify_strides(t, gait_contact(t, p))] == ["trot"] * 5


def test_classifier_scores_after_the_best_common_shift():
    t = np.arange(int(3.0 / DT)) * DT
    # The committed trot policy's footfalls: FL about 0.1 cycle late on its diagonal partner RR,
    # RL 0.05 late on FR.  Against FR alone FL is 0.1 off; after the common shift 0.05.
    lag = np.array([0.0, 0.10, 0.03, 0.05])
    p = np.array(gaits.GAIT_PHASES["trot"]) - 2 * np.pi * lag
    scores = m.gait_scores(t, gait_contact(t, p))
    for s in scores:
        assert s.score["trot"] == pytest.approx(0.05, abs=2e-3)
        assert s.score["walk"] > 0.1 and s.score["pace"] > 0.2
    assert [lab for _, lab in m.classify_strides(t, gait_contact(t, p))] == ["trot"] * 5


def test_classifier_finds_synchronous_feet_landing_before_the_reference():
    t = np.arange(int(3.0 / DT)) * DT
    # bound: FL lands 0.04 cycle BEFORE FR every stride, so no FL touchdown falls inside FR's
    # stride [td_k, td_k+1) at 0.96 of the previous one -- found in the window centred on FR's
    p = np.array(gaits.GAIT_PHASES["bound"]) + 2 * np.pi * np.array([0, 0.04, 0, 0])
    labels = m.classify_strides(t, gait_contact(t, p, duty=0.4))
    assert [lab for _, lab in labels] == ["bound"] * 5


def test_classifier_extra_touchdown_is_ambiguous():
    t = np.arange(int(3.0 / DT)) * DT
    contact = gait_contact(t, "trot", duty=0.6)
    # RR re-steps once mid-stance (a 60 ms lift, longer than any debounce) in FR's stride 3
    first = np.flatnonzero(~contact[:-1, 2] & contact[1:, 2]) + 1
    k = first[3] + 80
    contact[k:k + 60, 2] = False
    labels = [lab for _, lab in m.classify_strides(t, contact, min_swing=m.MIN_SWING_S)]
    assert labels.count(m.AMBIGUOUS) >= 1 and labels.count("trot") >= 3
    assert set(labels) <= {"trot", m.AMBIGUOUS}
    # ambiguous strides neither start nor break a gait
    assert m.gait_transitions(list(zip(range(len(labels)), labels))) == []


def test_classifier_tolerates_jitter_within_tolerance():
    t = np.arange(int(3.0 / DT)) * DT
    p = np.array(gaits.GAIT_PHASES["pronk"]) + 2 * np.pi * np.array([0.0, 0.05, -0.05, 0.08])
    labels = m.classify_strides(t, gait_contact(t, p, duty=0.5))
    assert [lab for _, lab in labels] == ["pronk"] * len(labels) and len(labels) == 5


def contact_from_touchdowns(t, touchdowns_per_foot, stance=0.2):
    """(N, 4) contact: each foot down from each of its touchdown times for `stance` s."""
    c = np.zeros((len(t), len(touchdowns_per_foot)), dtype=bool)
    for i, tds in enumerate(touchdowns_per_foot):
        for td in tds:
            c[(t >= td - 1e-9) & (t < td + stance - 1e-9), i] = True
    return c


def test_a_landing_is_not_a_pronk():
    # The hardware trot's start (measured, tests/hardware): the robot settles on all four feet at
    # once, then the feet start the trot at their own times; FR's first "stride" is 0.58 s long,
    # FL's 0.35 s.  All four touched down together, but not at one rhythm: ambiguous, not pronk.
    t = np.arange(0, 3.0, 0.01)
    trot = 0.62 + 0.4 * np.arange(6)
    tds = [np.r_[0.04, trot], np.r_[0.04, 0.39, trot + 0.2],
           np.r_[0.05, 0.42, trot + 0.2], np.r_[0.05, trot]]
    contact = contact_from_touchdowns(t, tds, stance=0.2)
    labels = [lab for _, lab in m.classify_strides(t, contact, min_swing=m.MIN_SWING_S,
                                                   min_stance=m.MIN_STANCE_S)]
    assert labels[0] == m.AMBIGUOUS
    assert labels[1:] == ["trot"] * (len(labels) - 1) and len(labels) >= 5
    # the trained trot's stride-to-stride variation (0.24 / 0.32 s, a ratio of 1.33) is a rhythm
    fr = np.cumsum([0.1, 0.24, 0.32, 0.24, 0.32, 0.24, 0.32, 0.24])
    other = fr[:-1] + np.diff(fr) / 2
    contact = contact_from_touchdowns(t, [fr, other, other, fr], stance=0.1)
    assert [lab for _, lab in m.classify_strides(t, contact)] == ["trot"] * (len(fr) - 1)


def test_transition_trot_to_pronk():
    t = np.arange(int(6.0 / DT)) * DT
    t_switch = 3.0
    phases = np.where(
        (t < t_switch)[:, None], np.array(gaits.GAIT_PHASES["trot"]),
        np.array(gaits.GAIT_PHASES["pronk"])
    )
    contact = gait_contact(t, phases, duty=0.5)
    labels = m.classify_strides(t, contact)
    trans = m.gait_transitions(labels)
    assert len(trans) == 1
    assert trans[0]["from"] == "trot" and trans[0]["to"] == "pronk"
    assert abs(trans[0]["time"] - t_switch) <= 0.5  # within one stride (2 Hz)
    seq = [lab for _, lab in labels if lab != m.OTHER]
    assert seq[0] == "trot" and seq[-1] == "pronk"


def test_gait_transitions_persistence_and_other():
    lab = ["trot", "trot", "pronk", "trot", "other", "trot", "pronk", "other", "pronk", "pronk",
           "bound"]
    seq = [(0.5 * k, x) for k, x in enumerate(lab)]
    # the single pronk at 1.0 is ignored; "other" at 3.5 does not break the pronk run 3.0, 4.0, 4.5
    assert m.gait_transitions(seq) == [{"time": 3.0, "from": "trot", "to": "pronk"}]
    assert m.gait_transitions(seq, min_strides=1) == [
        {"time": 1.0, "from": "trot", "to": "pronk"},
        {"time": 1.5, "from": "pronk", "to": "trot"},
        {"time": 3.0, "from": "trot", "to": "pronk"},
        {"time": 5.0, "from": "pronk", "to": "bound"},
    ]
    assert m.gait_transitions(seq, min_strides=4) == []
    assert m.gait_transitions([]) == []


# ---------------------------------------------------------------------------------- one episode

KEYS = {
    "cot", "cv_stride_duration", "cv_stride_length", "mean_angular_velocity", "peak_force_n",
    "mean_force_excess_n", "mean_abs_dcm_offset_y", "gaps_total", "gaps_crossed", "success_rate",
    "gait_per_stride", "transitions", "distance_m", "mean_forward_speed_mps", "min_base_height_m",
    "fell", "fall_time_s", "fall_cause", "duration_s",
}


def synthetic_episode(n=3000, speed=0.5, dcm=True):
    t = np.arange(n) * DT
    contact = gait_contact(t, "trot", duty=0.5)
    base = np.stack([speed * t, np.zeros(n), np.full(n, 0.28)], axis=1)
    foot = np.zeros((n, 4, 3))
    foot[:, :, 0] = speed * t[:, None]
    return m.EpisodeSignals(
        t=t,
        base_pos=base,
        base_ang_vel=np.tile([0.1, -0.2, 0.3], (n, 1)),
        joint_torque=np.full((n, 12), 2.0),
        joint_vel=np.full((n, 12), 3.0),
        contact_force=np.where(contact, 200.0, 0.0),
        foot_pos=foot,
        dcm_offset=np.tile([0.0, -0.02], (n, 1)) if dcm else None,
        mass=12.0,
    )


def test_episode_metrics_values_and_json():
    sig = synthetic_episode()
    out = m.episode_metrics(sig, gaps=[(0.4, 0.55), (1.2, 1.4), (2.0, 2.2)])
    assert set(out) == KEYS
    json.dumps(out, allow_nan=False)
    duration = 2.999
    assert out["duration_s"] == pytest.approx(duration)
    assert out["distance_m"] == pytest.approx(0.5 * duration)
    assert out["mean_forward_speed_mps"] == pytest.approx(0.5)
    assert out["cot"] == pytest.approx(72.0 / (12.0 * 9.81 * 0.5))
    assert out["mean_angular_velocity"] == pytest.approx(0.2)
    assert out["peak_force_n"] == 200.0
    assert out["mean_force_excess_n"] == pytest.approx(20.0 * 2)  # two feet in stance at any time
    assert out["mean_abs_dcm_offset_y"] == pytest.approx(0.02)
    assert out["cv_stride_duration"] == pytest.approx(0.0, abs=1e-9)
    assert out["cv_stride_length"] == pytest.approx(0.0, abs=1e-9)
    assert out["gait_per_stride"] == ["trot"] * 5
    assert out["transitions"] == []
    assert (out["gaps_total"], out["gaps_crossed"], out["success_rate"]) == (3, 2, 2 / 3)
    assert out["fell"] is False and out["min_base_height_m"] == pytest.approx(0.28)
    for k, v in out.items():
        assert v is None or type(v) in (float, int, bool, list), (k, type(v))


def test_episode_metrics_fall_and_degenerate_cases():
    sig = synthetic_episode(dcm=False)
    sig.base_pos[2000:, 2] = 0.1  # below a1.FALL_HEIGHT from t = 2 s (x = 1.0)
    out = m.episode_metrics(sig, gaps=[(0.4, 0.55), (1.2, 1.4)])
    assert out["fell"] is True and (out["fall_time_s"], out["fall_cause"]) == (2.0, "base_height")
    # the measurement stops there: the samples before the fall only
    assert out["min_base_height_m"] == pytest.approx(0.28)
    assert out["duration_s"] == pytest.approx(1.999) and out["distance_m"] == pytest.approx(0.9995)
    assert out["gaps_crossed"] == 1 and out["success_rate"] == 0.5
    assert out["mean_abs_dcm_offset_y"] is None
    legacy = m.episode_metrics(synthetic_episode(), fell=True)  # a fall at an unknown time
    assert legacy["fell"] is True and legacy["fall_time_s"] is None
    assert legacy["duration_s"] == pytest.approx(2.999)

    # standing still with no contact changes: undefined metrics are None, still valid JSON
    still = synthetic_episode(n=50, speed=0.0)
    still.contact_force[:] = 100.0
    out = m.episode_metrics(still)
    json.dumps(out, allow_nan=False)
    for k in ("cot", "cv_stride_duration", "cv_stride_length", "success_rate"):
        assert out[k] is None
    assert (out["gait_per_stride"] == [] and out["gaps_total"] == 0
            and out["mean_force_excess_n"] == 0.0)


def test_a_trunk_contact_ends_the_measurement_of_cot_and_strides():
    sig = synthetic_episode(dcm=False)
    before = m.episode_metrics(sig.window(0.0, 2.0))
    sig.trunk_force = np.where(sig.t >= 2.0, 50.0, 0.0)
    sig.joint_torque[2000:] = 40.0  # thrashing on the ground: would raise the CoT twentyfold
    sig.contact_force[2000:] = 500.0
    out = m.episode_metrics(sig)
    assert (out["fall_time_s"], out["fall_cause"]) == (2.0, "trunk_contact")
    for key in ("cot", "gait_per_stride", "cv_stride_duration", "peak_force_n", "duration_s"):
        assert out[key] == before[key], key
    assert m.find_fall(sig.t, sig.base_pos[:, 2], sig.trunk_force, trunk_threshold=-1) is None
    # a fall the caller knows (the env's termination) cuts there when it comes first
    known = m.episode_metrics(sig, fall_time=1.5, fall_cause="base_height")
    assert (known["fall_time_s"], known["fall_cause"]) == (1.5, "base_height")
    assert known["gait_per_stride"] == ["trot"] * 2


def test_episode_window():
    sig = synthetic_episode()
    w = sig.window(1.0, 2.0)
    assert len(w.t) == 1000 and w.t[0] == pytest.approx(1.0) and w.dcm_offset.shape == (1000, 2)
    out = m.episode_metrics(w)
    # FR touches down at 0.475 + 0.5 k: inside [1, 2) at 1.475 and 1.975 -> one whole stride
    assert out["gait_per_stride"] == ["trot"]
    assert out["duration_s"] == pytest.approx(0.999)


def test_oscillator_gaits_name_the_pattern_the_phases_hold_within_the_tolerance():
    rng = np.random.default_rng(0)
    base = rng.uniform(0, 2 * np.pi, size=(6, 1))  # any phase of FR: only the offsets count
    trot = base + np.array([0.0, np.pi, np.pi, 0.0])
    walk = base + np.array([0.0, np.pi, np.pi / 2, 3 * np.pi / 2])
    assert m.oscillator_gaits(np.remainder(trot, 2 * np.pi)) == ["trot"] * 6
    assert m.oscillator_gaits(walk + 2 * np.pi) == ["walk"] * 6  # phases wrap
    # FL 0.45 rad off the trot's, the worst leg: trot; 0.55 rad off: no gait (nor pace or bound)
    near, far = trot.copy(), trot.copy()
    near[:, 1] += 0.45
    far[:, 1] -= 0.55
    assert m.oscillator_gaits(near) == ["trot"] * 6
    assert m.oscillator_gaits(far) == [m.OTHER] * 6
    # pronk, bound and pace, and halfway between trot and pronk (every offset pi/2 off both)
    rows = np.array([[1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0 + np.pi, 1.0 + np.pi],
                     [0.0, np.pi, 0.0, np.pi], [0.0, np.pi / 2, np.pi / 2, 0.0]])
    assert m.oscillator_gaits(rows) == ["pronk", "bound", "pace", m.OTHER]
    assert m.oscillator_gaits(far, tolerance=0.6) == ["trot"] * 6
