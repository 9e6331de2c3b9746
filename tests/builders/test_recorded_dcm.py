"""The DCM offset of recorded states matches what the DcmEstimator reported in the simulation."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dt_drake.core import kinematics, robot_state
from dt_drake.analysis import metrics
from dt_drake.builders.recorded_dcm import CenterOfMass, dcm_offsets
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import load_scenario
from tests.conftest import scenario_file


def test_replayed_dcm_offsets_match_the_estimator_on_a_trot():
    scenario = load_scenario(scenario_file("flat_trot.yaml"))
    d = build_locomotion_diagram(scenario, log_period=0.01,
                                 log_ports=["robot_state", "contact_forces", "dcm_offset", "com"])
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(2.0)
    logs = {name: logger.FindLog(simulator.get_context()).data().T
            for name, logger in d.extra["loggers"].items()}
    x = logs["robot_state"][1:]  # the first sample precedes the first step
    feet = np.stack([kinematics.feet_in_world(r[robot_state.POS], r[robot_state.QUAT],
                                              r[robot_state.JOINT_Q]) for r in x])
    com = CenterOfMass()
    # The CoM from the state alone is the estimator's, exactly.
    np.testing.assert_allclose(np.concatenate(com(x[50])), logs["com"][51], atol=1e-12)
    replayed = dcm_offsets(x, feet, logs["contact_forces"][1:], com=com)
    logged = logs["dcm_offset"][1:]
    # The CoP differs only by where a foot presses (sphere bottom vs contact point).
    assert np.median(np.abs(replayed - logged)) < 0.005
    assert metrics.mean_abs_dcm_offset_y(replayed) == pytest.approx(
        metrics.mean_abs_dcm_offset_y(logged), rel=0.1)


def test_airborne_offset_is_the_velocity_over_omega():
    x = robot_state.standing_state(0.5, np.zeros(12))
    x[robot_state.LIN_VEL] = (1.0, 0.2, 0.0)
    com = CenterOfMass()
    c, _ = com(x)
    offset = dcm_offsets(x[None], np.zeros((1, 4, 3)), np.zeros((1, 4)), com=com)[0]
    np.testing.assert_allclose(offset, np.array([1.0, 0.2]) / np.sqrt(9.81 / c[2]), rtol=1e-9)
