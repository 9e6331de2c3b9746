"""Acceptance of the shipped open-loop drives: each gait runs without falling, its oscillators hold
the pattern, and its footfalls follow it -- at least 80 % of the strides after the first second are
labelled with the gait by the stride classifier (dt_drake.analysis.metrics.classify_strides, as the
report's gait_per_stride).  The committed trot policy in the Diagram is held to the same bar, and
so are the fast pronk and the scripted trot -> pronk of the schedule."""

import dataclasses as dc

import numpy as np
import pytest

from dt_drake.core import a1
from dt_drake.analysis import metrics
from dt_drake.core.scenario import load_scenario
from dt_drake.diagrams.simulate import run_simulation
from tests.conftest import REPO, scenario_file

TROT_RUN = REPO / "models" / "policies" / "flat_trot"


def oscillator_stance_onset_errors(logs, gait, seconds=2.0):
    """Over the last `seconds`, per FR cycle: when each oscillator enters stance (sin theta turns
    from positive to not positive: the commanded touchdown), minus when the gait's pattern puts it,
    as a fraction of FR's cycle (legs FL, RR, RL).  A swing omega several times the stance omega
    makes theta_i - theta_FR breathe within a stride, so the phase differences themselves are no
    measure of the lock; the commanded touchdown times are."""
    t, theta = logs["t"], logs["cpg_state"][:, 8:12]
    s = np.sin(theta)
    onset = (s[:-1] > 0) & (s[1:] <= 0)
    onsets = [t[1:][onset[:, i]] for i in range(4)]
    expected = metrics.expected_relative_phases(gait)
    fr, errors = onsets[0], []
    for k in range(len(fr) - 1):
        if fr[k] < t[-1] - seconds:
            continue
        period = fr[k + 1] - fr[k]
        row = []
        for i in (1, 2, 3):
            c = fr[k] + expected[i] * period
            row.append((onsets[i][np.argmin(np.abs(onsets[i] - c))] - c) / period)
        errors.append(row)
    return np.asarray(errors)


def settled_labels(result, after=1.0):
    """Labels of FR's strides starting at or after `after` s, computed from the logs as the report
    does; they are the report's gait_per_stride, the strides before `after` left out."""
    logs = result.logs
    contact = logs["contact_forces"] > a1.CONTACT_THRESHOLD
    labelled = metrics.classify_strides(logs["t"], contact, min_swing=metrics.MIN_SWING_S,
                                        min_stance=metrics.MIN_STANCE_S)
    assert [lab for _, lab in labelled] == result.report["gait_per_stride"]
    return [lab for start, lab in labelled if start >= after]


def share_of(labels, gait):
    return labels.count(gait) / max(len(labels), 1)


def test_trot_walks_forward_ten_seconds():
    result = run_simulation(load_scenario(scenario_file("flat_trot.yaml"), ["duration=10"]))
    report = result.report
    assert not report["fell"]
    assert report["distance_m"] >= 1.5, report["distance_m"]
    assert report["min_base_height_m"] > 0.25
    labels = settled_labels(result)
    assert len(labels) >= 20 and share_of(labels, "trot") >= 0.8, labels


@pytest.mark.parametrize("gait", ["walk", "pace", "bound", "pronk"])
def test_other_gaits_step_in_their_pattern(gait):
    result = run_simulation(load_scenario(scenario_file(f"flat_{gait}.yaml"), ["duration=6"]))
    report = result.report
    assert report["gait"] == gait
    assert not report["fell"], report["min_base_height_m"]
    assert report["min_base_height_m"] > 0.22
    assert report["distance_m"] > 0.3, report["distance_m"]
    # the oscillators hold the pattern: they command each touchdown where the gait puts it (measured
    # within 0.03 of a cycle; the 100 Hz log resolves 0.05 of the bound's 5.25 Hz cycle)
    errors = oscillator_stance_onset_errors(result.logs, gait)
    assert len(errors) >= 4 and np.abs(errors).max() < 0.08, errors
    # and the feet follow it: strides after the first second carry the gait's label
    labels = settled_labels(result)
    assert len(labels) >= 8, labels
    assert share_of(labels, gait) >= 0.8, labels
    # no stride is given another library gait's name
    assert set(labels) <= {gait, *metrics.NOT_A_GAIT}, labels


def test_committed_trot_policy_trots_in_the_diagram():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), ["duration=5", f"policy={TROT_RUN}"])
    result = run_simulation(scenario)
    assert not result.report["fell"] and result.report["mean_forward_speed_mps"] > 1.0
    labels = settled_labels(result)
    assert len(labels) >= 12 and share_of(labels, "trot") >= 0.8, labels


def test_fast_pronk_runs_at_over_1_2_m_per_s():
    """diagrams/flat_pronk_fast.yaml for 4 s at 1 ms (its 10 s, 1.31 m/s, are in the file): no
    fall, over 1.2 m/s once under way, pronk strides."""
    result = run_simulation(load_scenario(scenario_file("flat_pronk_fast.yaml"), ["duration=4"]))
    assert not result.report["fell"] and result.report["physics_step_s"] == 0.001
    t, x = result.logs["t"], result.logs["robot_state"][:, 4]
    after = t >= 1.0
    speed = (x[after][-1] - x[after][0]) / (t[after][-1] - t[after][0])
    assert speed >= 1.2, speed
    labels = settled_labels(result)
    assert len(labels) >= 12 and share_of(labels, "pronk") >= 0.8, labels


def test_scheduled_trot_to_pronk_switches_the_gait():
    """diagrams/trot_to_pronk.yaml with its switch moved to 2.5 s, 6.5 s: it trots, switches, at
    least 80 % of the strides after the switch are pronk, and it does not fall; the report splits
    the transitions and Table 1 there (the full 10 s: in the file)."""
    scenario = load_scenario(scenario_file("trot_to_pronk.yaml"), ["duration=6.5"])
    scenario.schedule[0] = dc.replace(scenario.schedule[0], time=2.5)
    result = run_simulation(scenario)
    report = result.report
    assert not report["fell"]
    before = [lab for start, lab in zip_strides(result) if 1.0 <= start < 2.5]
    assert share_of(before, "trot") >= 0.8, before
    (change,) = report["schedule"]["changes"]
    assert change["time_s"] == pytest.approx(2.5) and change["coupling"] == ["pronk", 1.0]
    assert change["strides"] >= 18
    assert change["stride_labels"].get("pronk", 0) / change["strides"] >= 0.8, change
    (transition,) = change["transitions"]
    assert (transition["from"], transition["to"]) == ("trot", "pronk")
    assert transition["time"] < 2.5 + 1.0  # within a second of the switch
    table1 = report["schedule"]["table1"]
    assert table1["split_s"] == pytest.approx(2.5) and table1["before"]["strides"] >= 2
    assert table1["after"]["cot"] is not None and table1["after"]["strides"] == change["strides"]


def zip_strides(result):
    contact = result.logs["contact_forces"] > a1.CONTACT_THRESHOLD
    return metrics.classify_strides(result.logs["t"], contact, min_swing=metrics.MIN_SWING_S,
                                    min_stance=metrics.MIN_STANCE_S)
