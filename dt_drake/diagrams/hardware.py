"""The hardware bridge: the locomotion controller Diagram talking to a Unitree A1 over LCM.

    LCM_Low_State ──> LcmSubscriberSystem(received_low_state) ──> LowStateDecoder ──measurement──>
        StateEstimator ──robot_state──> (GapSensor, policy) ─┐
    drive (open loop | external | PolicySystem) ──mu, omega, x_offset──> DriveGate ──>
        OscillatorNetwork ──cpg_state──> PatternFormation ──joint_targets──> SafetyLayer
        ──motor_command──> LowCmdEncoder ──low_cmd──> LcmPublisherSystem(LowCmd) ──> LCM_Low_Cmd
    DT_SAFETY_CMD ──> LcmSubscriberSystem(GuardedSafetyCmd) ──> SafetyLayer
    BridgeTelemetry: bridge_status_t on DT_BRIDGE_STATUS, LowCmd / drive records in the log.

The same scenario YAML as simulation, plus a `hardware:` section (`HardwareConfig`) and,
for `dt-drake sim-robot`, a `sim_robot:` section (`SimRobotConfig`); load it with
`load_hardware_scenario` (schema `HardwareScenario`, a `Scenario` subclass; all four in
`dt_drake.core.hardware_config`).  The controller is `dt_drake.builders.controller`'s, the state
estimation `dt_drake.builders.sensing`'s, both shared with the simulation Diagram.

The A1 side is Unitree SDK v3.3's `lcm_server` (payloads are the SDK's packed C structs, see
`dt_drake.lcm.unitree`) or `dt_drake.diagrams.sim_robot.SimRobot` (the same interface, simulated).  In a
real run the Diagram is simulated with target_realtime_rate 1 (`run_bridge`); an
`LcmInterfaceSystem` pumps `HandleSubscriptions` at every step.  Tests put a SimRobot and the
controller in one Diagram on one `DrakeLcm("memq://")` and step it in simulated time.
"""


import dataclasses as dc
import logging
import math
import threading
import time
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantValueSource, Multiplexer

from dt_drake.core import robot_state
from dt_drake.core.pace import PaceRecord
from dt_drake.analysis.metrics import MIN_SWING_S
from dt_drake.builders.controller import (DRIVE_PORTS, add_controller, check_drive,
                                          load_scenario_policy)
from dt_drake.builders.sensing import add_state_estimation, estimator_core
from dt_drake.core.config import ConfigError
from dt_drake.core.hardware_config import HardwareConfig, HardwareScenario, check_lcm_url
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, LowCmd
from dt_drake.systems.safety_layer import SafetyLimits

_log = logging.getLogger("dt_drake.diagrams.hardware")


def safety_limits(scenario: HardwareScenario) -> SafetyLimits:
    """The SafetyLayer's limits.  Its watchdog trips at `hardware.watchdog_trip_age`, so that the
    robot applies damping within `hardware.watchdog_timeout` of the last LowState."""
    hw = scenario.hardware
    return SafetyLimits(
        period=hw.command_period, watchdog_timeout=hw.watchdog_trip_age, roll_limit=hw.roll_limit,
        pitch_limit=hw.pitch_limit, soft_start_duration=hw.soft_start_duration,
        soft_start_gain_ramp=hw.soft_start_gain_ramp, soft_kp=hw.soft_kp, soft_kd=hw.soft_kd,
        fold_q=tuple(hw.soft_start_fold_q), fold_duration=hw.soft_start_fold_duration,
        run_kp=scenario.pd.kp, run_kd=scenario.pd.kd, kp_max=hw.kp_max, kd_max=hw.kd_max,
        damping_kd=hw.damping_kd, torque_limit=hw.effective_torque_limit(),
        jump_limit=hw.jump_limit)


# ------------------------------------------------------------------------------------------
# LCM
# ------------------------------------------------------------------------------------------
def make_lcm(url: str):
    """A DrakeLcm for a checked URL (ConfigError for a bad one)."""
    from pydrake.lcm import DrakeLcm

    check_lcm_url(url)
    try:
        return DrakeLcm(url)
    except RuntimeError as e:
        raise ConfigError(f"--lcm-url: cannot open {url!r}: {e}") from None


class BridgeLog:
    """An LCM log file (`lcm.EventLog`, readable by lcm-logplayer / lcm-spy / lcm-logplayer-gui).

    `write(channel, data)` appends one event stamped with the wall clock (microseconds, as
    lcm-logger does); `record(lcm, channels)` subscribes and logs every payload received on
    those channels as received (bad payloads included).  Thread-safe.
    """

    def __init__(self, path, clock=None):
        import lcm as lcm_module

        path = Path(path)
        if not path.parent.exists():
            raise ConfigError(f"--log: folder does not exist: {path.parent}")
        self.path = path
        self._log = lcm_module.EventLog(str(path), "w", overwrite=True)
        self._clock = clock or (lambda: int(time.time() * 1e6))
        self._lock = threading.Lock()
        self.counts: dict[str, int] = {}

    def write(self, channel: str, data: bytes) -> None:
        with self._lock:
            if self._log is None:
                return
            self._log.write_event(self._clock(), channel, bytes(data))
            self.counts[channel] = self.counts.get(channel, 0) + 1

    def record(self, lcm, channels) -> None:
        for ch in channels:
            lcm.Subscribe(ch, lambda data, ch=ch: self.write(ch, data))

    def close(self) -> None:
        with self._lock:
            if self._log is not None:
                self._log.close()
                self._log = None


# ------------------------------------------------------------------------------------------
# The controller
# ------------------------------------------------------------------------------------------
@dc.dataclass
class HardwareController:
    """Handles to the controller's systems inside a builder (see `add_hardware_controller`)."""

    scenario: HardwareScenario
    state_subscriber: object
    decoder: object
    estimator: object
    oscillators: object
    pattern: object
    gate: object
    safety: object
    safety_subscriber: object
    encoder: object
    publisher: object  # None in a dry run (or the keep-alive damping publisher)
    telemetry: object
    gap_sensor: object
    drive_source: object
    drive_inputs: dict  # name -> InputPort to export, with drive="external"
    outputs: dict  # name -> OutputPort (the bridge's inspectable signals)
    dry_run: bool = False

    def status(self, root_context) -> dict:
        """The SafetyLayer's stored status (mode, reason, counters) as a dict."""
        return self.safety.status(self.safety.GetMyContextFromRoot(root_context))

    def eval(self, name: str, root_context) -> np.ndarray:
        """The value of output `name` (see `outputs`) in the Diagram's `root_context`."""
        port = self.outputs[name]
        return port.Eval(port.get_system().GetMyContextFromRoot(root_context))


def add_hardware_controller(builder: DiagramBuilder, scenario: HardwareScenario, lcm, *,
                            dry_run: bool = False, keepalive: bool = False,
                            drive: str | None = None, policy=None, log: BridgeLog | None = None,
                            prefix: str = "") -> HardwareController:
    """Add the bridge's systems to `builder` (no LcmInterfaceSystem: the caller adds one per lcm).

    drive: "open_loop" (the scenario's OpenLoopDrive), "external" (PassThroughs whose inputs
    are returned in `drive_inputs` for the caller to export or fix) or "policy" (the trained
    policy of `scenario.policy` in a PolicySystem at 100 Hz, on the estimated state; its CPG,
    pattern and PD replace the scenario's, as in simulation); None: "policy" when
    `scenario.policy` is set, else "open_loop".  policy: instead, a callable
    `policy(builder, observations) -> {"mu": port, "omega": port, "x_offset": port}` where
    observations maps names (robot_state, foot_contact, contact_forces, cpg_state, and the
    GapSensor's ports) to output ports.  dry_run: no LowCmd publisher and nothing published at
    all (the log still gets every would-be command); with `keepalive` a dry run publishes the
    damping command instead (lcm_server quits ~20 ms after the last command).
    """
    from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem

    from dt_drake.systems.bridge_telemetry import BridgeTelemetry
    from dt_drake.systems.drive_gate import DriveGate
    from dt_drake.systems.gap_sensor import GapSensor
    from dt_drake.systems.low_cmd_encoder import LowCmdEncoder
    from dt_drake.systems.low_state_decoder import received_low_state
    from dt_drake.systems.safety_layer import GuardedSafetyCmd, SafetyLayer
    from dt_drake.core.terrain import TerrainMap

    if policy is not None:
        drive = "policy"
    elif drive is None:
        drive = "policy" if scenario.policy else "open_loop"
    check_drive(drive)
    scenario.validate()
    if policy is None and drive == "policy":
        scenario, policy = load_scenario_policy(scenario)
        scenario.validate()
    hw = scenario.hardware
    period = hw.command_period
    name = (lambda s: prefix + s)

    def add(n, system):
        return builder.AddNamedSystem(name(n), system)

    state_sub = add("low_state_subscriber", LcmSubscriberSystem.Make(
        CHANNEL_LOW_STATE, received_low_state(hw.check_state_crc), lcm))
    decoder, estimator = add_state_estimation(builder, state_sub.get_output_port(), hw,
                                              prefix=prefix)
    rs = estimator.GetOutputPort("robot_state")

    terrain = TerrainMap.build(scenario.terrain)
    gap = add("gap_sensor", GapSensor(terrain))
    builder.Connect(rs, gap.GetInputPort("robot_state"))
    sensed = {
        "robot_state": rs,
        "foot_contact": estimator.GetOutputPort("foot_contact"),
        "contact_forces": estimator.GetOutputPort("contact_forces"),
        **{gap.get_output_port(i).get_name(): gap.get_output_port(i)
           for i in range(gap.num_output_ports())},
    }
    gate = add("drive_gate", DriveGate(hw.hold_gain))
    ctrl = add_controller(builder, scenario, drive=drive, policy=policy, observations=sensed,
                          gate=gate, external_passthrough=True, prefix=prefix)
    osc, pattern, source, ports = ctrl.oscillators, ctrl.pattern, ctrl.drive_source, ctrl.drive
    drive_inputs = ctrl.drive_inputs
    observations = {**sensed, "cpg_state": ctrl.cpg_state}
    raw_drive = add("drive_mux", Multiplexer([4, 4, 4]))
    fed_drive = add("fed_drive_mux", Multiplexer([4, 4, 4]))
    for i, k in enumerate(DRIVE_PORTS):
        builder.Connect(ports[k], raw_drive.get_input_port(i))
        builder.Connect(gate.GetOutputPort(k), fed_drive.get_input_port(i))

    safety = add("safety_layer", SafetyLayer(safety_limits(scenario)))
    safety_sub = add("safety_cmd_subscriber",
                     LcmSubscriberSystem.Make(hw.safety_channel, GuardedSafetyCmd, lcm))
    builder.Connect(pattern.GetOutputPort("joint_targets"), safety.GetInputPort("joint_targets"))
    builder.Connect(rs, safety.GetInputPort("robot_state"))
    builder.Connect(decoder.GetOutputPort("state_age"), safety.GetInputPort("state_age"))
    builder.Connect(raw_drive.get_output_port(), safety.GetInputPort("drive"))
    builder.Connect(osc.get_output_port(), safety.GetInputPort("cpg_state"))
    builder.Connect(safety_sub.get_output_port(), safety.GetInputPort("safety_cmd"))
    builder.Connect(safety.GetOutputPort("run_enable"), gate.GetInputPort("run_enable"))

    encoder = add("low_cmd_encoder", LowCmdEncoder(hw.damping_kd))
    builder.Connect(safety.GetOutputPort("motor_command"), encoder.GetInputPort("motor_command"))
    publisher = None
    if not dry_run:
        publisher = add("low_cmd_publisher", LcmPublisherSystem.Make(
            CHANNEL_LOW_CMD, LowCmd, lcm, publish_period=period))
        builder.Connect(encoder.GetOutputPort("low_cmd"), publisher.get_input_port())
    elif keepalive:
        damping = add("keepalive_damping", ConstantValueSource(
            AbstractValue.Make(LowCmd.damping(hw.damping_kd))))
        publisher = add("keepalive_publisher", LcmPublisherSystem.Make(
            CHANNEL_LOW_CMD, LowCmd, lcm, publish_period=period))
        builder.Connect(damping.get_output_port(), publisher.get_input_port())

    telemetry = add("bridge_telemetry", BridgeTelemetry(
        lcm, log, command_period=period, status_period=1.0 / hw.status_rate,
        action_period=1.0 / hw.action_rate, publish=not dry_run, commands_published=not dry_run,
        status_channel=hw.status_channel, action_channel=hw.action_channel))
    builder.Connect(encoder.GetOutputPort("low_cmd"), telemetry.GetInputPort("low_cmd"))
    builder.Connect(safety.GetOutputPort("safety_status"), telemetry.GetInputPort("safety_status"))
    builder.Connect(safety.GetOutputPort("safety_reason"), telemetry.GetInputPort("safety_reason"))
    builder.Connect(decoder.GetOutputPort("decoder_status"),
                    telemetry.GetInputPort("decoder_status"))
    builder.Connect(fed_drive.get_output_port(), telemetry.GetInputPort("drive"))

    outputs = {
        **observations,
        "measurement": decoder.GetOutputPort("measurement"),
        "state_age": decoder.GetOutputPort("state_age"),
        "decoder_status": decoder.GetOutputPort("decoder_status"),
        "estimator_state": estimator.GetOutputPort("estimator_state"),
        "joint_targets": pattern.GetOutputPort("joint_targets"),
        "foot_positions": pattern.GetOutputPort("foot_positions"),
        "drive": fed_drive.get_output_port(),
        "motor_command": safety.GetOutputPort("motor_command"),
        "safety_status": safety.GetOutputPort("safety_status"),
        "run_enable": safety.GetOutputPort("run_enable"),
    }
    return HardwareController(scenario, state_sub, decoder, estimator, osc, pattern, gate, safety,
                              safety_sub, encoder, publisher, telemetry, gap, source, drive_inputs,
                              outputs, dry_run)


@dc.dataclass
class HardwareDiagram:
    diagram: Diagram
    controller: HardwareController
    lcm: object
    log: BridgeLog | None = None


def build_hardware_diagram(scenario: HardwareScenario, lcm, *, log: BridgeLog | None = None,
                           **kwargs) -> HardwareDiagram:
    """The bridge as its own Diagram: an LcmInterfaceSystem plus `add_hardware_controller`
    (keyword arguments as there).  Exported outputs: the controller's `outputs`; with
    drive="external", inputs mu, omega, x_offset."""
    from pydrake.systems.lcm import LcmInterfaceSystem

    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    ctrl = add_hardware_controller(builder, scenario, lcm, log=log, **kwargs)
    for k, port in ctrl.drive_inputs.items():
        builder.ExportInput(port, k)
    for k, port in ctrl.outputs.items():
        builder.ExportOutput(port, k)
    diagram = builder.Build()
    diagram.set_name("dt_drake_hardware_bridge")
    return HardwareDiagram(diagram, ctrl, lcm, log)


# ------------------------------------------------------------------------------------------
# Real-time run (the `dt-drake bridge` command)
# ------------------------------------------------------------------------------------------
def send_safety_cmd(lcm, channel: str, *, estop: bool = False, reset: bool = False,
                    reason: str = "") -> None:
    """Publish a `dt_lcm.safety_cmd_t` (e-stop or reset) on `channel`."""
    from dt_drake.lcm.dt_lcm import safety_cmd_t

    m = safety_cmd_t()
    m.utime, m.estop, m.reset, m.reason = int(time.time() * 1e6), estop, reset, reason
    lcm.Publish(channel, m.encode(), None)


def run_bridge(scenario: HardwareScenario, lcm_url: str, *, dry_run: bool = False,
               keepalive: bool = False, log_path=None, duration: float | None = None,
               realtime_rate: float = 1.0, print_fn=print) -> dict:
    """Run the bridge against a robot (real time).  Ends after `duration` s (None: until Ctrl-C);
    on the way out (not in a dry run) it sends damping commands for 0.2 s.  Returns a summary."""
    from pydrake.systems.analysis import Simulator

    from dt_drake.lcm.checks import checked_low_state
    from dt_drake.lcm.monitor import ChannelMonitor

    lcm = make_lcm(lcm_url)
    hw = scenario.hardware
    log = BridgeLog(log_path) if log_path else None
    if log is not None:
        log.record(lcm, (CHANNEL_LOW_STATE, hw.safety_channel))
    # Every LowState payload, counted with the subscriber's own checks (which see only the newest
    # payload at each update).
    states = ChannelMonitor(lcm, CHANNEL_LOW_STATE, checked_low_state(hw.check_state_crc))
    d = build_hardware_diagram(scenario, lcm, log=log, dry_run=dry_run, keepalive=keepalive)
    sim = Simulator(d.diagram)
    sim.set_target_realtime_rate(realtime_rate)
    ctx = sim.get_mutable_context()
    ctrl = d.controller
    interrupted = False
    lagged = False
    # Every step's lag behind the pace; an episode past the threshold is kept (a soak tells a
    # watchdog trip of a starved bridge from a false one by it).
    pace = PaceRecord(realtime_rate, hw.pace_lag_threshold)

    def monitor(context):
        pace.update(context.get_time())
        return EventStatus.Succeeded()

    start = time.perf_counter()
    try:
        sim.Initialize()
        start = time.perf_counter()
        pace.restart(ctx.get_time())
        sim.set_monitor(monitor)
        end = math.inf if duration is None else float(duration)
        while ctx.get_time() < end - 1e-9:
            sim.AdvanceTo(min(ctx.get_time() + 0.01, end))
            lag = pace.lag(ctx.get_time())
            if lag > hw.max_realtime_lag and not lagged:
                lagged = True
                _log.error("bridge is %.0f ms behind real time%s", lag * 1e3,
                           "" if dry_run else ": e-stop")
                if not dry_run:  # through the bridge's own e-stop channel (and the log)
                    send_safety_cmd(lcm, hw.safety_channel, estop=True,
                                    reason=f"host too slow: {lag * 1e3:.0f} ms behind real time")
    except KeyboardInterrupt:
        interrupted = True
    finally:
        shutdown_damping = 0
        if not dry_run or keepalive:
            damp = LowCmd.damping(hw.damping_kd).encode()
            for _ in range(int(0.2 / hw.command_period)):
                lcm.Publish(CHANNEL_LOW_CMD, damp, None)
                shutdown_damping += 1
                if log is not None:
                    log.write(CHANNEL_LOW_CMD, damp)
                time.sleep(hw.command_period)
        if log is not None:
            log.close()
    wall = time.perf_counter() - start
    status = ctrl.status(ctx)
    dstat = ctrl.decoder.get_output_port(2).Eval(ctrl.decoder.GetMyContextFromRoot(ctx))
    summary = {
        "simulated_s": ctx.get_time(),
        "fell_behind_real_time": lagged,
        # The largest lag behind the pace (simulated s) and every episode past
        # `hardware.pace_lag_threshold`: [bridge time at its start, its largest lag].
        "max_pace_lag_s": pace.max_lag,
        "pace_lags": pace.episodes,
        "wall_s": wall,
        "interrupted": interrupted,
        "dry_run": dry_run,
        # Commands of the safety layer published to the robot (none in a dry run) ...
        "commands_sent": ctrl.telemetry.sent,
        # ... and damping-only commands: the dry-run keep-alive (one per command period, the
        # publisher's events up to the end time) and the 0.2 s of damping on the way out.
        "keepalive_damping_sent": (int(math.floor(ctx.get_time() / hw.command_period + 1e-9)) + 1
                                   if dry_run and keepalive else 0),
        "shutdown_damping_sent": shutdown_damping,
        "states_fresh": int(dstat[0]),
        "states_rejected": int(dstat[1]),
        "states_stale": int(dstat[2]),
        "tick_gaps": int(dstat[3]),
        "state_payloads": (s := states.snapshot())["received"],
        "state_payloads_rejected": s["rejected_by_reason"],
        **{f"safety_{k}": v for k, v in status.items()},
        "log": str(log_path) if log_path else None,
    }
    return summary


# ------------------------------------------------------------------------------------------
# Replaying a log into the metrics
# ------------------------------------------------------------------------------------------
def read_lcm_log(path) -> list:
    """[(utime, channel, data)] of every event in an LCM log file."""
    import lcm as lcm_module

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"LCM log not found: {path}")
    out = []
    log = lcm_module.EventLog(str(path), "r")
    try:
        for ev in log:
            out.append((ev.timestamp, ev.channel, ev.data))
    finally:
        log.close()
    return out


def metrics_from_lcm_log(path, scenario: HardwareScenario | None = None, *,
                         hardware: HardwareConfig | None = None, period: float = 0.01,
                         terrain=None, min_swing: float = MIN_SWING_S) -> dict:
    """Replay a bridge (or sim-robot) LCM log through the StateEstimator's math into
    `dt_drake.analysis.metrics.episode_metrics`.

    Time base: the LowState `tick` (robot microseconds, unwrapped).  Every valid LowState
    advances an `EstimatorCore` (the live estimator's math with the scenario's hardware
    settings); samples every `period` s give base position (odometry), body angular velocity
    (gyro), joint torques (tauEst), joint velocities, foot forces (contact by the hardware
    threshold), feet in world, and the DCM offset (`dt_drake.builders.recorded_dcm`: the model's CoM, the
    CoP of the loaded feet).  Gaps come from the scenario's terrain (or `terrain`).  A
    touchdown needs `min_swing` s of swing before it (foot-force chatter around the threshold is
    not a stride; the default is the simulation report's debounce, metrics.MIN_SWING_S).
    Returns the metrics dict plus `low_state_messages`, `low_state_rejected`, `low_cmd_messages`,
    `bridge_status_messages`, `damping_status_messages`, `policy_action_messages`, `samples`.
    """
    from dt_drake.core import kinematics
    from dt_drake.analysis import metrics
    from dt_drake.builders.recorded_dcm import dcm_offsets
    from dt_drake.lcm.unitree import LowState, PayloadError
    from dt_drake.systems.low_state_decoder import measurement_from_low_state

    hw = hardware or (scenario.hardware if scenario is not None else HardwareConfig())
    if terrain is None and scenario is not None:
        from dt_drake.core.terrain import TerrainMap

        terrain = TerrainMap.build(scenario.terrain)
    core = estimator_core(hw)
    xs = core.initial()
    events = read_lcm_log(path)
    counts = {"low_state_messages": 0, "low_state_rejected": 0, "low_cmd_messages": 0,
              "bridge_status_messages": 0, "damping_status_messages": 0,
              "policy_action_messages": 0}
    rows = []  # (t, robot_state, gyro, tau, force)
    last_tick = None
    t_us = 0
    next_sample = -math.inf
    for _, channel, data in events:
        if channel == CHANNEL_LOW_CMD:
            counts["low_cmd_messages"] += 1
            continue
        if channel == hw.status_channel:
            from dt_drake.lcm.dt_lcm import bridge_status_t

            counts["bridge_status_messages"] += 1
            try:
                if bridge_status_t.decode(data).mode == 2:
                    counts["damping_status_messages"] += 1
            except ValueError:
                pass
            continue
        if channel == hw.action_channel:
            counts["policy_action_messages"] += 1
            continue
        if channel != CHANNEL_LOW_STATE:
            continue
        counts["low_state_messages"] += 1
        try:
            st = LowState.decode(data)
        except PayloadError:
            counts["low_state_rejected"] += 1
            continue
        if last_tick is None:
            dt = 0.0
        else:
            step = (st.tick - last_tick) % (1 << 32)
            if step == 0:
                continue  # a re-sent state
            t_us += step
            dt = step * 1e-6
        last_tick = st.tick
        m = measurement_from_low_state(st)
        xs = core.step(xs, m, dt if dt > 0 else hw.state_period)
        t = t_us * 1e-6
        if t >= next_sample - 1e-9:
            next_sample = t + period
            rows.append((t, core.robot_state(xs, m), m[4:7].copy(), m[37:49].copy(),
                         core.forces(m)))
    if not rows:
        raise ConfigError(f"{path}: no valid LowState in the log")
    t = np.array([r[0] for r in rows])
    x = np.stack([r[1] for r in rows])
    feet = np.stack([kinematics.feet_in_world(r[robot_state.POS], r[robot_state.QUAT],
                                              r[robot_state.JOINT_Q]) for r in x])
    forces = np.stack([r[4] for r in rows])
    signals = metrics.EpisodeSignals(
        t=t, base_pos=x[:, robot_state.POS], base_ang_vel=np.stack([r[2] for r in rows]),
        joint_torque=np.stack([r[3] for r in rows]), joint_vel=x[:, robot_state.JOINT_V],
        contact_force=forces, foot_pos=feet,
        dcm_offset=dcm_offsets(x, feet, forces, hw.contact_force_threshold, terrain))
    gaps = terrain.gaps if terrain is not None else ()
    out = metrics.episode_metrics(signals, gaps=gaps, contact_threshold=hw.contact_force_threshold,
                                  min_swing=min_swing)
    out.update(counts)
    out["samples"] = len(rows)
    return out
