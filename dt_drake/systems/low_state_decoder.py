"""LowStateDecoder: the Unitree LowState from an LCM subscriber, checked, as one numeric vector."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.core import a1
from dt_drake.core.hardware_config import HardwareConfig
from dt_drake.lcm.checks import checked_low_state
from dt_drake.lcm.unitree import NO_MESSAGE, NUM_USED_MOTORS, GuardedLowState, guarded
from dt_drake.systems.shared_value import Shared, shared_copies

#: A subscriber type: a GuardedLowState whose Drake copies share the instance.
ReceivedLowState = shared_copies(GuardedLowState)


def received_low_state(seal: bool):
    """The bridge's subscriber type: as ReceivedLowState, and it also refuses impossible values
    and, with `seal`, a LowState without the simulated robot's seal (`dt_drake.lcm.checks`)."""
    return shared_copies(guarded(checked_low_state(seal)))

# `measurement` layout (54 values).
MEAS_SIZE = 54
QUAT = slice(0, 4)  # IMU quaternion (w, x, y, z), base -> world
GYRO = slice(4, 7)  # body angular velocity in the body frame, rad/s
ACCEL = slice(7, 10)  # specific force in the body frame, m/s^2 (at rest: +g on z)
RPY = slice(10, 13)  # IMU roll, pitch, yaw, rad
JOINT_Q = slice(13, 25)  # motors 0..11, A1 joint order
JOINT_V = slice(25, 37)
JOINT_TAU = slice(37, 49)  # tauEst
FOOT_FORCE = slice(49, 53)  # footForce (robot units; the simulated robot sends newtons)
VALID = 53  # 1 once a valid, fresh LowState has been received

# `decoder_status` layout (7 values).
STATUS_SIZE = 7
(ST_FRESH, ST_REJECTED, ST_STALE, ST_GAPS, ST_LAST_TICK, ST_LAST_FRESH_TIME,
 ST_MAX_TICK_STEP) = range(7)

_TICK_WRAP = 1 << 32
# A tick this little behind the last fresh one (us: 100 state periods) is an older state that a
# link delivered late (reordered), refused; one further behind is a restarted robot, accepted.
LATE_WINDOW_US = 100_000


def tick_step(tick: int, last: int) -> int:
    """`tick` - `last` as a signed step in [-2^31, 2^31) (the uint32 tick wraps)."""
    return (tick - last + _TICK_WRAP // 2) % _TICK_WRAP - _TICK_WRAP // 2


def default_measurement() -> np.ndarray:
    """What the decoder reports before any valid state: identity attitude, gravity, zeros."""
    m = np.zeros(MEAS_SIZE)
    m[QUAT] = (1.0, 0.0, 0.0, 0.0)
    m[ACCEL] = (0.0, 0.0, a1.GRAVITY)
    return m


def measurement_from_low_state(msg, out: np.ndarray | None = None) -> np.ndarray:
    """The 54-vector of a (valid) LowState; `VALID` is set to 1."""
    m = np.empty(MEAS_SIZE) if out is None else out
    m[0:13] = msg.imu.floats
    f = msg.floats
    n = NUM_USED_MOTORS
    m[JOINT_Q] = f[0, :n]
    m[JOINT_V] = f[1, :n]
    m[JOINT_TAU] = f[3, :n]
    m[FOOT_FORCE] = msg.foot_force
    m[VALID] = 1.0
    return m


class LowStateDecoder(LeafSystem):
    """Turns the newest LowState into the controller's `measurement`; bad payloads stop here.

    @system
    name: LowStateDecoder
    input_ports:
    - low_state (abstract GuardedLowState, from LcmSubscriberSystem(ReceivedLowState))
    output_ports:
    - measurement (54): IMU, joint q / dq / tauEst, foot forces, valid flag
    - state_age (1): seconds since the newest fresh valid LowState (inf before the first)
    - decoder_status (7): fresh, rejected, stale, tick gaps, last tick, last fresh time,
      largest tick step (us)
    @endsystem

    A message is *fresh* when it is a new object from the subscriber, valid (the guarded decoder
    accepted it: right length, every float finite) and its `tick` is ahead of the last fresh one.
    Unitree's `lcm_server` re-publishes the last state it got over UDP every loop, so a robot that
    stopped talking shows up as repeated ticks ("stale"), and the watchdog sees it through
    `state_age`.  A tick up to LATE_WINDOW_US behind the last fresh one is a state the link
    delivered late, behind a newer one: stale too, never used (the controller would step back in
    time); one further behind is a restarted robot, fresh.  Rejected payloads are counted and never reach `measurement`: it keeps the last
    fresh values.  A tick step above 1.5 x `state_period` counts as a gap (dropped messages), and
    so does a tick going backwards (uint32 wrap-around is handled).

    `measurement` and `state_age` see a fresh message as soon as the subscriber holds it (direct
    feedthrough, no extra tick of latency); the bookkeeping is a periodic unrestricted update
    every `period` seconds.  Layouts: the module's slice constants (QUAT, GYRO, ACCEL, RPY,
    JOINT_Q, JOINT_V, JOINT_TAU, FOOT_FORCE, VALID) and ST_* indices.
    """

    def __init__(self, period: float, state_period: float = HardwareConfig.state_period):
        super().__init__()
        self.period = float(period)
        self._gap_us = 1.5 * state_period * 1e6
        self._input = self.DeclareAbstractInputPort("low_state",
                                                    AbstractValue.Make(GuardedLowState()))
        init = np.concatenate([default_measurement(), [0, 0, 0, 0, -1, -math.inf, 0]])
        self._xd = self.DeclareDiscreteState(init)
        # The last message object seen (identity tells a new one from the held one).
        self._xa = self.DeclareAbstractState(AbstractValue.Make(Shared(None)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._update)
        deps = {self.input_port_ticket(self._input.get_index()), self.xd_ticket(), self.xa_ticket()}
        self.DeclareVectorOutputPort("measurement", MEAS_SIZE, self._calc_measurement,
                                     prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort("state_age", 1, self._calc_age,
                                     prerequisites_of_calc=deps | {self.time_ticket()})
        self.DeclareVectorOutputPort(
            "decoder_status", STATUS_SIZE,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._xd).value()[MEAS_SIZE:]),
            prerequisites_of_calc={self.xd_ticket()})

    # -------------------------------------------------------------------------------- helpers
    def _is_fresh(self, context, msg) -> bool:
        if msg is context.get_abstract_state(self._xa).get_value().value or not msg.valid:
            return False
        x = context.get_discrete_state(self._xd).value()
        if x[VALID] == 0:
            return True
        step = tick_step(msg.tick, int(x[MEAS_SIZE + ST_LAST_TICK]))
        return step > 0 or step <= -LATE_WINDOW_US

    def _calc_measurement(self, context, output):
        msg = self._input.Eval(context)
        if self._is_fresh(context, msg):
            output.SetFromVector(measurement_from_low_state(msg))
        else:
            output.SetFromVector(context.get_discrete_state(self._xd).value()[:MEAS_SIZE])

    def _calc_age(self, context, output):
        msg = self._input.Eval(context)
        if self._is_fresh(context, msg):
            output[0] = 0.0
        else:
            last = context.get_discrete_state(self._xd).value()[MEAS_SIZE + ST_LAST_FRESH_TIME]
            output[0] = context.get_time() - last  # inf before the first state

    def _update(self, context, state):
        msg = self._input.Eval(context)
        if msg is context.get_abstract_state(self._xa).get_value().value:
            return
        fresh = self._is_fresh(context, msg)
        state.get_mutable_abstract_state(self._xa).set_value(Shared(msg))
        xd = state.get_mutable_discrete_state(self._xd)
        x = xd.get_value().copy()
        s = x[MEAS_SIZE:]
        if not msg.valid:
            if msg.error != NO_MESSAGE:
                s[ST_REJECTED] += 1
        elif not fresh:
            s[ST_STALE] += 1
        else:
            if x[VALID] > 0:
                step = tick_step(msg.tick, int(s[ST_LAST_TICK]))
                if step < 0:  # far backwards: the robot restarted
                    s[ST_GAPS] += 1
                else:
                    s[ST_MAX_TICK_STEP] = max(s[ST_MAX_TICK_STEP], step)
                    if step > self._gap_us:
                        s[ST_GAPS] += 1
            measurement_from_low_state(msg, x[:MEAS_SIZE])
            s[ST_FRESH] += 1
            s[ST_LAST_TICK] = msg.tick
            s[ST_LAST_FRESH_TIME] = context.get_time()
        xd.SetFromVector(x)
