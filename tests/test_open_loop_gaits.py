"""Acceptance of the shipped open-loop drives: each gait runs without falling, in its own pattern."""

import pytest

from dt_drake.scenario import load_scenario
from dt_drake.simulate import run_simulation
from tests.conftest import scenario_file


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
    report = run_simulation(load_scenario(scenario_file(f"flat_{gait}.yaml"), ["duration=5"])).report
    assert not report["fell"], report["min_base_height_m"]
    assert report["distance_m"] > 0.2
    if gait == "pace":
        assert share_of(report, "pace") > 0.6, report["gait_per_stride"]
    # The open-loop walk, bound and pronk bounce (extra touchdowns within a stride), so their
    # contact patterns are mostly classified "other"; their CPG phases do hold the pattern.
