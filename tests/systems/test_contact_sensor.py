"""ContactSensor on the real plant: a standing robot's feet carry its weight."""

import numpy as np
from pydrake.systems.analysis import Simulator

from dt_drake.diagram import build_locomotion_diagram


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
    np.testing.assert_array_equal(d.port("contact_forces").Eval(simulator.get_context()), np.zeros(4))
