"""UnitreeMotors: the robot side of LCM_Low_Cmd, the A1 motors' law at the plant rate.

    tau = clamp(tau_ff + Kp (q_cmd - q) + Kd (dq_cmd - dq), +-33.5 N m)

per motor in servo mode 0x0A (q_cmd = PosStopF drops the position term, dq_cmd = VelStopF the
velocity term); mode 0x00 and a lost command stream (no LowCmd for `command_timeout`, 20 ms, as
the robot side does) give damping, tau = -damping_kd dq.  Part of the simulated robot
(`dt_drake.diagrams.sim_robot`).
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.core import robot_state
from dt_drake.core.hardware_config import SimRobotConfig
from dt_drake.lcm.checks import SealedLowCmd
from dt_drake.lcm.unitree import (LOW_LEVEL, MODE_SERVO, NO_MESSAGE, NUM_USED_MOTORS, POS_STOP_F,
                                  VEL_STOP_F, GuardedLowCmd, LowCmd, guarded)
from dt_drake.systems.shared_value import Shared, shared_copies

#: The subscriber's message class: a LowCmd with a broken seal is refused (`dt_drake.lcm.checks`;
#: an unsealed one passes), and Drake's copies share the instance (it is never modified).
ReceivedLowCmd = shared_copies(guarded(SealedLowCmd))

MASK_SIZE = 1 << 16


def drop_mask(rate: float, seed: int, stream: int) -> np.ndarray:
    """Which messages of a stream are dropped (message k: mask[k % MASK_SIZE]), seeded."""
    if rate <= 0:
        return np.zeros(MASK_SIZE, bool)
    return np.random.default_rng([seed, stream]).random(MASK_SIZE) < rate


def position_targets(cmd: LowCmd) -> np.ndarray:
    """Which of motors 0..11 have a position target (q_cmd is not PosStopF)."""
    return np.abs(cmd.floats[0, :NUM_USED_MOTORS]) < 0.5 * POS_STOP_F


def velocity_targets(cmd: LowCmd) -> np.ndarray:
    """Which of motors 0..11 have a velocity target (dq_cmd is not VelStopF)."""
    return np.abs(cmd.floats[1, :NUM_USED_MOTORS]) < 0.5 * VEL_STOP_F


def motor_demand(cmd: LowCmd, q: np.ndarray, dq: np.ndarray, damping_kd: float) -> np.ndarray:
    """The torque one LowCmd asks of the A1 motors 0..11 at (q, dq), before the motors' clamp."""
    n = NUM_USED_MOTORS
    f = cmd.floats[:, :n]
    q_cmd, dq_cmd, tau, kp, kd = f[0], f[1], f[2], f[3], f[4]
    out = tau + np.where(position_targets(cmd), kp * (q_cmd - q), 0.0) + \
        np.where(velocity_targets(cmd), kd * (dq_cmd - dq), 0.0)
    return np.where(cmd.mode[:n] == MODE_SERVO, out, -damping_kd * dq)


def motor_law(cmd: LowCmd, q: np.ndarray, dq: np.ndarray, damping_kd: float,
              torque_limit: float) -> np.ndarray:
    """The A1 motors' torque for one LowCmd (motors 0..11), clamped."""
    return np.clip(motor_demand(cmd, q, dq, damping_kd), -torque_limit, torque_limit)


class UnitreeMotors(LeafSystem):
    """The robot side of LCM_Low_Cmd: the motors' PD + feed-forward law at the plant rate.

    @system
    name: UnitreeMotors
    input_ports:
    - low_cmd (abstract GuardedLowCmd, from LcmSubscriberSystem)
    - robot_state (37, the plant's true state in dt_drake.core.robot_state layout)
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
        self._drops = drop_mask(config.command_drop_rate, config.seed, 1)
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
                if self._drops[k % MASK_SIZE]:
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
