"""Builds the locomotion Diagram: A1 MultibodyPlant + terrain + RG + PF + in-plant joint PD
at 1 kHz, from the builders of `dt_drake.builders` (plant, controller, sensing).

    drive (open loop | exported inputs | policy)
        mu, omega ──> OscillatorNetwork ──cpg_state──> PatternFormation ──joint_targets──> plant PD
        x_offset ───────────────────────────────────────┘

Exported, documented ports (the stable interface for scripts, envs and analysis):

    inputs  (only with drive="external"): mu (4), omega (4, rad/s), x_offset (4, m)
    outputs: mu, omega, x_offset (4 each; the drive's values, with drive="open_loop" or "policy"),
             schedule (9, with a scenario schedule: dt_drake.systems.drive_schedule),
             cpg_state (16), foot_positions (12), joint_targets (24), ik_reachable (4),
             robot_state (37, layout in dt_drake.core.robot_state), applied_torques (12, A1 order),
             plus the sensors' ports (see dt_drake.builders.sensing).
    with scenario.state_source = "estimated" (and sensors): estimated_robot_state (37),
             estimated_contact_forces (4, N), estimated_foot_contact (4) and estimated_<port>
             for each GapSensor port (on the estimated pose), from the hardware StateEstimator.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from dt_drake.core import robot_state
from dt_drake.builders.controller import add_controller, check_drive, load_scenario_policy
from dt_drake.builders.plant import add_a1_plant, initial_robot_state, set_default_pose
from dt_drake.builders.sensing import add_estimated_state, add_sensors
from dt_drake.core.config import ConfigError
from dt_drake.core.scenario import Scenario
from dt_drake.systems.oscillator_network import OscillatorNetwork
from dt_drake.systems.pattern_formation import PatternFormation
from dt_drake.core.terrain import TerrainMap


@dc.dataclass
class LocomotionDiagram:
    """The built Diagram plus handles to its parts (for contexts, tests and analysis)."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: object
    oscillators: OscillatorNetwork
    pattern: PatternFormation
    terrain: TerrainMap
    scenario: Scenario
    # Plant state index of each robot_state entry.
    state_permutation: np.ndarray
    extra: dict = dc.field(default_factory=dict)

    def port(self, name: str):
        return self.diagram.GetOutputPort(name)

    def initial_robot_state(self, cpg_state: np.ndarray | None = None) -> np.ndarray:
        """Standing at the pattern's nominal height with joints at the IK of the first foot targets.
        """
        cpg_state = self.oscillators.default_state if cpg_state is None else cpg_state
        return initial_robot_state(self.scenario, cpg_state)

    def set_robot_state(self, context, x: np.ndarray) -> None:
        """Write a robot_state (37, our layout) into the plant's state in a diagram context."""
        plant_x = np.empty(robot_state.SIZE)
        plant_x[self.state_permutation] = x
        self.plant.SetPositionsAndVelocities(self.plant.GetMyMutableContextFromRoot(context),
                                             plant_x)

    def set_cpg_state(self, context, cpg_state: np.ndarray) -> None:
        self.oscillators.set_state(self.oscillators.GetMyMutableContextFromRoot(context), cpg_state)


def build_locomotion_diagram(scenario: Scenario, *, drive: str = "open_loop", meshcat=None,
                             sensors: bool = True, log_period: float | None = None,
                             log_ports=None, per_tick_cpg: bool = False) -> LocomotionDiagram:
    """Build the Diagram for `scenario`.

    drive: "open_loop" feeds mu, omega, x_offset from `scenario.drive`; "external" exports them as
    the diagram's input ports (a gym env or a script fixes them); "policy" runs the trained policy
    of `scenario.policy` in a PolicySystem (it adds the `action` output).  With `meshcat`, a
    MeshcatVisualizer is added (for replays).  `sensors` adds the contact/DCM/gap sensors.  With
    `log_period`, every exported output (or those named in `log_ports`) gets a VectorLogSink
    (`extra["loggers"]`, keyed by port name).

    The "external" and "policy" drives change only every 10 ms (`rates.CONTROL_DT`) and the
    open-loop drive's values are constant (its omega follows the phases, which the oscillators
    then pick themselves per sub-step), so the oscillators and pattern formation compute each
    10 ms period at once (the held-drive mode of OscillatorNetwork and PatternFormation: one
    Python call per physics step); `per_tick_cpg=True` updates them every 1 ms.  Both give the
    same oscillator states and joint targets (tests/diagrams/test_locomotion.py).

    With `scenario.state_source == "estimated"` (and `sensors`), a LowStateSender builds the
    Unitree LowState the robot would send (IMU, joint encoders, tauEst, foot forces) from the true
    state and feeds the bridge's LowStateDecoder + StateEstimator (`add_state_estimation`)
    and a second GapSensor on the estimated pose (odometry, as on the robot); see
    `add_estimated_state`.  The `estimated_*` ports are exported, and a policy reads them under
    the plain names.  The plain ports stay ground truth (metrics, DCM and analysis use them).
    """
    check_drive(drive)
    scenario.validate()
    if scenario.schedule and drive != "open_loop":
        raise ConfigError(f"schedule: scripts the open-loop drive, not the {drive!r} one")
    policy = None
    if drive == "policy":
        scenario, policy = load_scenario_policy(scenario)
    builder = DiagramBuilder()
    a1p = add_a1_plant(builder, scenario)
    plant = a1p.plant
    truth = {"robot_state": a1p.robot_state,
             "applied_torques": plant.get_net_actuation_output_port()}
    senses, extra = {}, {}
    if sensors:
        senses = add_sensors(builder, plant, a1p.robot_state, a1p.terrain)
    estimated = {}
    if sensors and scenario.state_source == "estimated":
        estimated = add_estimated_state(builder, scenario, {**truth, **senses}, a1p.terrain, extra)
    ctrl = add_controller(builder, scenario, drive=drive, policy=policy,
                          observations={**truth, **senses, **estimated},  # what a policy reads
                          held=not per_tick_cpg,
                          time_step=scenario.plant_config.time_step)
    builder.Connect(ctrl.joint_targets, plant.get_desired_state_input_port(a1p.model))
    for name, port in ctrl.drive_inputs.items():
        builder.ExportInput(port, name)

    outputs = {
        "cpg_state": ctrl.cpg_state,
        **{name: ctrl.pattern.GetOutputPort(name)
           for name in ("foot_positions", "joint_targets", "ik_reachable")},
        **truth,
        **senses,
        **{f"estimated_{k}": port for k, port in estimated.items()},
        # The drive as it reaches the CPG (an external drive's values are the caller's own).
        **(ctrl.drive if drive != "external" else {}),
    }
    if drive == "policy":
        extra["policy"] = ctrl.drive_source
        outputs["action"] = ctrl.drive_source.GetOutputPort("action")
    if scenario.schedule and drive == "open_loop":
        outputs["schedule"] = ctrl.drive_source.GetOutputPort("schedule")
    for name, port in outputs.items():
        builder.ExportOutput(port, name)
    if log_period:
        extra["loggers"] = {name: LogVectorOutput(port, builder, log_period)
                            for name, port in outputs.items()
                            if log_ports is None or name in log_ports}
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams

        extra["visualizer"] = MeshcatVisualizer.AddToBuilder(
            builder, a1p.scene_graph, meshcat, MeshcatVisualizerParams(publish_period=1 / 50))

    diagram = builder.Build()
    diagram.set_name("dt_drake_locomotion")
    result = LocomotionDiagram(diagram, plant, a1p.scene_graph, ctrl.oscillators, ctrl.pattern,
                               a1p.terrain, scenario, a1p.state_permutation, extra)
    set_default_pose(plant, result.initial_robot_state())
    return result
