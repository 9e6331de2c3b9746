"""Adds the senses to a locomotion diagram: contact, LIPM/DCM and the exteroceptive gap features."""

from __future__ import annotations

from dt_drake.systems.contact_sensor import ContactSensor
from dt_drake.systems.dcm_estimator import DcmEstimator
from dt_drake.systems.gap_sensor import GapSensor


def add_sensors(builder, plant, robot_state_port, terrain_map) -> dict:
    """Add ContactSensor, DcmEstimator and GapSensor; returns {port name: output port} to export.

    Every sensor output is computed only when something pulls it (loggers, the policy's
    observation at 100 Hz), never by the 1 kHz physics loop.
    """
    contact = builder.AddNamedSystem("contact_sensor", ContactSensor(plant))
    builder.Connect(plant.get_contact_results_output_port(), contact.GetInputPort("contact_results"))
    dcm = builder.AddNamedSystem("dcm_estimator", DcmEstimator(plant, terrain_map))
    builder.Connect(plant.get_state_output_port(), dcm.GetInputPort("plant_state"))
    builder.Connect(contact.GetOutputPort("center_of_pressure"),
                    dcm.GetInputPort("center_of_pressure"))
    gap = builder.AddNamedSystem("gap_sensor", GapSensor(terrain_map))
    builder.Connect(robot_state_port, gap.GetInputPort("robot_state"))
    ports = {}
    for system in (contact, dcm, gap):
        for i in range(system.num_output_ports()):
            port = system.get_output_port(i)
            ports[port.get_name()] = port
    return ports
