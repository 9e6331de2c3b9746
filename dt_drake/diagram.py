"""Builds the locomotion Diagram: A1 MultibodyPlant + terrain + RG + PF + in-plant joint PD at 1 kHz.

    drive (open loop | exported inputs | policy)
        mu, omega ──> OscillatorNetwork ──cpg_state──> PatternFormation ──joint_targets──> plant PD
        x_offset ───────────────────────────────────────┘

Exported, documented ports (the stable interface for scripts, envs and analysis):

    inputs  (only with drive="external"): mu (4), omega (4, rad/s), x_offset (4, m)
    outputs: cpg_state (16), foot_positions (12), joint_targets (24), ik_reachable (4),
             robot_state (37, layout in dt_drake.robot_state), applied_torques (12, A1 order),
             plus the sensors' ports (see dt_drake.sensing).
    with scenario.state_source = "estimated" (and sensors): estimated_robot_state (37),
             estimated_contact_forces (4, N), estimated_foot_contact (4) and estimated_<port>
             for each GapSensor port (on the estimated pose), from the hardware StateEstimator.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from dt_drake import a1, cpg, kinematics, rates, robot_state
from dt_drake.config import ConfigError
from dt_drake.scenario import Scenario
from dt_drake.systems.open_loop_drive import OpenLoopDrive
from dt_drake.systems.oscillator_network import OscillatorNetwork
from dt_drake.systems.pattern_formation import PatternFormation
from dt_drake.terrain import TerrainMap, add_terrain_to_plant

DRIVES = ("open_loop", "external", "policy")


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
        """Standing at the pattern's nominal height with joints at the IK of the first foot targets."""
        cpg_state = self.oscillators.default_state if cpg_state is None else cpg_state
        p = self.scenario.pattern
        feet = cpg.foot_targets(cpg_state, np.asarray(self.scenario.drive.x_offset, float),
                                step_length=p.step_length, height=p.height,
                                clearance=p.ground_clearance, penetration=p.ground_penetration)
        q, _ = kinematics.leg_ik(feet)
        # Rest the feet (sphere bottoms) 2 mm above the ground.
        height = -kinematics.leg_fk(q)[:, 2].min() + a1.FOOT_RADIUS + 0.002
        return robot_state.standing_state(height, q.ravel())

    def set_robot_state(self, context, x: np.ndarray) -> None:
        """Write a robot_state (37, our layout) into the plant's state in a diagram context."""
        plant_x = np.empty(robot_state.SIZE)
        plant_x[self.state_permutation] = x
        self.plant.SetPositionsAndVelocities(self.plant.GetMyMutableContextFromRoot(context), plant_x)

    def set_cpg_state(self, context, cpg_state: np.ndarray) -> None:
        self.oscillators.set_state(self.oscillators.GetMyMutableContextFromRoot(context), cpg_state)


def robot_state_permutation(plant: MultibodyPlant) -> np.ndarray:
    """perm[i] = plant state index of robot_state entry i."""
    trunk = plant.GetBodyByName(a1.BASE_LINK)
    if not trunk.is_floating_base_body():
        raise ConfigError(f"model: body {a1.BASE_LINK!r} must be a free (floating) body")
    nq = plant.num_positions()
    q0, v0 = trunk.floating_positions_start(), nq + trunk.floating_velocities_start_in_v()
    perm = list(range(q0, q0 + 7)) + [0] * 12 + list(range(v0, v0 + 6)) + [0] * 12
    for i, name in enumerate(a1.JOINT_NAMES):
        joint = plant.GetJointByName(name)
        perm[7 + i] = joint.position_start()
        perm[25 + i] = nq + joint.velocity_start()
    perm = np.array(perm)
    if plant.num_multibody_states() != robot_state.SIZE or len(set(perm)) != robot_state.SIZE:
        raise ConfigError("model: expected a floating base plus the 12 A1 joints "
                          f"({robot_state.SIZE} states), got {plant.num_multibody_states()}")
    return perm


def _actuator_order(plant: MultibodyPlant) -> list[str]:
    return [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices()]


def add_a1(plant: MultibodyPlant, scenario: Scenario, pd_gains: bool = True):
    """Parse the A1 and, with `pd_gains`, give every actuator the scenario's in-plant PD gains;
    returns the model instance.  Without gains the actuation input drives the joints (Drake
    ignores it for PD-controlled actuators whose desired-state port is unconnected)."""
    path = scenario.model or str(a1.model_path())
    try:
        (model,) = Parser(plant).AddModels(path)
    except (RuntimeError, ValueError) as e:
        raise ConfigError(f"model: cannot load {path}: {e}") from None
    order = _actuator_order(plant)
    if order != list(a1.JOINT_NAMES):
        raise ConfigError(f"model: actuators must drive {list(a1.JOINT_NAMES)} in this order, "
                          f"got {order}")
    if not pd_gains:
        return model
    gains = PdControllerGains(p=scenario.pd.kp, d=scenario.pd.kd)
    for i in plant.GetJointActuatorIndices():
        plant.get_mutable_joint_actuator(i).set_controller_gains(gains)
    return model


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

    The "external" and "policy" drives change only every 10 ms (`rates.CONTROL_DT`), so the
    oscillators and pattern formation compute each drive period at once (the held-drive mode of
    OscillatorNetwork and PatternFormation: one Python call per physics step); the open-loop
    drive, whose omega follows the phases, and `per_tick_cpg=True` update them every 1 ms.  Both
    give the same oscillator states and joint targets (tests/test_diagram.py).

    With `scenario.state_source == "estimated"` (and `sensors`), a LowStateSender builds the
    Unitree LowState the robot would send (IMU, joint encoders, tauEst, foot forces) from the true
    state and feeds the hardware bridge's LowStateDecoder + StateEstimator (`add_state_estimation`)
    and a second GapSensor on the estimated pose (odometry, as on the robot); see
    `add_estimated_state`.  The `estimated_*` ports are exported, and a policy reads them under
    the plain names.  The plain ports stay ground truth (metrics, DCM and analysis use them).
    """
    if drive not in DRIVES:
        raise ConfigError(f"drive: expected one of {DRIVES}, got {drive!r}")
    scenario.validate()
    policy = None
    if drive == "policy":
        from dt_drake.policy import load_policy

        if not scenario.policy:
            raise ConfigError("policy: drive 'policy' needs scenario.policy (a run or a .zip)")
        policy = load_policy(scenario.policy)
        scenario = with_policy_cpg(scenario, policy)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    model = add_a1(plant, scenario)
    terrain = TerrainMap.build(scenario.terrain)
    add_terrain_to_plant(plant, terrain)
    plant.Finalize()

    held = drive != "open_loop" and not per_tick_cpg
    oscillators = builder.AddNamedSystem("oscillator_network", OscillatorNetwork(
        scenario.cpg, drive_period=rates.CONTROL_DT if held else None))
    pattern = builder.AddNamedSystem("pattern_formation", PatternFormation(
        scenario.pattern, oscillators if held else None, scenario.plant_config.time_step))
    cpg_out = oscillators.GetOutputPort("cpg_state")
    if held:
        builder.Connect(oscillators.GetOutputPort("cpg_trajectory"),
                        pattern.GetInputPort("cpg_trajectory"))
    else:
        builder.Connect(cpg_out, pattern.GetInputPort("cpg_state"))
    builder.Connect(pattern.GetOutputPort("joint_targets"), plant.get_desired_state_input_port(model))

    if drive == "open_loop":
        source = builder.AddNamedSystem("open_loop_drive", OpenLoopDrive(scenario.drive))
        builder.Connect(cpg_out, source.GetInputPort("cpg_state"))
        builder.Connect(source.GetOutputPort("mu"), oscillators.GetInputPort("mu"))
        builder.Connect(source.GetOutputPort("omega"), oscillators.GetInputPort("omega"))
        builder.Connect(source.GetOutputPort("x_offset"), pattern.GetInputPort("x_offset"))
    elif drive == "external":
        builder.ExportInput(oscillators.GetInputPort("mu"), "mu")
        builder.ExportInput(oscillators.GetInputPort("omega"), "omega")
        builder.ExportInput(pattern.GetInputPort("x_offset"), "x_offset")

    perm = robot_state_permutation(plant)
    to_robot_state = builder.AddNamedSystem(
        "robot_state_layout", MatrixGain(np.eye(robot_state.SIZE)[perm]))
    builder.Connect(plant.get_state_output_port(), to_robot_state.get_input_port())

    outputs = {
        "cpg_state": cpg_out,
        **{name: pattern.GetOutputPort(name)
           for name in ("foot_positions", "joint_targets", "ik_reachable")},
        "robot_state": to_robot_state.get_output_port(),
        "applied_torques": plant.get_net_actuation_output_port(),
    }
    if sensors:
        from dt_drake.sensing import add_sensors

        outputs.update(add_sensors(builder, plant, outputs["robot_state"], terrain))
    extra = {}
    observed = outputs  # what a policy reads
    if sensors and scenario.state_source == "estimated":
        estimated = add_estimated_state(builder, scenario, outputs, terrain, extra)
        observed = {**outputs, **estimated}
        outputs.update({f"estimated_{k}": port for k, port in estimated.items()})
    if drive == "policy":
        from dt_drake.systems.policy_system import add_policy_system

        ports = add_policy_system(builder, policy, observed, v_des=scenario.v_des)
        builder.Connect(ports["mu"], oscillators.GetInputPort("mu"))
        builder.Connect(ports["omega"], oscillators.GetInputPort("omega"))
        builder.Connect(ports["x_offset"], pattern.GetInputPort("x_offset"))
        extra["policy"] = ports["system"]
        outputs["action"] = ports["system"].GetOutputPort("action")
    for name, port in outputs.items():
        builder.ExportOutput(port, name)
    if log_period:
        extra["loggers"] = {name: LogVectorOutput(port, builder, log_period)
                            for name, port in outputs.items()
                            if log_ports is None or name in log_ports}
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams

        extra["visualizer"] = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams(publish_period=1 / 50))

    diagram = builder.Build()
    diagram.set_name("dt_drake_locomotion")
    result = LocomotionDiagram(diagram, plant, scene_graph, oscillators, pattern, terrain,
                               scenario, perm, extra)
    _set_defaults(result)
    return result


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
    from dt_drake.hardware import HardwareConfig, add_state_estimation
    from dt_drake.sim_robot import LowStateSender, SimRobotConfig
    from dt_drake.systems.gap_sensor import GapSensor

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


def with_policy_cpg(scenario: Scenario, policy) -> Scenario:
    """A copy of `scenario` with the CPG, pattern and PD its policy was trained with: a policy
    only makes sense on the spinal layers it learned to drive (the scenario keeps its terrain,
    duration and plant settings)."""
    trained = policy.env_config.scenario
    return dc.replace(scenario, cpg=dc.replace(trained.cpg, seed=scenario.cpg.seed),
                      pattern=trained.pattern, pd=trained.pd)


def _set_defaults(d: LocomotionDiagram) -> None:
    """Make the default context start standing at the first foot targets."""
    x = d.initial_robot_state()
    d.plant.SetDefaultFloatingBaseBodyPose(d.plant.GetBodyByName(a1.BASE_LINK),
                                   RigidTransform(x[robot_state.POS]))
    for name, q in zip(a1.JOINT_NAMES, x[robot_state.JOINT_Q]):
        d.plant.GetJointByName(name).set_default_angle(q)
