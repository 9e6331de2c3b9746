"""The controller of every Diagram: supraspinal drive -> rhythm generator -> pattern formation.

    drive (open loop | external inputs | trained policy)
        mu, omega ──> [gate] ──> OscillatorNetwork ──cpg_state──> PatternFormation ──joint_targets──>
        x_offset ───> [gate] ──────────────────────────────────────────┘

`add_controller` builds it for the simulation Diagram (`dt_drake.diagrams.locomotion`: joint targets to the
plant's PD, the held-drive mode for drives that change every 10 ms) and for the hardware bridge
(`dt_drake.diagrams.hardware`: a DriveGate between drive and CPG, joint targets to the SafetyLayer).
"""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.primitives import PassThrough

from dt_drake.core import rates
from dt_drake.core.config import ConfigError
from dt_drake.core.scenario import Scenario
from dt_drake.systems.drive_schedule import DriveSchedule
from dt_drake.systems.open_loop_drive import OpenLoopDrive
from dt_drake.systems.oscillator_network import OscillatorNetwork
from dt_drake.systems.pattern_formation import PatternFormation
from dt_drake.systems.policy_system import add_policy_system

DRIVES = ("open_loop", "external", "policy")
DRIVE_PORTS = ("mu", "omega", "x_offset")


def check_drive(drive: str) -> None:
    if drive not in DRIVES:
        raise ConfigError(f"drive: expected one of {DRIVES}, got {drive!r}")


def with_policy_cpg(scenario: Scenario, policy) -> Scenario:
    """A copy of `scenario` with the CPG, pattern and PD its policy was trained with: a policy
    only makes sense on the spinal layers it learned to drive (the scenario keeps its terrain,
    duration and plant settings)."""
    trained = policy.env_config.scenario
    return dc.replace(scenario, cpg=dc.replace(trained.cpg, seed=scenario.cpg.seed),
                      pattern=trained.pattern, pd=trained.pd)


def load_scenario_policy(scenario: Scenario):
    """(the scenario with its policy's CPG, pattern and PD, the LoadedPolicy) of
    `scenario.policy` (a run folder or a policy .zip)."""
    from dt_drake.builders.policy import load_policy

    if not scenario.policy:
        raise ConfigError("policy: drive 'policy' needs scenario.policy (a run or a .zip)")
    loaded = load_policy(scenario.policy)
    return with_policy_cpg(scenario, loaded), loaded


@dc.dataclass
class Controller:
    """Handles to the controller's systems and ports inside a builder."""

    oscillators: OscillatorNetwork
    pattern: PatternFormation
    gate: object  # None without a gate
    drive_source: object  # OpenLoopDrive, PolicySystem, or None (external or a policy factory)
    drive: dict  # name -> the drive's output port
                 # (empty for an external drive without PassThroughs)
    drive_inputs: dict  # name -> input port to export or fix (drive="external")

    @property
    def cpg_state(self):
        return self.oscillators.GetOutputPort("cpg_state")

    @property
    def joint_targets(self):
        return self.pattern.GetOutputPort("joint_targets")


def add_controller(builder, scenario: Scenario, *, drive: str = "open_loop", policy=None,
                   observations: dict | None = None, held: bool = False,
                   time_step: float = rates.PHYSICS_DT, gate=None,
                   external_passthrough: bool = False, prefix: str = "") -> Controller:
    """Add the drive, the OscillatorNetwork and the PatternFormation of `scenario` to `builder`.

    drive: "open_loop" (an OpenLoopDrive of `scenario.drive`, or with `scenario.schedule` a
    DriveSchedule, which times changes by `observations["robot_state"]`), "external" (the drive
    inputs are returned in `drive_inputs`: the CPG's own inputs, or with `external_passthrough` PassThroughs
    whose outputs are also in `drive`) or "policy": `policy` is a LoadedPolicy (a PolicySystem
    reading `observations`, {port name: output port}, plus the CPG's cpg_state, commanded
    `scenario.v_des`) or a factory `policy(builder, observations) -> {"mu", "omega", "x_offset":
    output port}`.  held: the held-drive mode (the drive changes only every `rates.CONTROL_DT`:
    the oscillators compute each drive period at once and the pattern formation its joint
    targets at the physics steps of `time_step`); the open-loop drive, whose omega follows the
    phases, then hands its swing and stance omegas to the oscillators, which pick one per
    sub-step (`phase_omega`); not with a gate.  gate: a system with inputs mu, omega, x_offset and
    cpg_state and outputs mu, omega, x_offset (the bridge's DriveGate) put between the drive and
    the CPG; its other inputs are the caller's.
    """
    check_drive(drive)
    if held and gate is not None:
        raise ValueError("held-drive mode needs a drive held for 10 ms and no gate")
    if drive == "policy" and policy is None:
        raise ConfigError("policy: drive 'policy' needs a loaded policy")

    def add(name, system):
        return builder.AddNamedSystem(prefix + name, system)

    osc = add("oscillator_network", OscillatorNetwork(
        scenario.cpg, drive_period=rates.CONTROL_DT if held else None,
        phase_omega=held and drive == "open_loop"))
    pattern = add("pattern_formation", PatternFormation(
        scenario.pattern, osc if held else None, time_step))
    cpg_state = osc.GetOutputPort("cpg_state")
    if held:
        builder.Connect(osc.GetOutputPort("cpg_trajectory"), pattern.GetInputPort("cpg_trajectory"))
    else:
        builder.Connect(cpg_state, pattern.GetInputPort("cpg_state"))
    # What the drive feeds: the gate, or the CPG and the pattern's x_offset.
    if gate is not None:
        builder.Connect(cpg_state, gate.GetInputPort("cpg_state"))
        builder.Connect(gate.GetOutputPort("mu"), osc.GetInputPort("mu"))
        builder.Connect(gate.GetOutputPort("omega"), osc.GetInputPort("omega"))
        builder.Connect(gate.GetOutputPort("x_offset"), pattern.GetInputPort("x_offset"))
        sinks = {k: gate.GetInputPort(k) for k in DRIVE_PORTS}
    else:
        sinks = {"mu": osc.GetInputPort("mu"), "omega": osc.GetInputPort("omega"),
                 "x_offset": pattern.GetInputPort("x_offset")}

    source, ports, drive_inputs, feeds = None, {}, {}, None
    if drive == "open_loop" and scenario.schedule:
        if "robot_state" not in (observations or {}):
            raise ConfigError("schedule: the controller has no robot_state to time changes by")
        source = add("drive_schedule", DriveSchedule(scenario, osc, pattern))
        builder.Connect(observations["robot_state"], source.GetInputPort("robot_state"))
    elif drive == "open_loop":
        source = add("open_loop_drive", OpenLoopDrive(scenario.drive))
    if drive == "open_loop":
        builder.Connect(cpg_state, source.GetInputPort("cpg_state"))
        ports = {k: source.GetOutputPort(k) for k in DRIVE_PORTS}
        if held:  # the oscillators pick the phase's omega themselves
            builder.Connect(source.GetOutputPort("omega_stance"), osc.GetInputPort("omega_stance"))
            feeds = {**ports, "omega": source.GetOutputPort("omega_swing")}
    elif drive == "external" and not external_passthrough:
        drive_inputs = sinks
    elif drive == "external":
        for k in DRIVE_PORTS:
            p = add(f"drive_{k}", PassThrough(4))
            drive_inputs[k] = p.get_input_port()
            ports[k] = p.get_output_port()
    else:
        observed = {**(observations or {}), "cpg_state": cpg_state}
        if callable(policy):
            ports = policy(builder, observed)
            missing = set(DRIVE_PORTS) - set(ports)
            if missing:
                raise ConfigError(f"policy: the factory returned no port for {sorted(missing)}")
        else:
            made = add_policy_system(builder, policy, observed, name=prefix + "policy",
                                     v_des=scenario.v_des)
            source = made["system"]
            ports = {k: made[k] for k in DRIVE_PORTS}
    for k, port in (feeds or ports).items():
        if k in sinks:
            builder.Connect(port, sinks[k])
    return Controller(osc, pattern, gate, source, ports, drive_inputs)
