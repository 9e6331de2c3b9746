"""The hardware bridge: the locomotion controller Diagram talking to a Unitree A1 over LCM.

    LCM_Low_State ──> LcmSubscriberSystem(ReceivedLowState) ──> LowStateDecoder ──measurement──>
        StateEstimator ──robot_state──> (GapSensor, policy) ─┐
    drive (open loop | external | PolicySystem) ──mu, omega, x_offset──> DriveGate ──> OscillatorNetwork
        ──cpg_state──> PatternFormation ──joint_targets──> SafetyLayer ──motor_command──>
        LowCmdEncoder ──low_cmd──> LcmPublisherSystem(LowCmd) ──> LCM_Low_Cmd
    DT_SAFETY_CMD ──> LcmSubscriberSystem(GuardedSafetyCmd) ──> SafetyLayer
    BridgeTelemetry: bridge_status_t on DT_BRIDGE_STATUS, LowCmd / drive records in the log.

The same scenario YAML as simulation, plus a `hardware:` section (`HardwareConfig`) and,
for `dt-drake sim-robot`, a `sim_robot:` section (`dt_drake.sim_robot.SimRobotConfig`); load it
with `load_hardware_scenario` (schema `HardwareScenario`, a `Scenario` subclass).

The A1 side is Unitree SDK v3.3's `lcm_server` (payloads are the SDK's packed C structs, see
`dt_drake.lcm.unitree`) or `dt_drake.sim_robot.SimRobot` (the same interface, simulated).  In a
real run the Diagram is simulated with target_realtime_rate 1 (`run_bridge`); an
`LcmInterfaceSystem` pumps `HandleSubscriptions` at every step.  Tests put a SimRobot and the
controller in one Diagram on one `DrakeLcm("memq://")` and step it in simulated time.
"""


import dataclasses as dc
import logging
import math
import re
import threading
import time
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, Multiplexer, PassThrough

from dt_drake import a1, robot_state
from dt_drake.analysis.metrics import MIN_SWING_S
from dt_drake.config import ConfigError, require, require_finite
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, DAMPING_KD, LowCmd
from dt_drake.scenario import Scenario, load_scenario
from dt_drake.sim_robot import SimRobotConfig
from dt_drake.systems.policy_system import add_policy_system  # noqa: F401  (part of this API)
from dt_drake.systems.safety_layer import SafetyLimits
from dt_drake.systems.state_estimator import ESTIMATORS

_log = logging.getLogger("dt_drake.hardware")

COMMAND_RATES = (500.0, 1000.0)
LCM_SCHEMES = ("udpm", "memq", "tcpq")
DEFAULT_ROBOT_URL = "udpm://239.255.76.67:7667?ttl=0"  # LCM's default; lcm_server uses it
DRIVES = ("open_loop", "external", "policy")


@dc.dataclass
class HardwareConfig:
    """The bridge's settings (the scenario's `hardware:` section)."""

    # LCM URL; empty means it must come from `--lcm-url`.  The A1's lcm_server uses LCM's default
    # udpm://239.255.76.67:7667?ttl=0 on the PC wired to the robot.
    lcm_url: str = ""
    # LowCmd rate, Hz: 500 (the SDK examples' and lcm_server's 2 ms loop) or 1000 (A1's maximum).
    command_rate: float = 500.0
    # Expected LowState period, s (tick steps over 1.5 x this count as gaps / drops).
    state_period: float = 0.002
    # No fresh LowState for this long -> damping, latched until a reset (s).
    watchdog_timeout: float = 0.020
    # |roll| or |pitch| of the IMU attitude beyond these -> damping (rad).
    roll_limit: float = 0.6
    pitch_limit: float = 0.6
    # Soft start: smoothstep from the measured joints to the stance with the soft gains, then the
    # gains blend to the scenario's pd gains over the ramp, then the CPG starts.
    soft_start_duration: float = 2.0
    soft_start_gain_ramp: float = 0.5
    soft_kp: float = 20.0
    soft_kd: float = 0.5
    # Damping mode: servo mode, Kp = 0, Kd = damping_kd (N m s/rad), dq target 0.
    damping_kd: float = DAMPING_KD
    # Worst-case motor torque |tau| + Kp |q_cmd - q| + Kd |dq_cmd - dq| for the measured state is
    # kept under torque_limit * power_level / 10 (power_level 1..10, the SDK's PowerProtect).
    torque_limit: float = a1.EFFORT_LIMIT
    power_level: int = 10
    kp_max: float = 200.0
    kd_max: float = 10.0
    # Largest change of a joint target per command tick, rad (the SDK's PositionProtect).
    jump_limit: float = 0.087
    # Foot forces in newtons = max(footForce - foot_force_offset, 0) * foot_force_scale; the A1's
    # sensors read raw counts (calibrate on your robot), the simulated robot sends newtons.
    foot_force_scale: float = 1.0
    foot_force_offset: float = 0.0
    # Foot contact when that force exceeds this, N.
    contact_force_threshold: float = 20.0
    # "complementary" (leg kinematics + accelerometer) or "kinematic" (legs only).
    estimator: str = "complementary"
    velocity_time_constant: float = 0.05
    # Odometry x axis along the robot's heading at start-up (the IMU yaw is arbitrary).
    zero_initial_yaw: bool = True
    # DriveGate: phase pull to a four-feet-down stance while not running, 1/s.
    hold_gain: float = 10.0
    safety_channel: str = "DT_SAFETY_CMD"
    status_channel: str = "DT_BRIDGE_STATUS"
    action_channel: str = "DT_POLICY_ACTION"
    status_rate: float = 50.0
    action_rate: float = 100.0
    # A real-time run whose simulated time falls this far behind the wall clock e-stops itself.
    max_realtime_lag: float = 0.05

    @property
    def command_period(self) -> float:
        return 1.0 / self.command_rate

    def effective_torque_limit(self) -> float:
        return self.torque_limit * self.power_level / 10.0

    def validate(self, prefix: str = "hardware") -> None:
        if self.lcm_url:
            check_lcm_url(self.lcm_url, f"{prefix}.lcm_url")
        require(self.command_rate in COMMAND_RATES, f"{prefix}.command_rate",
                f"expected one of {COMMAND_RATES} Hz, got {self.command_rate}")
        positive = ("state_period", "watchdog_timeout", "roll_limit", "pitch_limit", "soft_kp",
                    "foot_force_scale",
                    "damping_kd", "torque_limit", "kp_max", "kd_max", "jump_limit",
                    "velocity_time_constant", "status_rate", "action_rate", "max_realtime_lag")
        for name in positive:
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v > 0, f"{prefix}.{name}", f"must be > 0, got {v}")
        for name in ("soft_start_duration", "soft_start_gain_ramp", "soft_kd", "hold_gain",
                     "contact_force_threshold", "foot_force_offset"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v >= 0, f"{prefix}.{name}", f"must be >= 0, got {v}")
        require(self.soft_start_duration > 0, f"{prefix}.soft_start_duration",
                f"must be > 0 s, got {self.soft_start_duration}")
        require(self.torque_limit <= a1.EFFORT_LIMIT, f"{prefix}.torque_limit",
                f"must be <= the A1's {a1.EFFORT_LIMIT} N m, got {self.torque_limit}")
        require(1 <= self.power_level <= 10, f"{prefix}.power_level",
                f"must be 1..10 (10 % .. 100 %), got {self.power_level}")
        require(self.watchdog_timeout >= 2 * self.command_period, f"{prefix}.watchdog_timeout",
                f"must cover at least two command periods ({2 * self.command_period} s)")
        require(self.jump_limit <= 0.5, f"{prefix}.jump_limit",
                f"must be <= 0.5 rad, got {self.jump_limit}")
        require(self.soft_kp <= self.kp_max and self.soft_kd <= self.kd_max, f"{prefix}.soft_kp",
                "soft gains must be within kp_max / kd_max")
        require(self.estimator in ESTIMATORS, f"{prefix}.estimator",
                f"expected one of {ESTIMATORS}, got {self.estimator!r}")
        for name in ("safety_channel", "status_channel", "action_channel"):
            v = getattr(self, name)
            require(bool(v) and v not in (CHANNEL_LOW_CMD, CHANNEL_LOW_STATE), f"{prefix}.{name}",
                    f"must be a non-empty channel other than the robot's, got {v!r}")


@dc.dataclass
class HardwareScenario(Scenario):
    """A `Scenario` with the bridge's `hardware:` and the simulated robot's `sim_robot:` sections."""

    hardware: HardwareConfig = dc.field(default_factory=HardwareConfig)
    sim_robot: SimRobotConfig = dc.field(default_factory=SimRobotConfig)

    def validate(self) -> None:
        super().validate()
        self.hardware.validate("hardware")
        self.sim_robot.validate("sim_robot")
        require(self.pd.kp <= self.hardware.kp_max and self.pd.kd <= self.hardware.kd_max, "pd",
                f"gains ({self.pd.kp}, {self.pd.kd}) exceed hardware.kp_max / kd_max "
                f"({self.hardware.kp_max}, {self.hardware.kd_max})")


def load_hardware_scenario(path=None, overrides=()) -> HardwareScenario:
    """`load_scenario` with the `HardwareScenario` schema (ConfigError names a bad key)."""
    return load_scenario(path, overrides, HardwareScenario)


def safety_limits(scenario: HardwareScenario) -> SafetyLimits:
    hw = scenario.hardware
    return SafetyLimits(
        period=hw.command_period, watchdog_timeout=hw.watchdog_timeout, roll_limit=hw.roll_limit,
        pitch_limit=hw.pitch_limit, soft_start_duration=hw.soft_start_duration,
        soft_start_gain_ramp=hw.soft_start_gain_ramp, soft_kp=hw.soft_kp, soft_kd=hw.soft_kd,
        run_kp=scenario.pd.kp, run_kd=scenario.pd.kd, kp_max=hw.kp_max, kd_max=hw.kd_max,
        damping_kd=hw.damping_kd, torque_limit=hw.effective_torque_limit(),
        jump_limit=hw.jump_limit)


def estimator_core(hw: HardwareConfig):
    from dt_drake.systems.state_estimator import EstimatorCore

    return EstimatorCore(hw.estimator, hw.contact_force_threshold, hw.velocity_time_constant,
                         hw.zero_initial_yaw, force_scale=hw.foot_force_scale,
                         force_offset=hw.foot_force_offset)


# ------------------------------------------------------------------------------------------
# LCM
# ------------------------------------------------------------------------------------------
_UDPM = re.compile(r"^udpm://(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3}):(\d{1,5})(\?[\w=&.]*)?$")


def check_lcm_url(url: str, key: str = "--lcm-url") -> str:
    """Raise ConfigError unless `url` is a usable LCM URL (udpm with a multicast address and a
    port, memq, or tcpq).  DrakeLcm itself only prints an error for a bad URL and continues."""
    require(isinstance(url, str) and "://" in url, key,
            f"expected an LCM URL such as memq:// or {DEFAULT_ROBOT_URL}, got {url!r}")
    scheme = url.split("://", 1)[0]
    require(scheme in LCM_SCHEMES, key, f"unsupported LCM provider {scheme!r} in {url!r}; "
            f"expected one of {', '.join(s + '://' for s in LCM_SCHEMES)}")
    if scheme == "udpm":
        m = _UDPM.match(url)
        require(m is not None, key, f"expected udpm://A.B.C.D:PORT[?ttl=N], got {url!r}")
        octets = [int(g) for g in m.groups()[:4]]
        require(all(o <= 255 for o in octets) and 224 <= octets[0] <= 239, key,
                f"{url!r}: not a multicast address (224.0.0.0 .. 239.255.255.255)")
        require(0 < int(m.group(5)) < 65536, key, f"{url!r}: port out of range")
    return url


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


def add_state_estimation(builder: DiagramBuilder, low_state_port, hw: HardwareConfig | None = None,
                         *, prefix: str = "", period: float | None = None):
    """LowStateDecoder + StateEstimator fed by any abstract LowState output port: an
    LcmSubscriberSystem (the bridge) or a simulated robot's `low_state` port (judge a policy on
    estimated instead of true state in simulation).  Returns (decoder, estimator); the
    estimator's robot_state (37), contact_forces and foot_contact ports match the simulation's."""
    from dt_drake.systems.low_state_decoder import LowStateDecoder
    from dt_drake.systems.state_estimator import StateEstimator

    hw = hw or HardwareConfig()
    period = period or hw.command_period
    decoder = builder.AddNamedSystem(prefix + "low_state_decoder",
                                     LowStateDecoder(period, hw.state_period))
    estimator = builder.AddNamedSystem(prefix + "state_estimator",
                                       StateEstimator(period, estimator_core(hw)))
    builder.Connect(low_state_port, decoder.GetInputPort("low_state"))
    builder.Connect(decoder.GetOutputPort("measurement"), estimator.GetInputPort("measurement"))
    return decoder, estimator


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
    from dt_drake.systems.low_state_decoder import ReceivedLowState
    from dt_drake.systems.open_loop_drive import OpenLoopDrive
    from dt_drake.systems.oscillator_network import OscillatorNetwork
    from dt_drake.systems.pattern_formation import PatternFormation
    from dt_drake.systems.safety_layer import GuardedSafetyCmd, SafetyLayer
    from dt_drake.terrain import TerrainMap

    if drive is None:
        drive = "policy" if scenario.policy else "open_loop"
    if drive not in DRIVES:
        raise ConfigError(f"drive: expected one of {DRIVES}, got {drive!r}")
    scenario.validate()
    loaded = None
    if policy is None and drive == "policy":
        from dt_drake.diagram import with_policy_cpg
        from dt_drake.policy import load_policy

        if not scenario.policy:
            raise ConfigError("policy: drive 'policy' needs scenario.policy (a run or a .zip)")
        loaded = load_policy(scenario.policy)
        scenario = with_policy_cpg(scenario, loaded)
        scenario.validate()
    hw = scenario.hardware
    period = hw.command_period
    name = (lambda s: prefix + s)

    def add(n, system):
        return builder.AddNamedSystem(name(n), system)

    state_sub = add("low_state_subscriber",
                    LcmSubscriberSystem.Make(CHANNEL_LOW_STATE, ReceivedLowState, lcm))
    decoder, estimator = add_state_estimation(builder, state_sub.get_output_port(), hw,
                                              prefix=prefix)
    rs = estimator.GetOutputPort("robot_state")

    osc = add("oscillator_network", OscillatorNetwork(scenario.cpg))
    pattern = add("pattern_formation", PatternFormation(scenario.pattern))
    gate = add("drive_gate", DriveGate(hw.hold_gain))
    builder.Connect(osc.get_output_port(), pattern.GetInputPort("cpg_state"))
    builder.Connect(osc.get_output_port(), gate.GetInputPort("cpg_state"))
    builder.Connect(gate.GetOutputPort("mu"), osc.GetInputPort("mu"))
    builder.Connect(gate.GetOutputPort("omega"), osc.GetInputPort("omega"))
    builder.Connect(gate.GetOutputPort("x_offset"), pattern.GetInputPort("x_offset"))

    terrain = TerrainMap.build(scenario.terrain)
    gap = add("gap_sensor", GapSensor(terrain))
    builder.Connect(rs, gap.GetInputPort("robot_state"))
    observations = {
        "robot_state": rs,
        "foot_contact": estimator.GetOutputPort("foot_contact"),
        "contact_forces": estimator.GetOutputPort("contact_forces"),
        "cpg_state": osc.get_output_port(),
        **{gap.get_output_port(i).get_name(): gap.get_output_port(i)
           for i in range(gap.num_output_ports())},
    }

    drive_inputs = {}
    if policy is not None:
        source = None
        ports = policy(builder, observations)
        missing = {"mu", "omega", "x_offset"} - set(ports)
        if missing:
            raise ConfigError(f"policy: the factory returned no port for {sorted(missing)}")
    elif loaded is not None:
        ports = add_policy_system(builder, loaded, observations, name=name("policy"),
                                  v_des=scenario.v_des)
        source = ports["system"]
    elif drive == "open_loop":
        source = add("open_loop_drive", OpenLoopDrive(scenario.drive))
        builder.Connect(osc.get_output_port(), source.GetInputPort("cpg_state"))
        ports = {k: source.GetOutputPort(k) for k in ("mu", "omega", "x_offset")}
    else:
        source = None
        ports = {}
        for k in ("mu", "omega", "x_offset"):
            p = add(f"drive_{k}", PassThrough(4))
            drive_inputs[k] = p.get_input_port()
            ports[k] = p.get_output_port()
    for k in ("mu", "omega", "x_offset"):
        builder.Connect(ports[k], gate.GetInputPort(k))
    raw_drive = add("drive_mux", Multiplexer([4, 4, 4]))
    fed_drive = add("fed_drive_mux", Multiplexer([4, 4, 4]))
    for i, k in enumerate(("mu", "omega", "x_offset")):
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
    builder.Connect(decoder.GetOutputPort("decoder_status"), telemetry.GetInputPort("decoder_status"))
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

    lcm = make_lcm(lcm_url)
    hw = scenario.hardware
    log = BridgeLog(log_path) if log_path else None
    if log is not None:
        log.record(lcm, (CHANNEL_LOW_STATE, hw.safety_channel))
    d = build_hardware_diagram(scenario, lcm, log=log, dry_run=dry_run, keepalive=keepalive)
    sim = Simulator(d.diagram)
    sim.set_target_realtime_rate(realtime_rate)
    ctx = sim.get_mutable_context()
    ctrl = d.controller
    interrupted = False
    lagged = False
    start = time.perf_counter()
    try:
        sim.Initialize()
        start, t0 = time.perf_counter(), ctx.get_time()
        end = math.inf if duration is None else float(duration)
        while ctx.get_time() < end - 1e-9:
            sim.AdvanceTo(min(ctx.get_time() + 0.01, end))
            lag = (time.perf_counter() - start) * realtime_rate - (ctx.get_time() - t0)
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
    threshold), feet in world, and the DCM offset (`dt_drake.analysis.dcm`: the model's CoM, the
    CoP of the loaded feet).  Gaps come from the scenario's terrain (or `terrain`).  A
    touchdown needs `min_swing` s of swing before it (foot-force chatter around the threshold is
    not a stride; the default is the simulation report's debounce, metrics.MIN_SWING_S).
    Returns the metrics dict plus `low_state_messages`, `low_state_rejected`, `low_cmd_messages`,
    `bridge_status_messages`, `damping_status_messages`, `policy_action_messages`, `samples`.
    """
    from dt_drake import kinematics
    from dt_drake.analysis import metrics
    from dt_drake.analysis.dcm import dcm_offsets
    from dt_drake.lcm.unitree import LowState, PayloadError
    from dt_drake.systems.low_state_decoder import measurement_from_low_state

    hw = hardware or (scenario.hardware if scenario is not None else HardwareConfig())
    if terrain is None and scenario is not None:
        from dt_drake.terrain import TerrainMap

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
