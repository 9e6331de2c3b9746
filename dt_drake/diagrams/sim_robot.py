"""A simulated A1 behind the same LCM interface as Unitree's `lcm_server` (SDK v3.3, low level).

    LCM_Low_Cmd ──> LcmSubscriberSystem(ReceivedLowCmd) ──> UnitreeMotors ──actuation──> plant
    plant ──robot_state, contact──> LowStateSender ──> LCM_Low_State (and its `low_state` port)

The MultibodyPlant A1 (the scenario's model and terrain, `dt_drake.builders.plant`) gets no
in-plant PD: the motors' law runs in `UnitreeMotors` (`dt_drake.systems.unitree_motors`) at the
plant rate (1 kHz),

    tau = clamp(tau_ff + Kp (q_cmd - q) + Kd (dq_cmd - dq), +-33.5 N m)

per motor in servo mode 0x0A (q_cmd = PosStopF drops the position term, dq_cmd = VelStopF the
velocity term); mode 0x00 and a lost command stream (no LowCmd for `command_timeout`, 20 ms, as
the robot side does) give damping, tau = -damping_kd dq.  `LowStateSender`
(`dt_drake.systems.low_state_sender`) publishes LowState at `state_rate`: IMU quaternion
(w, x, y, z), gyro in the body frame, accelerometer = specific force in the body frame (at rest
+g on z), rpy, motor q / dq / tauEst (the applied torque), foot
normal forces in newtons (int16), tick = simulated microseconds.  Optional latency and drops of
each direction are seeded and deterministic.

Its settings are the scenario's `sim_robot:` section (`dt_drake.core.hardware_config.SimRobotConfig`).
`SimRobot.add_to_builder(builder, lcm, scenario, config)` puts it into any builder, so a test can
run it and the hardware controller in ONE Diagram on one DrakeLcm("memq://") (the Diagram's
LcmInterfaceSystem delivers the messages at every step); `build_closed_loop` does exactly that.
`run_sim_robot` is the `dt-drake sim-robot` command (real time, any LCM URL).
"""


import dataclasses as dc
import math
import sys
import time

import numpy as np

from dt_drake.core import atomic_file, robot_state
from dt_drake.builders.plant import (add_a1_plant, initial_robot_state as standing_pose,
                                     set_default_pose)
from dt_drake.core.config import ConfigError
from dt_drake.diagrams.hardware import BridgeLog, add_hardware_controller, make_lcm
from dt_drake.core.hardware_config import SimRobotConfig
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE
from dt_drake.systems.command_monitor import LIMITS, RECORD, RECORD_JOINT, CommandMonitor
from dt_drake.systems.contact_sensor import ContactSensor
from dt_drake.systems.low_state_sender import LowStateSender
from dt_drake.systems.unitree_motors import ReceivedLowCmd, UnitreeMotors


def initial_robot_state(scenario, config: SimRobotConfig) -> np.ndarray:
    """Standing at the CPG's first foot targets (as `LocomotionDiagram.initial_robot_state`), or
    at `config.initial_joint_q`; feet 2 mm above the ground unless `initial_base_height`."""
    from dt_drake.systems.oscillator_network import OscillatorNetwork

    return standing_pose(scenario, OscillatorNetwork(scenario.cpg).default_state,
                         joint_q=config.initial_joint_q, base_height=config.initial_base_height)


@dc.dataclass
class SimRobot:
    """Handles to a simulated A1 inside a builder."""

    plant: object
    scene_graph: object
    model: object
    terrain: object
    motors: UnitreeMotors
    sender: LowStateSender
    contact: object
    command_subscriber: object
    robot_state_port: object
    state_permutation: np.ndarray
    config: SimRobotConfig
    scenario: object

    @classmethod
    def add_to_builder(cls, builder, lcm, scenario, config: SimRobotConfig | None = None, *,
                       prefix: str = "robot_", command_port=None) -> "SimRobot":
        """Add the plant, terrain, motors and LowState sender to `builder`, talking over `lcm`
        (no LcmInterfaceSystem: add one per lcm to the diagram).  The plant's default state is
        the initial pose (`initial_robot_state`).  Without LCM (`lcm=None`) the motors take
        their LowCmd from `command_port` (an abstract LowCmd output port) and nothing is
        published; the sender's `low_state` port still carries every LowState built."""
        from pydrake.systems.lcm import LcmSubscriberSystem

        config = config or getattr(scenario, "sim_robot", None) or SimRobotConfig()
        config.validate()
        scenario.validate()
        a1p = add_a1_plant(builder, scenario, pd_gains=False, plant_name=prefix + "plant",
                           layout_name=prefix + "state_layout")
        plant, model = a1p.plant, a1p.model
        dt = scenario.plant_config.time_step
        rs = a1p.robot_state
        if command_port is None:
            if lcm is None:
                raise ConfigError("SimRobot: give an lcm or a command_port")
            sub = builder.AddNamedSystem(
                prefix + "low_cmd_subscriber",
                LcmSubscriberSystem.Make(CHANNEL_LOW_CMD, ReceivedLowCmd, lcm))
            command_port = sub.get_output_port()
        else:
            sub = None
        motors = builder.AddNamedSystem(prefix + "motors", UnitreeMotors(config, dt))
        builder.Connect(command_port, motors.GetInputPort("low_cmd"))
        builder.Connect(rs, motors.GetInputPort("robot_state"))
        builder.Connect(motors.GetOutputPort("actuation"), plant.get_actuation_input_port(model))
        contact = builder.AddNamedSystem(prefix + "contact_sensor", ContactSensor(plant))
        builder.Connect(plant.get_contact_results_output_port(),
                        contact.GetInputPort("contact_results"))
        sender = builder.AddNamedSystem(prefix + "low_state_sender", LowStateSender(lcm, config))
        builder.Connect(rs, sender.GetInputPort("robot_state"))
        builder.Connect(contact.GetOutputPort("contact_forces"),
                        sender.GetInputPort("contact_forces"))
        builder.Connect(motors.GetOutputPort("actuation"), sender.GetInputPort("motor_torque"))

        set_default_pose(plant, initial_robot_state(scenario, config))
        return cls(plant, a1p.scene_graph, model, a1p.terrain, motors, sender, contact, sub, rs,
                   a1p.state_permutation, config, scenario)

    # ------------------------------------------------------------------------------ helpers
    def set_state_stream(self, root_context, enabled: bool) -> None:
        """Stop (False) or resume the LowState stream, as a cut cable would."""
        self.sender.set_enabled(self.sender.GetMyMutableContextFromRoot(root_context), enabled)

    def robot_state(self, root_context) -> np.ndarray:
        """The true state (37, robot_state layout)."""
        return self._eval_rs(root_context)

    def _eval_rs(self, root_context) -> np.ndarray:
        plant_x = self.plant.GetPositionsAndVelocities(
            self.plant.GetMyContextFromRoot(root_context))
        return plant_x[self.state_permutation]

    def set_robot_state(self, root_context, x: np.ndarray) -> None:
        plant_x = np.empty(robot_state.SIZE)
        plant_x[self.state_permutation] = x
        self.plant.SetPositionsAndVelocities(self.plant.GetMyMutableContextFromRoot(root_context),
                                             plant_x)

    def base_position(self, root_context) -> np.ndarray:
        return self._eval_rs(root_context)[robot_state.POS]

    def motor_status(self, root_context) -> np.ndarray:
        return self.motors.GetOutputPort("motor_status").Eval(
            self.motors.GetMyContextFromRoot(root_context))


@dc.dataclass
class ClosedLoop:
    diagram: object
    robot: SimRobot
    controller: object
    lcm: object


def build_closed_loop(scenario, lcm, *, sim_config: SimRobotConfig | None = None, log=None,
                      **controller_kwargs) -> ClosedLoop:
    """The simulated robot and the hardware controller in ONE Diagram sharing `lcm` (memq:// in
    tests).  With drive="external" the Diagram exports inputs mu, omega, x_offset."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.lcm import LcmInterfaceSystem

    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    robot = SimRobot.add_to_builder(builder, lcm, scenario, sim_config)
    ctrl = add_hardware_controller(builder, scenario, lcm, log=log, **controller_kwargs)
    for k, port in ctrl.drive_inputs.items():
        builder.ExportInput(port, k)
    diagram = builder.Build()
    diagram.set_name("dt_drake_sim_robot_closed_loop")
    return ClosedLoop(diagram, robot, ctrl, lcm)


NO_COMMAND_WARNING = 1.0  # s without a LowCmd before `dt-drake sim-robot` warns
# Any message on this channel sets the simulated robot back on its feet where it is (an operator
# lifting a fallen robot; `dt-drake soak` uses it), at the next 50 ms of the run.
LIFT_CHANNEL = "DT_SIM_ROBOT_LIFT"


def lift(robot: SimRobot, root_context) -> None:
    """Stand `robot` in its initial pose at its current x, y (heading +x, at rest)."""
    x = initial_robot_state(robot.scenario, robot.config)
    x[robot_state.POS][:2] = robot.base_position(root_context)[:2]
    robot.set_robot_state(root_context, x)


def add_command_monitor(builder, robot: SimRobot, record_rows: int = 0) -> CommandMonitor:
    """A CommandMonitor on `robot`'s command subscriber, true state and motors, every plant
    step (record_rows: its record's preallocated rows)."""
    c = robot.config
    monitor = builder.AddNamedSystem("robot_command_monitor", CommandMonitor(
        robot.scenario.plant_config.time_step, c.torque_limit, c.damping_kd, record_rows))
    builder.Connect(robot.command_subscriber.get_output_port(), monitor.GetInputPort("low_cmd"))
    builder.Connect(robot.robot_state_port, monitor.GetInputPort("robot_state"))
    builder.Connect(robot.motors.GetOutputPort("actuation"), monitor.GetInputPort("actuation"))
    builder.Connect(robot.motors.GetOutputPort("motor_status"),
                    monitor.GetInputPort("motor_status"))
    return monitor


def run_sim_robot(scenario, lcm_url: str, *, duration: float | None = None, log_path=None,
                  realtime_rate: float = 1.0, record_path=None) -> dict:
    """`dt-drake sim-robot`: the simulated A1 alone on `lcm_url`, in real time.  Every applied
    command is checked against the A1's limits (`CommandMonitor`, in the summary); with
    `record_path` (needs `duration`) its per-step record goes to that .npz file."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.lcm import LcmInterfaceSystem

    from dt_drake.lcm.checks import SealedLowCmd
    from dt_drake.lcm.monitor import ChannelMonitor

    if record_path is not None and duration is None:
        raise ConfigError("--record needs --duration (its rows are allocated at the start)")
    lcm = make_lcm(lcm_url)
    log = BridgeLog(log_path) if log_path else None
    if log is not None:
        log.record(lcm, (CHANNEL_LOW_STATE, CHANNEL_LOW_CMD))
    commands = ChannelMonitor(lcm, CHANNEL_LOW_CMD, SealedLowCmd)  # every payload, counted
    lifts = []
    lcm.Subscribe(LIFT_CHANNEL, lambda data: lifts.append(None))
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    robot = SimRobot.add_to_builder(builder, lcm, scenario)
    step = scenario.plant_config.time_step
    monitor = add_command_monitor(
        builder, robot, int(math.ceil(duration / step)) + 2 if record_path is not None else 0)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.set_target_realtime_rate(realtime_rate)
    ctx = sim.get_mutable_context()
    interrupted = False
    start = time.perf_counter()
    silent_warned = False
    lifted = 0
    try:
        sim.Initialize()
        end = math.inf if duration is None else float(duration)
        while ctx.get_time() < end - 1e-9:
            sim.AdvanceTo(min(ctx.get_time() + 0.05, end))
            if len(lifts) > lifted:
                lifted = len(lifts)
                lift(robot, ctx)
            status = robot.motor_status(ctx)
            silent = ctx.get_time() - (status[5] if status[0] else 0.0)
            if silent >= NO_COMMAND_WARNING and not silent_warned:
                silent_warned = True
                print(f"warning: no LowCmd for {silent:.1f} s on {lcm_url} "
                      f"({int(status[0])} received so far): the motors are damping; is the "
                      "bridge running on the same LCM URL?", file=sys.stderr, flush=True)
            elif silent < NO_COMMAND_WARNING:
                silent_warned = False
    except KeyboardInterrupt:
        interrupted = True
    except RuntimeError as e:
        raise ConfigError(f"sim-robot stopped at t = {ctx.get_time():.3f} s: {e}") from None
    finally:
        if log is not None:
            log.close()
        if record_path is not None:
            with atomic_file.replacing(record_path, "wb") as f:
                np.savez(f, t=monitor.times[:monitor.rows], joint=RECORD_JOINT,
                         **{k: monitor.record[:monitor.rows, i] for i, k in enumerate(RECORD)})
    ms = robot.motor_status(ctx)
    ss = robot.sender.GetOutputPort("sender_status").Eval(robot.sender.GetMyContextFromRoot(ctx))
    return {
        "simulated_s": ctx.get_time(),
        "wall_s": time.perf_counter() - start,
        "interrupted": interrupted,
        "base_position": robot.base_position(ctx).tolist(),
        "commands_received": int(ms[0]),
        "commands_rejected": int(ms[1]),
        "command_lost_at_end": bool(ms[4]),
        "states_published": int(ss[1]),
        "command_payloads": (c := commands.snapshot())["received"],
        "command_payloads_rejected": c["rejected_by_reason"],
        "limit_violations": {k: monitor.counts[k] for k in LIMITS},
        "commands_checked": monitor.counts["commands"],
        "lifted": lifted,
        "saturated_ticks": monitor.saturated_ticks,
        "max_demanded_torque": monitor.max_demand,
        "log": str(log_path) if log_path else None,
        "record": str(record_path) if record_path else None,
    }
