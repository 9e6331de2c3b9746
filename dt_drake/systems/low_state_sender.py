"""LowStateSender: the robot side of LCM_Low_State, the Unitree LowState the simulated A1 sends.

IMU quaternion (w, x, y, z), gyro in the body frame, accelerometer = specific force in the body
frame (at rest +g on z), rpy, motor q / dq / tauEst (the applied torque), foot normal forces in
newtons (int16), tick = simulated microseconds, the payload sealed with a CRC-32
(`dt_drake.lcm.checks`); optional latency, drops and IMU / encoder errors, seeded and
deterministic.  Part of the simulated robot (`dt_drake.diagrams.sim_robot`) and of the
simulation's estimated-state path (`dt_drake.builders.sensing.add_estimated_state`).
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.core import a1, robot_state
from dt_drake.core.hardware_config import SimRobotConfig
from dt_drake.lcm.checks import SealedLowState
from dt_drake.lcm.unitree import CHANNEL_LOW_STATE, LowState, guarded
from dt_drake.systems.shared_value import Shared, shared_copies
from dt_drake.systems.unitree_motors import MASK_SIZE, drop_mask

SentLowState = shared_copies(SealedLowState)  # sealed with a CRC-32 (dt_drake.lcm.checks)
_NoState = shared_copies(guarded(LowState))  # default-constructed: valid False, NO_MESSAGE

_NOISE_ROWS = 1 << 14  # the sensor noise repeats after this many LowStates (16 s at 1 kHz)


def _sensor_errors(config: SimRobotConfig) -> np.ndarray | None:
    """(_NOISE_ROWS, 18) per-sample errors (gyro 3, accelerometer 3, encoders 12), bias included,
    or None when the config has none; row k % _NOISE_ROWS goes into the k-th LowState built."""
    std = np.repeat([config.gyro_noise_std, config.accel_noise_std, config.encoder_noise_std],
                    [3, 3, 12])
    bias = np.concatenate([config.gyro_bias, config.accel_bias, np.zeros(12)])
    if not std.any() and not bias.any():
        return None
    return bias + std * np.random.default_rng([config.seed, 3]).standard_normal((_NOISE_ROWS, 18))


class LowStateSender(LeafSystem):
    """The robot side of LCM_Low_State: builds and publishes the Unitree LowState.

    @system
    name: LowStateSender
    input_ports:
    - robot_state (37, true state, dt_drake.core.robot_state layout)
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
        self._drops = drop_mask(config.state_drop_rate, config.seed, 2)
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
        R = np.array(robot_state.rotation(*quat)).reshape(3, 3)
        v = x[robot_state.LIN_VEL]
        a = (v - x_prev[0:3]) / self.period if x_prev[3] > 0 else np.zeros(3)
        a[2] += a1.GRAVITY
        forces = np.clip(np.rint(self._forces.Eval(context)), -32768, 32767)
        roll, pitch = robot_state.roll_pitch(*quat)
        gyro, accel, q = x[robot_state.ANG_VEL] @ R, a @ R, x[robot_state.JOINT_Q]
        if self._errors is not None:
            e = self._errors[int(x_prev[4]) % _NOISE_ROWS]
            gyro, accel, q = gyro + e[0:3], accel + e[3:6], q + e[6:18]
        st = SentLowState.from_joints(
            q, x[robot_state.JOINT_V], self._torque.Eval(context),
            quaternion=quat, gyroscope=gyro, accelerometer=accel,
            rpy=(roll, pitch, robot_state.yaw(quat)), foot_force=forces,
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
            if self._drops[k % MASK_SIZE]:
                xd[6] += 1
            elif self._lcm is not None:
                self._lcm.Publish(self.channel, out, None)
                xd[5] += 1
        state.get_mutable_discrete_state(self._xd).SetFromVector(xd)
        state.get_mutable_abstract_state(self._xa).set_value(Shared((st, queue)))
