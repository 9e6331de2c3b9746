"""CommandMonitor: the simulated robot's own check of every command it applies, every tick, and a
record of the torque the commands ask for beside the torque the motors apply."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.core import a1, robot_state
from dt_drake.lcm.unitree import LOW_LEVEL, MODE_SERVO, NUM_USED_MOTORS, GuardedLowCmd
from dt_drake.systems.unitree_motors import (motor_demand, position_targets,
                                             velocity_targets)

# The limits a command must keep (the A1's): the counters of `CommandMonitor.counts`.
LIMITS = ("joint", "velocity", "feed_forward", "applied_torque")
# `record` columns, one row per tick (float32; the tick's time is `times`, float64).
RECORD = ("demand", "applied", "max_kp", "damping", "max_q_error", "base_x", "base_y",
          "base_z", "max_abs_demand")
RECORD_JOINT = 7  # the RR thigh, a stance joint, is the one whose torques are recorded
_TOL = 1e-6  # float32 on the wire


def command_violations(cmd, torque_limit: float) -> dict[str, bool]:
    """Which of the A1's limits one LowCmd (motors 0..11) breaks: a position target outside the
    joint limits, a velocity target beyond the joint speed limit, a feed-forward torque beyond
    the torque limit (targets set to PosStopF / VelStopF are none: the motor ignores them)."""
    q, dq, tau = (cmd.floats[i, :NUM_USED_MOTORS] for i in (0, 1, 2))
    pos, vel = position_targets(cmd), velocity_targets(cmd)
    return {"joint": bool((pos & ((q < a1.Q_MIN - _TOL) | (q > a1.Q_MAX + _TOL))).any()),
            "velocity": bool((vel & (np.abs(dq) > a1.VELOCITY_LIMIT + _TOL)).any()),
            "feed_forward": bool((np.abs(tau) > torque_limit + _TOL).any())}


def is_damping(cmd) -> bool:
    """A damping command: servo mode with no position gain on any motor (or motor mode 0x00)."""
    n = NUM_USED_MOTORS
    servo = cmd.mode[:n] == MODE_SERVO
    return bool(((~servo) | (cmd.floats[3, :n] == 0) | ~position_targets(cmd)).all())


class CommandMonitor(LeafSystem):
    """Checks what the simulated robot's motors apply, every plant step.

    @system
    name: CommandMonitor
    input_ports:
    - low_cmd (abstract GuardedLowCmd, the command subscriber's message)
    - robot_state (37, the plant's true state)
    - actuation (12): the torques the motors apply
    - motor_status (6, UnitreeMotors layout): whether the command stream is lost
    output_ports: (none)
    @endsystem

    A periodic publish event every `period` checks each new valid low-level command against
    the A1's limits (`command_violations`) and the applied torques against `torque_limit`,
    counting breaches in `counts` (`LIMITS`, plus "commands" checked), counts the ticks at which
    the command asks more than the limit of some motor at the true state (`saturated_ticks`:
    the motors' clamp acted) and its largest ask, and, with `record_rows`, writes one `RECORD`
    row per tick into the preallocated `record` and its time into `times` (the torques of joint
    RECORD_JOINT).  Telemetry:
    kept in the Python object, not in the Context.
    """

    def __init__(self, period: float, torque_limit: float, damping_kd: float,
                 record_rows: int = 0):
        super().__init__()
        self.torque_limit, self.damping_kd = float(torque_limit), float(damping_kd)
        self.counts = {"commands": 0, **{k: 0 for k in LIMITS}}
        self.saturated_ticks = 0
        self.max_demand = 0.0
        # np.full, not np.zeros: every page is touched now, so the record is no memory growth.
        self.record = np.full((record_rows, len(RECORD)), np.nan, np.float32)
        self.times = np.full(record_rows, np.nan)
        self.rows = 0
        self._last = self._applied = None  # the subscriber's newest message, the newest usable
        self._cmd = self.DeclareAbstractInputPort("low_cmd", AbstractValue.Make(GuardedLowCmd()))
        self._state = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        self._actuation = self.DeclareVectorInputPort("actuation", 12)
        self._motors = self.DeclareVectorInputPort("motor_status", 6)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._check)

    def _check(self, context):
        msg = self._cmd.Eval(context)
        if msg is not self._last and msg.valid and msg.level_flag == LOW_LEVEL:
            self._applied = msg  # the motors' command from now on (they refuse the others)
            self.counts["commands"] += 1
            for kind, broken in command_violations(msg, self.torque_limit).items():
                self.counts[kind] += broken
        self._last, cmd = msg, self._applied
        x = self._state.Eval(context)
        q, dq = x[robot_state.JOINT_Q], x[robot_state.JOINT_V]
        applied = self._actuation.Eval(context)
        if np.abs(applied).max() > self.torque_limit + _TOL:
            self.counts["applied_torque"] += 1
        lost = cmd is None or self._motors.Eval(context)[4] > 0
        demand = -self.damping_kd * dq if lost else motor_demand(cmd, q, dq, self.damping_kd)
        peak = float(np.abs(demand).max())
        self.max_demand = max(self.max_demand, peak)
        self.saturated_ticks += peak > self.torque_limit + _TOL
        if self.rows < len(self.record):
            damping = lost or is_damping(cmd)
            pos = np.zeros(12, bool) if lost else position_targets(cmd)
            error = float(np.abs(cmd.floats[0, :12] - q)[pos].max()) if pos.any() else 0.0
            j = RECORD_JOINT
            self.times[self.rows] = context.get_time()
            self.record[self.rows] = (
                demand[j], applied[j],
                0.0 if lost else float(cmd.floats[3, :12].max()), damping, error,
                *x[robot_state.POS], peak)
            self.rows += 1
