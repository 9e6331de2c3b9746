"""DcmEstimator on the real plant: a robot standing still has no DCM offset."""

import numpy as np
from pydrake.systems.analysis import Simulator

from dt_drake.diagrams.locomotion import build_locomotion_diagram


def test_standing_still_has_near_zero_dcm_offset(standing_scenario):
    d = build_locomotion_diagram(standing_scenario)
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    offset = d.port("dcm_offset").Eval(context)
    assert np.abs(offset).max() < 0.02, offset
    com = d.port("com").Eval(context)
    # The CoP lies under the CoM when standing still (statics), within a centimetre.
    np.testing.assert_allclose(d.port("cop").Eval(context), com[:2], atol=0.01)
    np.testing.assert_allclose(com[3:], 0.0, atol=0.01)


def test_dcm_leads_the_com_when_moving(standing_scenario):
    d = build_locomotion_diagram(standing_scenario)
    context = d.diagram.CreateDefaultContext()
    x = d.initial_robot_state()
    x[22] = 0.5  # base moving forward at 0.5 m/s
    d.set_robot_state(context, x)
    com = d.port("com").Eval(context)
    dcm = d.port("dcm").Eval(context)
    ground_z = -0.0  # flat ground; the feet contact points are at the sphere bottoms
    assert dcm[0] > com[0]
    omega0 = np.sqrt(9.81 / (com[2] - ground_z))
    # Only the base moves: the CoM velocity is 0.5 m/s (the legs are carried along).
    np.testing.assert_allclose(dcm[0] - com[0], com[3] / omega0, rtol=0.05)
