"""The senses of a Diagram: contact, LIPM/DCM and exteroceptive gap features on the true state
(`add_sensors`), and the robot's own view of itself -- LowState decoding and state estimation
(`add_state_estimation`, the bridge's and the simulation's), and in simulation the LowState the
robot would send (`add_estimated_state`)."""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder

from dt_drake.core.hardware_config import HardwareConfig, SimRobotConfig
from dt_drake.core.scenario import Scenario
from dt_drake.systems.contact_sensor import ContactSensor
from dt_drake.systems.dcm_estimator import DcmEstimator
from dt_drake.systems.gap_sensor import GapSensor
from dt_drake.systems.low_state_decoder import LowStateDecoder
from dt_drake.systems.low_state_sender import LowStateSender
from dt_drake.systems.state_estimator import EstimatorCore, StateEstimator
from dt_drake.core.terrain import TerrainMap


def add_sensors(builder, plant, robot_state_port, terrain_map) -> dict:
    """Add ContactSensor, DcmEstimator and GapSensor; returns {port name: output port} to export.

    Every sensor output is computed only when something pulls it (loggers, the policy's
    observation at 100 Hz), never by the 1 kHz physics loop.
    """
    contact = builder.AddNamedSystem("contact_sensor", ContactSensor(plant))
    builder.Connect(plant.get_contact_results_output_port(),
                    contact.GetInputPort("contact_results"))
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


def estimator_core(hw: HardwareConfig) -> EstimatorCore:
    """The StateEstimator's math with the `hardware:` section's settings."""
    return EstimatorCore(hw.estimator, hw.contact_force_threshold, hw.velocity_time_constant,
                         hw.zero_initial_yaw, force_scale=hw.foot_force_scale,
                         force_offset=hw.foot_force_offset)


def add_state_estimation(builder: DiagramBuilder, low_state_port, hw: HardwareConfig | None = None,
                         *, prefix: str = "", period: float | None = None):
    """LowStateDecoder + StateEstimator fed by any abstract LowState output port: an
    LcmSubscriberSystem (the bridge) or a simulated robot's `low_state` port (judge a policy on
    estimated instead of true state in simulation).  Returns (decoder, estimator); the
    estimator's robot_state (37), contact_forces and foot_contact ports match the simulation's."""
    hw = hw or HardwareConfig()
    period = period or hw.command_period
    decoder = builder.AddNamedSystem(prefix + "low_state_decoder",
                                     LowStateDecoder(period, hw.state_period))
    estimator = builder.AddNamedSystem(prefix + "state_estimator",
                                       StateEstimator(period, estimator_core(hw)))
    builder.Connect(low_state_port, decoder.GetInputPort("low_state"))
    builder.Connect(decoder.GetOutputPort("measurement"), estimator.GetInputPort("measurement"))
    return decoder, estimator


def add_estimated_state(builder, scenario: Scenario, outputs: dict, terrain: TerrainMap,
                        extra: dict) -> dict:
    """The robot's view of itself in simulation: a LowStateSender (no LCM; the scenario's
    `sim_robot:` section, else SimRobotConfig's 1 kHz) on the true robot_state, contact_forces
    and applied_torques, then `add_state_estimation` (the scenario's `hardware:` section, else
    HardwareConfig(), at the plant rate) and a GapSensor on the estimated pose.  Returns
    {plain port name: estimated port}; the systems go into `extra`.  The estimator reads each
    LowState one step after it is built and starts on the first (sent at t = 0), so the
    estimate lags by one plant step and is blank (zero pose) at t = 0 only; the sender's latency
    and drop settings act on LCM publishing, not on this in-process port."""
    sender = builder.AddNamedSystem(
        "low_state_sender", LowStateSender(None, getattr(scenario, "sim_robot", SimRobotConfig())))
    for name, source in (("robot_state", "robot_state"), ("contact_forces", "contact_forces"),
                         ("motor_torque", "applied_torques")):
        builder.Connect(outputs[source], sender.GetInputPort(name))
    # The simulated feet report newtons: a real robot's foot force calibration does not apply.
    hw = dc.replace(getattr(scenario, "hardware", HardwareConfig()), foot_force_scale=1.0,
                    foot_force_offset=0.0, state_period=sender.period)
    decoder, estimator = add_state_estimation(builder, sender.GetOutputPort("low_state"), hw,
                                              period=scenario.plant_config.time_step)
    gap = builder.AddNamedSystem("estimated_gap_sensor", GapSensor(terrain))
    builder.Connect(estimator.GetOutputPort("robot_state"), gap.GetInputPort("robot_state"))
    extra.update(low_state_sender=sender, low_state_decoder=decoder, state_estimator=estimator,
                 estimated_gap_sensor=gap)
    return {**{k: estimator.GetOutputPort(k)
               for k in ("robot_state", "contact_forces", "foot_contact")},
            **{gap.get_output_port(i).get_name(): gap.get_output_port(i)
               for i in range(gap.num_output_ports())}}
