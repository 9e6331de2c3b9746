"""ContactSensor on the real plant: a standing robot's feet carry its weight."""

import numpy as np
from pydrake.systems.analysis import Simulator

from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.systems.contact_sensor import readings


def test_standing_feet_carry_the_weight(standing_scenario):
    d = build_locomotion_diagram(standing_scenario)
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    forces = d.port("contact_forces").Eval(context)
    weight = d.plant.CalcTotalMass(d.plant.CreateDefaultContext()) * 9.81
    assert abs(forces.sum() - weight) < 0.01 * weight, (forces, weight)
    assert np.all(forces > 15.0)  # all four feet loaded
    np.testing.assert_array_equal(d.port("foot_contact").Eval(context), np.ones(4))
    assert d.port("trunk_contact_force").Eval(context)[0] == 0.0
    cop = d.port("center_of_pressure").Eval(context)
    assert abs(cop[2]) < 0.003  # contact points on the ground plane
    assert cop[3] == forces.sum()
    com = d.port("com").Eval(context)
    np.testing.assert_allclose(cop[:2], com[:2], atol=0.01)  # statics: CoP under the CoM


def test_feet_in_the_air_read_zero(standing_scenario):
    d = build_locomotion_diagram(standing_scenario)
    context = d.diagram.CreateDefaultContext()
    x = d.initial_robot_state()
    x[6] += 0.2  # lift the whole robot 20 cm
    d.set_robot_state(context, x)
    simulator = Simulator(d.diagram, context)
    simulator.AdvanceTo(0.01)
    np.testing.assert_array_equal(d.port("contact_forces").Eval(simulator.get_context()),
                                  np.zeros(4))


def test_readings_by_hand():
    # Feet FR, FL loaded (10 N at x = 1, 30 N at x = 2), RR at 0.5 N (below 1 N), RL unloaded.
    forces = [10.0, 30.0, 0.5, 0.0, 7.0]
    moments = [[10.0, 1.0, 0.0], [60.0, -3.0, 0.3], [0.5, 0.5, 0.5], [0.0] * 3, [0.0] * 3]
    out = readings(forces, moments)
    assert out[:4] == forces[:4]
    assert out[4:8] == [1.0, 1.0, 0.0, 0.0]
    assert out[8] == 7.0  # the trunk
    np.testing.assert_allclose(out[9:13], [70.0 / 40.0, -2.0 / 40.0, 0.3 / 40.0, 40.0])
    assert readings([0.0] * 5, [[0.0] * 3] * 5)[9:13] == [0.0, 0.0, 0.0, 0.0]  # airborne
