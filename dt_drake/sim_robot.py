"""A simulated A1 behind the same LCM interface as Unitree's `lcm_server` (SDK v3.3, low level).

    LCM_Low_Cmd ──> LcmSubscriberSystem(ReceivedLowCmd) ──> UnitreeMotors ──actuation──> plant
    plant ──robot_state, contact──> LowStateSender ──> LCM_Low_State (and its `low_state` port)

The MultibodyPlant A1 (the scenario's model and terrain) gets no in-plant PD: the motors' law
runs in `UnitreeMotors` at the plant rate (1 kHz),

    tau = clamp(tau_ff + Kp (q_cmd - q) + Kd (dq_cmd - dq), +-33.5 N m)

per motor in servo mode 0x0A (q_cmd = PosStopF drops the position term, dq_cmd = VelStopF the
velocity term); mode 0x00 and a lost command stream (no LowCmd for `command_timeout`, 20 ms, as
the robot side does) give damping, tau = -damping_kd dq.  `LowStateSender` publishes LowState at
`state_rate`: IMU quaternion (w, x, y, z), gyro in the body frame, accelerometer = specific force
in the body frame (at rest +9.81 on z), rpy, motor q / dq / tauEst (the applied torque), foot
normal forces in newtons (int16), tick = simulated microseconds.  Optional latency and drops of
each direction are seeded and deterministic.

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
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake import a1, cpg, kinematics, robot_state
from dt_drake.config import ConfigError, require, require_finite
from dt_drake.lcm.unitree import (CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, DAMPING_KD, LOW_LEVEL,
                                  MODE_SERVO, NO_MESSAGE, NUM_USED_MOTORS, POS_STOP_F, VEL_STOP_F,
                                  GuardedLowCmd, LowCmd, LowState, guarded)
from dt_drake.systems.shared_value import Shared, shared_copies
from dt_drake.systems.state_estimator import roll_pitch, rotation, yaw

#: Message classes whose Drake copies share the instance (they are never modified).
ReceivedLowCmd = shared_copies(GuardedLowCmd)
SentLowState = shared_copies(LowState)
_NoState = shared_copies(guarded(LowState))  # default-constructed: valid False, NO_MESSAGE

GRAVITY = 9.81
_MASK_SIZE = 1 << 16
_NOISE_ROWS = 1 << 14  # the sensor noise repeats after this many LowStates (16 s at 1 kHz)


@dc.dataclass
class SimRobotConfig:
    """The simulated robot's settings (the scenario's `sim_robot:` section)."""

    # LowState publish rate, Hz (lcm_server's loop is 500 Hz; the motors always run at 1 kHz).
    state_rate: float = 1000.0
    # No LowCmd for this long -> damping (the robot side's behaviour), s.
    command_timeout: float = 0.020
    # Damping of a lost command stream and of motor mode 0x00, N m s/rad.
    damping_kd: float = DAMPING_KD
    torque_limit: float = a1.EFFORT_LIMIT
    # Extra one-way delays (rounded to whole plant steps / state periods), s.
    command_latency: float = 0.0
    state_latency: float = 0.0
    # Fraction of messages dropped in each direction (deterministic given `seed`).
    command_drop_rate: float = 0.0
    state_drop_rate: float = 0.0
    seed: int = 0
    # False: the robot publishes no LowState (a dead link; see SimRobot.set_state_stream).
    publish_state: bool = True
    # Initial joints (12, A1 order); empty: the CPG's first stance as in simulation.
    initial_joint_q: list[float] = dc.field(default_factory=list)
    # Initial base height, m; 0: the feet 2 mm above the ground.
    initial_base_height: float = 0.0
    # Sensor errors of the LowState (none by default): white noise per sample (std) and a constant
    # bias, in the IMU's body frame; encoder noise on the joint angles.  Deterministic given `seed`.
    gyro_noise_std: float = 0.0  # rad/s
    gyro_bias: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad/s
    accel_noise_std: float = 0.0  # m/s^2
    accel_bias: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # m/s^2
    encoder_noise_std: float = 0.0  # rad

    def validate(self, prefix: str = "sim_robot") -> None:
        for name in ("state_rate", "command_timeout", "damping_kd", "torque_limit"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v > 0, f"{prefix}.{name}", f"must be > 0, got {v}")
        require(self.state_rate <= 1000.0, f"{prefix}.state_rate", "must be <= 1000 Hz")
        for name in ("command_latency", "state_latency", "initial_base_height", "gyro_noise_std",
                     "accel_noise_std", "encoder_noise_std"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v >= 0, f"{prefix}.{name}", f"must be >= 0, got {v}")
        for name in ("command_drop_rate", "state_drop_rate"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(0 <= v < 1, f"{prefix}.{name}", f"must be in [0, 1), got {v}")
        for name in ("gyro_bias", "accel_bias"):
            v = list(getattr(self, name))
            require(len(v) == 3, f"{prefix}.{name}", f"needs 3 values (x, y, z), got {len(v)}")
            require_finite(v, f"{prefix}.{name}")
        if self.initial_joint_q:
            require(len(self.initial_joint_q) == 12, f"{prefix}.initial_joint_q",
                    f"needs 12 values (A1 joint order), got {len(self.initial_joint_q)}")
            require_finite(list(self.initial_joint_q), f"{prefix}.initial_joint_q")
            q = np.asarray(self.initial_joint_q)
            require(bool(((q >= a1.Q_MIN) & (q <= a1.Q_MAX)).all()), f"{prefix}.initial_joint_q",
                    "outside the A1 joint limits")


def _drop_mask(rate: float, seed: int, stream: int) -> np.ndarray:
    if rate <= 0:
        return np.zeros(_MASK_SIZE, bool)
    return np.random.default_rng([seed, stream]).random(_MASK_SIZE) < rate


def _sensor_errors(config: SimRobotConfig) -> np.ndarray | None:
    """(_NOISE_ROWS, 18) per-sample errors (gyro 3, accelerometer 3, encoders 12), bias included,
    or None when the config has none; row k % _NOISE_ROWS goes into the k-th LowState built."""
    std = np.repeat([config.gyro_noise_std, config.accel_noise_std, config.encoder_noise_std],
                    [3, 3, 12])
    bias = np.concatenate([config.gyro_bias, config.accel_bias, np.zeros(12)])
    if not std.any() and not bias.any():
        return None
    return bias + std * np.random.default_rng([config.seed, 3]).standard_normal((_NOISE_ROWS, 18))


def motor_law(cmd: LowCmd, q: np.ndarray, dq: np.ndarray, damping_kd: float,
              torque_limit: float) -> np.ndarray:
    """The A1 motors' torque for one LowCmd (motors 0..11), clamped."""
    n = NUM_USED_MOTORS
    f = cmd.floats[:, :n]
    q_cmd, dq_cmd, tau, kp, kd = f[0], f[1], f[2], f[3], f[4]
    pos = np.abs(q_cmd) < 0.5 * POS_STOP_F
    vel = np.abs(dq_cmd) < 0.5 * VEL_STOP_F
    out = tau + np.where(pos, kp * (q_cmd - q), 0.0) + np.where(vel, kd * (dq_cmd - dq), 0.0)
    out = np.where(cmd.mode[:n] == MODE_SERVO, out, -damping_kd * dq)
    return np.clip(out, -torque_limit, torque_limit)


class UnitreeMotors(LeafSystem):
    """The robot side of LCM_Low_Cmd: the motors' PD + feed-forward law at the plant rate.

    @system
    name: UnitreeMotors
    input_ports:
    - low_cmd (abstract GuardedLowCmd, from LcmSubscriberSystem)
    - robot_state (37, the plant's true state in dt_drake.robot_state layout)
    output_ports:
    - actuation (12): joint torques, A1 order (to the plant's actuation input)
    - motor_status (6): received, rejected, dropped, ignored (levelFlag not 0xFF),
      command lost (1 / 0), time of the last applied command
    @endsystem

    A periodic unrestricted update every `period` takes a new subscriber message (valid,
    levelFlag 0xFF, not dropped) into a queue and applies it `command_latency` later; the output
    is `motor_law` of the applied command for the current joint state, or damping while no
    command was applied within `command_timeout`.
    """

    def __init__(self, config: SimRobotConfig, period: float = 1e-3):
        super().__init__()
        self.config = config
        self.period = period
        self._latency = round(config.command_latency / period) * period
        self._drops = _drop_mask(config.command_drop_rate, config.seed, 1)
        self._cmd = self.DeclareAbstractInputPort("low_cmd", AbstractValue.Make(GuardedLowCmd()))
        self._state = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        # received, rejected, dropped, ignored, last applied time
        self._xd = self.DeclareDiscreteState(np.array([0, 0, 0, 0, -math.inf]))
        # Shared((last seen message, pending ((apply time, LowCmd), ...), applied LowCmd or None))
        self._xa = self.DeclareAbstractState(AbstractValue.Make(Shared((None, (), None))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "actuation", 12, self._calc_actuation,
            prerequisites_of_calc={self.input_port_ticket(self._state.get_index()),
                                   self.all_state_ticket(), self.time_ticket()})
        self.DeclareVectorOutputPort("motor_status", 6, self._calc_status,
                                     prerequisites_of_calc={self.all_state_ticket(),
                                                            self.time_ticket()})

    def _lost(self, context) -> bool:
        last = context.get_discrete_state(self._xd).value()[4]
        return context.get_time() - last > self.config.command_timeout + 1e-9

    def _calc_actuation(self, context, output):
        x = self._state.Eval(context)
        dq = x[robot_state.JOINT_V]
        applied = context.get_abstract_state(self._xa).get_value().value[2]
        c = self.config
        if applied is None or self._lost(context):
            output.SetFromVector(np.clip(-c.damping_kd * dq, -c.torque_limit, c.torque_limit))
        else:
            output.SetFromVector(motor_law(applied, x[robot_state.JOINT_Q], dq, c.damping_kd,
                                           c.torque_limit))

    def _calc_status(self, context, output):
        x = context.get_discrete_state(self._xd).value()
        output.SetFromVector([x[0], x[1], x[2], x[3], float(self._lost(context)), x[4]])

    def _update(self, context, state):
        seen, pending, applied = context.get_abstract_state(self._xa).get_value().value
        msg = self._cmd.Eval(context)
        t = context.get_time()
        x = context.get_discrete_state(self._xd).value().copy()
        changed = False
        if msg is not seen:
            seen, changed = msg, True
            if not msg.valid:
                if msg.error != NO_MESSAGE:
                    x[1] += 1
            elif msg.level_flag != LOW_LEVEL:
                x[3] += 1
            else:
                k = int(x[0])
                x[0] += 1
                if self._drops[k % _MASK_SIZE]:
                    x[2] += 1
                else:
                    pending = pending + ((t + self._latency, msg),)
        while pending and pending[0][0] <= t + 1e-9:
            applied = pending[0][1]
            pending = pending[1:]
            x[4] = t
            changed = True
        if changed:
            state.get_mutable_abstract_state(self._xa).set_value(Shared((seen, pending, applied)))
            state.get_mutable_discrete_state(self._xd).SetFromVector(x)


class LowStateSender(LeafSystem):
    """The robot side of LCM_Low_State: builds and publishes the Unitree LowState.

    @system
    name: LowStateSender
    input_ports:
    - robot_state (37, true state, dt_drake.robot_state layout)
    - contact_forces (4): foot normal forces, N
    - motor_torque (12): the applied joint torques (reported as tauEst)
    output_ports:
    - low_state (abstract LowState): the newest state built (sent or not), for in-process use
    - sender_status (4): built, published, dropped, publishing enabled (1 / 0)
    @endsystem

    A periodic unrestricted update every 1 / `state_rate` s builds the LowState from the inputs
    (accelerometer: finite difference of the base velocity over the period, minus gravity,
    rotated into the body frame; plus the config's gyro / accelerometer / encoder errors),
    publishes the one built `state_latency` earlier unless it is dropped or publishing is
    disabled (`publish_state`, or `set_enabled` at run time).  The quaternion and rpy stay exact:
    the A1's own attitude filter is not modelled.
    """

    def __init__(self, lcm, config: SimRobotConfig, channel: str = CHANNEL_LOW_STATE):
        super().__init__()
        self._lcm = lcm
        self.channel = channel
        self.config = config
        self.period = 1.0 / config.state_rate
        self._delay = int(round(config.state_latency / self.period))
        self._drops = _drop_mask(config.state_drop_rate, config.seed, 2)
        self._errors = _sensor_errors(config)
        self._state = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        self._forces = self.DeclareVectorInputPort("contact_forces", 4)
        self._torque = self.DeclareVectorInputPort("motor_torque", 12)
        # previous base velocity (3), has previous, built, published, dropped, enabled
        x0 = np.zeros(8)
        x0[7] = float(config.publish_state)
        self._xd = self.DeclareDiscreteState(x0)
        # Shared((newest LowState, queue of encoded payloads awaiting their latency))
        # (before the first update `low_state` is an invalid "no message yet" placeholder)
        self._xa = self.DeclareAbstractState(AbstractValue.Make(Shared((_NoState(), ()))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "low_state", lambda: AbstractValue.Make(_NoState()),
            lambda c, o: o.set_value(c.get_abstract_state(self._xa).get_value().value[0]),
            prerequisites_of_calc={self.xa_ticket()})
        self.DeclareVectorOutputPort(
            "sender_status", 4,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._xd).value()[4:8]),
            prerequisites_of_calc={self.xd_ticket()})

    def set_enabled(self, context, enabled: bool) -> None:
        """Switch publishing on / off in this system's `context` (a dead link when off)."""
        x = context.get_discrete_state(self._xd).value().copy()
        x[7] = float(enabled)
        context.SetDiscreteState(self._xd, x)

    def build(self, context, x_prev) -> tuple[LowState, np.ndarray]:
        x = self._state.Eval(context)
        w, qx, qy, qz = x[0:4].tolist()
        n = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
        quat = (w / n, qx / n, qy / n, qz / n)
        R = np.array(rotation(*quat)).reshape(3, 3)
        v = x[robot_state.LIN_VEL]
        a = (v - x_prev[0:3]) / self.period if x_prev[3] > 0 else np.zeros(3)
        a[2] += GRAVITY
        forces = np.clip(np.rint(self._forces.Eval(context)), -32768, 32767)
        roll, pitch = roll_pitch(*quat)
        gyro, accel, q = x[robot_state.ANG_VEL] @ R, a @ R, x[robot_state.JOINT_Q]
        if self._errors is not None:
            e = self._errors[int(x_prev[4]) % _NOISE_ROWS]
            gyro, accel, q = gyro + e[0:3], accel + e[3:6], q + e[6:18]
        st = SentLowState.from_joints(
            q, x[robot_state.JOINT_V], self._torque.Eval(context),
            quaternion=quat, gyroscope=gyro, accelerometer=accel,
            rpy=(roll, pitch, yaw(*quat)), foot_force=forces,
            tick=int(round(context.get_time() * 1e6)))
        return st, v

    def _update(self, context, state):
        xd = context.get_discrete_state(self._xd).value().copy()
        st, v = self.build(context, xd)
        _, queue = context.get_abstract_state(self._xa).get_value().value
        queue = queue + (st.encode(),)
        out = None
        if len(queue) > self._delay:
            out, queue = queue[0], queue[1:]
        k = int(xd[4])
        xd[0:3], xd[3] = v, 1.0
        xd[4] += 1
        if out is not None and xd[7] > 0:
            if self._drops[k % _MASK_SIZE]:
                xd[6] += 1
            elif self._lcm is not None:
                self._lcm.Publish(self.channel, out, None)
                xd[5] += 1
        state.get_mutable_discrete_state(self._xd).SetFromVector(xd)
        state.get_mutable_abstract_state(self._xa).set_value(Shared((st, queue)))


def initial_robot_state(scenario, config: SimRobotConfig) -> np.ndarray:
    """Standing at the CPG's first foot targets (as `LocomotionDiagram.initial_robot_state`), or
    at `config.initial_joint_q`; feet 2 mm above the ground unless `initial_base_height`."""
    from dt_drake.systems.oscillator_network import OscillatorNetwork

    if config.initial_joint_q:
        q = np.asarray(config.initial_joint_q, dtype=float)
    else:
        state = OscillatorNetwork(scenario.cpg).default_state
        p = scenario.pattern
        feet = cpg.foot_targets(state, np.asarray(scenario.drive.x_offset, float),
                                step_length=p.step_length, height=p.height,
                                clearance=p.ground_clearance, penetration=p.ground_penetration)
        q = kinematics.leg_ik(feet)[0].ravel()
    height = config.initial_base_height or (
        -kinematics.leg_fk(q)[:, 2].min() + a1.FOOT_RADIUS + 0.002)
    return robot_state.standing_state(height, q)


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
        from pydrake.math import RigidTransform
        from pydrake.multibody.plant import AddMultibodyPlant
        from pydrake.systems.lcm import LcmSubscriberSystem
        from pydrake.systems.primitives import MatrixGain

        from dt_drake.diagram import add_a1, robot_state_permutation
        from dt_drake.systems.contact_sensor import ContactSensor
        from dt_drake.terrain import TerrainMap, add_terrain_to_plant

        config = config or getattr(scenario, "sim_robot", None) or SimRobotConfig()
        config.validate()
        scenario.validate()
        plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
        plant.set_name(prefix + "plant")
        model = add_a1(plant, scenario, pd_gains=False)
        terrain = TerrainMap.build(scenario.terrain)
        add_terrain_to_plant(plant, terrain)
        plant.Finalize()
        dt = scenario.plant_config.time_step
        perm = robot_state_permutation(plant)
        to_rs = builder.AddNamedSystem(prefix + "state_layout",
                                       MatrixGain(np.eye(robot_state.SIZE)[perm]))
        builder.Connect(plant.get_state_output_port(), to_rs.get_input_port())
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
        builder.Connect(to_rs.get_output_port(), motors.GetInputPort("robot_state"))
        builder.Connect(motors.GetOutputPort("actuation"), plant.get_actuation_input_port(model))
        contact = builder.AddNamedSystem(prefix + "contact_sensor", ContactSensor(plant))
        builder.Connect(plant.get_contact_results_output_port(),
                        contact.GetInputPort("contact_results"))
        sender = builder.AddNamedSystem(prefix + "low_state_sender", LowStateSender(lcm, config))
        builder.Connect(to_rs.get_output_port(), sender.GetInputPort("robot_state"))
        builder.Connect(contact.GetOutputPort("contact_forces"), sender.GetInputPort("contact_forces"))
        builder.Connect(motors.GetOutputPort("actuation"), sender.GetInputPort("motor_torque"))

        x0 = initial_robot_state(scenario, config)
        plant.SetDefaultFloatingBaseBodyPose(plant.GetBodyByName(a1.BASE_LINK),
                                             RigidTransform(x0[robot_state.POS]))
        for name, q in zip(a1.JOINT_NAMES, x0[robot_state.JOINT_Q]):
            plant.GetJointByName(name).set_default_angle(q)
        return cls(plant, scene_graph, model, terrain, motors, sender, contact, sub,
                   to_rs.get_output_port(), perm, config, scenario)

    # ------------------------------------------------------------------------------ helpers
    def set_state_stream(self, root_context, enabled: bool) -> None:
        """Stop (False) or resume the LowState stream, as a cut cable would."""
        self.sender.set_enabled(self.sender.GetMyMutableContextFromRoot(root_context), enabled)

    def robot_state(self, root_context) -> np.ndarray:
        """The true state (37, robot_state layout)."""
        return self._eval_rs(root_context)

    def _eval_rs(self, root_context) -> np.ndarray:
        plant_x = self.plant.GetPositionsAndVelocities(self.plant.GetMyContextFromRoot(root_context))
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

    from dt_drake.hardware import add_hardware_controller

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


def run_sim_robot(scenario, lcm_url: str, *, duration: float | None = None, log_path=None,
                  realtime_rate: float = 1.0) -> dict:
    """`dt-drake sim-robot`: the simulated A1 alone on `lcm_url`, in real time."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.lcm import LcmInterfaceSystem

    from dt_drake.hardware import BridgeLog, make_lcm

    lcm = make_lcm(lcm_url)
    log = BridgeLog(log_path) if log_path else None
    if log is not None:
        log.record(lcm, (CHANNEL_LOW_STATE, CHANNEL_LOW_CMD))
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    robot = SimRobot.add_to_builder(builder, lcm, scenario)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.set_target_realtime_rate(realtime_rate)
    ctx = sim.get_mutable_context()
    interrupted = False
    start = time.perf_counter()
    silent_warned = False
    try:
        sim.Initialize()
        end = math.inf if duration is None else float(duration)
        while ctx.get_time() < end - 1e-9:
            sim.AdvanceTo(min(ctx.get_time() + 0.05, end))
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
        "log": str(log_path) if log_path else None,
    }
