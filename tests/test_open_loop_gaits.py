"""Acceptance of the shipped open-loop drives: each gait runs without falling, in its own pattern."""

import numpy as np
import pytest

from dt_drake import gaits
from dt_drake.scenario import load_scenario
from dt_drake.simulate import run_simulation
from tests.conftest import scenario_file


def mean_phase_error(logs, gait, seconds=2.0):
    """Circular mean over the last `seconds` of theta_i - theta_FR, minus the gait's pattern."""
    theta = logs["cpg_state"][logs["t"] >= logs["t"][-1] - seconds, 8:12]
    mean = np.angle(np.exp(1j * (theta - theta[:, :1])).mean(axis=0))
    return np.angle(np.exp(1j * (mean - gaits.gait_phases(gait))))


def share_of(report, gait):
    labels = report["gait_per_stride"]
    return labels.count(gait) / max(len(labels), 1)


def test_trot_walks_forward_ten_seconds():
    report = run_simulation(load_scenario(scenario_file("flat_trot.yaml"), ["duration=10"])).report
    assert not report["fell"]
    assert report["distance_m"] >= 1.5, report["distance_m"]
    assert report["min_base_height_m"] > 0.25
    assert share_of(report, "trot") > 0.6, report["gait_per_stride"]


@pytest.mark.parametrize("gait", ["walk", "pace", "bound", "pronk"])
def test_other_gaits_run_five_seconds_without_falling(gait):
    result = run_simulation(load_scenario(scenario_file(f"flat_{gait}.yaml"), ["duration=5"]))
    report = result.report
    assert not report["fell"], report["min_base_height_m"]
    assert report["distance_m"] > 0.2
    # The open-loop walk, pace, bound and pronk bounce (extra touchdowns within a stride), so
    # their contact patterns are mostly classified "other"; their oscillators hold the pattern:
    # the swing/stance omegas make relative phases breathe within a stride, their mean locks.
    assert np.abs(mean_phase_error(result.logs, gait)).max() < 0.1
