"""SafetyLayer: everything between the CPG's joint targets and the motors of a real A1."""

from __future__ import annotations

import dataclasses as dc
import logging
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from dt_drake.core import a1, robot_state
from dt_drake.core.hardware_config import HardwareConfig
from dt_drake.lcm.dt_lcm import bridge_status_t
from dt_drake.lcm.unitree import NO_MESSAGE, POS_STOP_F
from dt_drake.core.robot_state import roll_pitch
from dt_drake.systems.shared_value import Shared

_log = logging.getLogger("dt_drake.safety")

# Modes: the first three are bridge_status_t's MODE_* values.
# The modes are bridge_status_t's (one definition, in the .lcm file the status is sent with).
MODE_SOFT_START, MODE_RUNNING, MODE_DAMPING, MODE_WAITING = (
    bridge_status_t.MODE_SOFT_START, bridge_status_t.MODE_RUNNING, bridge_status_t.MODE_DAMPING,
    bridge_status_t.MODE_WAITING)
MODE_NAMES = {MODE_SOFT_START: "soft_start", MODE_RUNNING: "running", MODE_DAMPING: "damping",
              MODE_WAITING: "waiting"}
# Reasons (why the layer is in its mode; damping reasons are latched).
(REASON_NONE, REASON_WAITING, REASON_WATCHDOG, REASON_ROLL, REASON_PITCH, REASON_NON_FINITE,
 REASON_ESTOP) = range(7)
REASON_NAMES = ("", "waiting_for_state", "watchdog", "roll_limit", "pitch_limit", "non_finite",
                "estop")

# `safety_status` layout (16 values).
STATUS_SIZE = 16
(S_MODE, S_REASON, S_MODE_SINCE, S_PROGRESS, S_STATE_AGE, S_ROLL, S_PITCH, S_LIMIT_CLAMPS,
 S_JUMP_CLAMPS, S_TORQUE_CLAMPS, S_GAIN_CLAMPS, S_ESTOPS, S_RESETS, S_MAX_TORQUE, S_UPDATES,
 S_SOFT_START_T0) = range(STATUS_SIZE)
_Q_START = slice(STATUS_SIZE, STATUS_SIZE + 12)
_LAST_Q = slice(STATUS_SIZE + 12, STATUS_SIZE + 24)
_STATE_SIZE = STATUS_SIZE + 24

# `motor_command` layout (60): q, dq, tau, kp, kd for the 12 motors, A1 joint order.
CMD_SIZE = 60
CMD_Q, CMD_DQ, CMD_TAU, CMD_KP, CMD_KD = (slice(12 * i, 12 * (i + 1)) for i in range(5))

# The worst-case torque is kept this far under the limit so float32 rounding on the wire
# (~1e-7 rad x Kp) cannot push it over.
_TORQUE_MARGIN = 1e-3
_ZEROS = [0.0] * 12


class GuardedSafetyCmd:
    """A `dt_lcm.safety_cmd_t` holder usable as an LcmSubscriberSystem type: `decode` never
    raises (lcm-gen's does, on a wrong fingerprint).  `msg` is the decoded message or None;
    `valid` / `error` as in `dt_drake.lcm.unitree.guarded`."""

    __slots__ = ("msg", "valid", "error")

    def __copy__(self):  # never mutated: Drake's copies may share it
        return self

    def __deepcopy__(self, memo):
        return self

    def __init__(self, msg=None, error: str | None = NO_MESSAGE):
        self.msg = msg
        self.valid = msg is not None
        self.error = None if self.valid else error

    def encode(self) -> bytes:
        from dt_drake.lcm.dt_lcm import safety_cmd_t

        return (self.msg or safety_cmd_t()).encode()

    @classmethod
    def decode(cls, data):
        from dt_drake.lcm.dt_lcm import safety_cmd_t

        try:
            return cls(safety_cmd_t.decode(bytes(data)))
        except Exception as exc:  # noqa: BLE001 - a subscriber must never raise
            _log.warning("rejected safety_cmd_t payload: %s", exc)
            return cls(None, f"safety_cmd_t: {type(exc).__name__}: {exc}")

    @classmethod
    def make(cls, estop: bool = False, reset: bool = False, reason: str = "", utime: int = 0):
        from dt_drake.lcm.dt_lcm import safety_cmd_t

        m = safety_cmd_t()
        m.utime, m.estop, m.reset, m.reason = int(utime), bool(estop), bool(reset), str(reason)
        return cls(m)


_HW = HardwareConfig()  # the `hardware:` section's defaults are the limits' defaults


@dc.dataclass
class SafetyLimits:
    """The numbers the SafetyLayer enforces; `dt_drake.diagrams.hardware.safety_limits` fills them from a
    scenario's `hardware:` section and PD, and the defaults are that section's
    (`dt_drake.core.hardware_config.HardwareConfig`) with the A1's PD."""

    period: float = _HW.command_period  # update / command period, s
    watchdog_timeout: float = _HW.watchdog_timeout  # s without a fresh LowState -> damping
                                                    # (latched)
    roll_limit: float = _HW.roll_limit  # rad, |roll| above -> damping
    pitch_limit: float = _HW.pitch_limit  # rad
    soft_start_duration: float = _HW.soft_start_duration  # s, position ramp with soft gains
    soft_start_gain_ramp: float = _HW.soft_start_gain_ramp  # s, soft -> running gains at the stance
    soft_kp: float = _HW.soft_kp
    soft_kd: float = _HW.soft_kd
    # Before the ramp to the stance: smoothstep to this crouch (12 joints) over fold_duration,
    # with the soft gains; 0 s: straight to the stance.
    fold_q: tuple = tuple(_HW.soft_start_fold_q)
    fold_duration: float = _HW.soft_start_fold_duration
    run_kp: float = a1.KP_DEFAULT
    run_kd: float = a1.KD_DEFAULT
    kp_max: float = _HW.kp_max
    kd_max: float = _HW.kd_max
    damping_kd: float = _HW.damping_kd
    # N m, worst case |tau| + Kp |dq_err| + Kd |dv_err|
    torque_limit: float = _HW.effective_torque_limit()
    jump_limit: float = _HW.jump_limit  # rad per command tick (SDK PositionProtect)
    q_min: tuple = tuple(float(v) for v in a1.Q_MIN)
    q_max: tuple = tuple(float(v) for v in a1.Q_MAX)


def damping_command(kd: float) -> np.ndarray:
    """Servo mode, Kp = 0, Kd = kd, dq target 0, no feed-forward, q = PosStopF."""
    cmd = np.zeros(CMD_SIZE)
    cmd[CMD_Q] = POS_STOP_F
    cmd[CMD_KD] = kd
    return cmd


def limit_command(q_des, dq_des, tau_ff, kp, kd, q_meas, dq_meas, last_q, limits: SafetyLimits):
    """Apply gain, joint-limit, jump and torque limits to one command (12-sequences).

    Returns (q, dq, tau, kp, kd, flags, worst_torque): five lists, flags = (gain, joint_limit,
    jump, torque) booleans (any joint clamped) and worst_torque the largest
    |tau| + Kp |q - q_meas| + Kd |dq - dq_meas| over the joints.  Per joint: Kp, Kd clamped to
    kp_max, kd_max; q into [q_min, q_max]; q within jump_limit of last_q; then the torque limit
    (minus a 1e-3 N m margin for float32 rounding on the wire) first lowers Kd where
    Kd |dq - dq_meas| alone would exceed it, then pulls q towards q_meas, and if the joint
    limits then keep q too far from q_meas (q_meas itself out of limits), lowers Kp.  The jump
    limit acts on the controller's target; the torque clamp may only move q further towards the
    measured position.  (Scalar Python: it runs every command tick.)
    """
    lim = limits
    t_lim = lim.torque_limit - _TORQUE_MARGIN
    kp_max, kd_max, jump = lim.kp_max, lim.kd_max, lim.jump_limit
    q_out, dq_out, tau_out, kp_out, kd_out = [], [], [], [], []
    f_gain = f_joint = f_jump = f_torque = False
    worst = 0.0
    for i in range(12):
        kp_i, kd_i = float(kp[i]), float(kd[i])
        if kp_i > kp_max or kd_i > kd_max:
            f_gain = True
            kp_i, kd_i = min(kp_i, kp_max), min(kd_i, kd_max)
        lo, hi = lim.q_min[i], lim.q_max[i]
        qd = float(q_des[i])
        q = lo if qd < lo else (hi if qd > hi else qd)
        if q != qd:
            f_joint = True
        lq = float(last_q[i])
        if q > lq + jump:
            q, f_jump = lq + jump, True
        elif q < lq - jump:
            q, f_jump = lq - jump, True
        tau = float(tau_ff[i])
        tau = -t_lim if tau < -t_lim else (t_lim if tau > t_lim else tau)
        room = t_lim - abs(tau)
        dqd = float(dq_des[i])
        ev = abs(dqd - float(dq_meas[i]))
        if kd_i * ev > room:
            kd_i, f_torque = room / ev, True
        budget = max(room - kd_i * ev, 0.0)
        qm = float(q_meas[i])
        e = q - qm
        if kp_i * abs(e) > budget:
            f_torque = True
            band = budget / kp_i
            q = qm + (band if e > 0 else -band)
            q = lo if q < lo else (hi if q > hi else q)
            e = abs(q - qm)
            if kp_i * e > budget:
                kp_i = budget / e
        w = abs(tau) + kp_i * abs(q - qm) + kd_i * ev
        if w > worst:
            worst = w
        q_out.append(q)
        dq_out.append(dqd)
        tau_out.append(tau)
        kp_out.append(kp_i)
        kd_out.append(kd_i)
    return q_out, dq_out, tau_out, kp_out, kd_out, (f_gain, f_joint, f_jump, f_torque), worst


def _smoothstep(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


@dc.dataclass
class _Decision:
    mode: int
    reason: int
    detail: str
    command: np.ndarray
    progress: float
    flags: tuple
    worst_torque: float
    roll: float
    pitch: float
    age: float
    soft_t0: float
    q_start: np.ndarray
    new_msg: object  # the safety command object to remember (or None)
    estop: bool
    reset: bool


class SafetyLayer(LeafSystem):
    """Modes, limits and watchdogs of the hardware bridge; its output goes to the motors.

    @system
    name: SafetyLayer
    input_ports:
    - joint_targets (24): PatternFormation's q (12) and dq (12) targets
    - robot_state (37): the estimated state (measured joints, IMU attitude)
    - state_age (1): seconds since the newest fresh LowState (LowStateDecoder)
    - drive (12): mu, omega, x_offset as produced by the drive / policy (finiteness check)
    - cpg_state (16): the oscillators' state (finiteness check)
    - safety_cmd (abstract GuardedSafetyCmd, e-stop / reset channel)
    output_ports:
    - motor_command (60): q, dq, tau, kp, kd per motor (A1 order), all motors in servo mode
    - safety_status (16): mode, reason, mode-entry time, soft-start progress, state age, roll,
      pitch, clamp counters, e-stops, resets, worst-case torque, updates, soft-start t0
    - run_enable (1): 1 while running (opens the DriveGate), else 0
    - safety_reason (abstract str): the latched reason with its details
    @endsystem

    Modes (discrete state; the first three are bridge_status_t's values):
      waiting (3): no fresh LowState yet; sends damping.
      soft_start (0): from the measured joints to the crouch `fold_q` (smoothstep over
        `fold_duration`), then to the pattern's stance (the CPG is held by the DriveGate;
        smoothstep over `soft_start_duration`), both with the soft gains; then the gains blend
        to the running ones over `soft_start_gain_ramp`, then running.
      running (1): the pattern's targets with the running gains.
      damping (2): Kp = 0, Kd = `damping_kd`, dq target 0, q = PosStopF in servo mode (what
        Unitree SDK users send to "damp" the legs; the motors' own mode 0x00 would stop them
        instead).  Latched: only a safety_cmd_t with `reset` leaves it (back to waiting, then
        soft start from wherever the legs are).
    Damping triggers (checked in soft_start and running, every tick): state_age >=
    `watchdog_timeout` (watchdog: no fresh LowState for the whole timeout), |roll| / |pitch|
    over the limits, any non-finite value in joint_targets, robot_state, drive, cpg_state or the
    command, and an e-stop message (also from waiting).  The first reason is kept while latched.

    Limits on every non-damping command (`limit_command`): Kp, Kd <= kp_max, kd_max; q inside
    [q_min, q_max]; |q - last q| <= jump_limit per tick; worst-case motor torque
    |tau| + Kp |q - q_meas| + Kd |dq - dq_meas| <= torque_limit (the motors apply
    tau + Kp (q - q_meas) + Kd (dq - dq_meas) themselves, so the command is shaped, like the
    SDK's PowerProtect, so that this stays under the limit for the measured state).

    `motor_command` is computed from the current inputs and state (no extra tick of latency);
    the periodic unrestricted update (every `limits.period`) stores the same decision, so the
    status ports show what was last decided.  Every mode change is logged (logger
    "dt_drake.safety") with its reason.
    """

    def __init__(self, limits: SafetyLimits | None = None):
        super().__init__()
        self.limits = lim = limits or SafetyLimits()
        self._damping = damping_command(lim.damping_kd)
        self._fold_q = np.asarray(lim.fold_q, dtype=float)
        self._targets = self.DeclareVectorInputPort("joint_targets", 24)
        self._state = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        self._age = self.DeclareVectorInputPort("state_age", 1)
        self._drive = self.DeclareVectorInputPort("drive", 12)
        self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._cmd_in = self.DeclareAbstractInputPort("safety_cmd",
                                                     AbstractValue.Make(GuardedSafetyCmd()))
        x0 = np.zeros(_STATE_SIZE)
        x0[S_MODE], x0[S_REASON], x0[S_STATE_AGE] = MODE_WAITING, REASON_WAITING, math.inf
        x0[S_SOFT_START_T0] = -math.inf
        self._xd = self.DeclareDiscreteState(x0)
        self._last_msg = self.DeclareAbstractState(AbstractValue.Make(Shared(None)))
        self._reason_text = self.DeclareAbstractState(
            AbstractValue.Make(REASON_NAMES[REASON_WAITING]))
        self._decision = self.DeclareCacheEntry(
            "decision", ValueProducer(allocate=lambda: AbstractValue.Make(object()),
                                      calc=lambda c, v: v.set_value(self._decide(c))),
            {self.all_sources_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(lim.period, 0.0, self._update)
        self.DeclareVectorOutputPort("motor_command", CMD_SIZE,
                                     lambda c, o: o.SetFromVector(self._decision.Eval(c).command),
                                     prerequisites_of_calc={self._decision.ticket()})
        xd_ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort(
            "safety_status", STATUS_SIZE,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._xd).value()[:STATUS_SIZE]),
            prerequisites_of_calc=xd_ticket)
        self.DeclareVectorOutputPort(
            "run_enable", 1,
            lambda c, o: o.SetAtIndex(
                0, float(c.get_discrete_state(self._xd)[S_MODE] == MODE_RUNNING)),
            prerequisites_of_calc=xd_ticket)
        self.DeclareAbstractOutputPort(
            "safety_reason", lambda: AbstractValue.Make(""),
            lambda c, o: o.set_value(c.get_abstract_state(self._reason_text).get_value()),
            prerequisites_of_calc={self.xa_ticket()})

    # ------------------------------------------------------------------------------ decide
    def _decide(self, context) -> _Decision:
        lim = self.limits
        t = context.get_time()
        x = context.get_discrete_state(self._xd).value()
        mode, reason = int(x[S_MODE]), int(x[S_REASON])
        detail = context.get_abstract_state(self._reason_text).get_value()
        soft_t0, q_start = float(x[S_SOFT_START_T0]), x[_Q_START].copy()
        last_q = x[_LAST_Q]
        rs = self._state.Eval(context)
        q_meas, dq_meas = rs[robot_state.JOINT_Q], rs[robot_state.JOINT_V]
        age = float(self._age.Eval(context)[0])
        estop = reset = False

        msg = self._cmd_in.Eval(context)
        new_msg = None
        if msg is not context.get_abstract_state(self._last_msg).get_value().value:
            new_msg = msg
            if msg.valid:
                m = msg.msg
                if m.estop:
                    estop = True
                    if mode != MODE_DAMPING:  # an earlier latched reason is kept
                        mode, reason = MODE_DAMPING, REASON_ESTOP
                        detail = f"estop: {m.reason}" if m.reason else "estop"
                elif m.reset and mode == MODE_DAMPING:
                    reset = True
                    mode, reason = MODE_WAITING, REASON_WAITING
                    detail = f"reset: {m.reason}" if m.reason else "reset"

        stale = age >= lim.watchdog_timeout - 1e-9  # no fresh LowState for the whole timeout
        if mode == MODE_WAITING and not stale:
            mode, reason, detail = MODE_SOFT_START, REASON_NONE, ""
            soft_t0, q_start, last_q = t, q_meas.copy(), q_meas

        rs_finite = bool(np.isfinite(rs).all())
        roll, pitch = roll_pitch(*rs[0:4].tolist()) if rs_finite else (math.nan, math.nan)
        if mode in (MODE_SOFT_START, MODE_RUNNING):
            targets, drive, cpg_state = (self._targets.Eval(context), self._drive.Eval(context),
                                         self._cpg.Eval(context))
            finite = {name: bool(np.isfinite(v).all()) for name, v in
                      (("joint_targets", targets), ("robot_state", rs), ("drive", drive),
                       ("cpg_state", cpg_state))}
            if stale:
                mode, reason = MODE_DAMPING, REASON_WATCHDOG
                detail = (f"watchdog: no fresh LowState for {age * 1e3:.1f} ms "
                          f"(limit {lim.watchdog_timeout * 1e3:.1f} ms)")
            elif not all(finite.values()):
                mode, reason = MODE_DAMPING, REASON_NON_FINITE
                detail = "non-finite " + ", ".join(k for k, ok in finite.items() if not ok)
            elif abs(roll) > lim.roll_limit:
                mode, reason = MODE_DAMPING, REASON_ROLL
                detail = f"roll {roll:+.3f} rad beyond +-{lim.roll_limit:.3f}"
            elif abs(pitch) > lim.pitch_limit:
                mode, reason = MODE_DAMPING, REASON_PITCH
                detail = f"pitch {pitch:+.3f} rad beyond +-{lim.pitch_limit:.3f}"

        progress = 0.0
        flags = (False, False, False, False)
        worst = 0.0
        if mode in (MODE_SOFT_START, MODE_RUNNING):
            elapsed = t - soft_t0
            fold = lim.fold_duration
            stand = fold + lim.soft_start_duration  # the end of the position ramps
            total = stand + lim.soft_start_gain_ramp
            if mode == MODE_SOFT_START and elapsed >= total:
                mode = MODE_RUNNING
            q_tgt, dq_tgt = targets[:12], targets[12:]
            if mode == MODE_RUNNING:
                progress = 1.0
                q_des, dq_des = q_tgt, dq_tgt
                kp, kd = lim.run_kp, lim.run_kd
            else:
                progress = elapsed / total if total > 0 else 1.0
                dq_des = np.zeros(12)
                kp, kd = lim.soft_kp, lim.soft_kd
                if elapsed < fold:
                    w = _smoothstep(elapsed / fold)
                    q_des = (1.0 - w) * q_start + w * self._fold_q
                elif elapsed < stand:
                    w = _smoothstep((elapsed - fold) / lim.soft_start_duration)
                    q_from = self._fold_q if fold else q_start
                    q_des = (1.0 - w) * q_from + w * q_tgt
                else:
                    g = min((elapsed - stand) / lim.soft_start_gain_ramp, 1.0) \
                        if lim.soft_start_gain_ramp > 0 else 1.0
                    q_des = q_tgt
                    kp = lim.soft_kp + g * (lim.run_kp - lim.soft_kp)
                    kd = lim.soft_kd + g * (lim.run_kd - lim.soft_kd)
            q, dq, tau, kp_v, kd_v, flags, worst = limit_command(
                q_des.tolist(), dq_des.tolist(), _ZEROS, [kp] * 12, [kd] * 12, q_meas.tolist(),
                dq_meas.tolist(), last_q.tolist(), lim)
            command = np.array(q + dq + tau + kp_v + kd_v)
            if not np.isfinite(command).all():
                mode, reason, detail = MODE_DAMPING, REASON_NON_FINITE, "non-finite motor command"
                command, flags, worst, progress = self._damping, (False,) * 4, 0.0, 0.0
        else:
            command = self._damping
        return _Decision(mode, reason, detail, command, progress, flags, worst, float(roll),
                         float(pitch), age, soft_t0, q_start, new_msg, estop, reset)

    # ------------------------------------------------------------------------------ update
    def _update(self, context, state):
        d: _Decision = self._decision.Eval(context)
        x = context.get_discrete_state(self._xd).value().copy()
        old_mode, old_reason = int(x[S_MODE]), int(x[S_REASON])
        t = context.get_time()
        if d.mode != old_mode or d.reason != old_reason:
            x[S_MODE_SINCE] = t
            level = logging.WARNING if d.mode == MODE_DAMPING else logging.INFO
            _log.log(level, "safety: %s -> %s at t = %.3f s%s", MODE_NAMES[old_mode],
                     MODE_NAMES[d.mode], t, f" ({d.detail})" if d.detail else "")
        x[S_MODE], x[S_REASON] = d.mode, d.reason
        x[S_PROGRESS], x[S_STATE_AGE] = d.progress, d.age
        x[S_ROLL], x[S_PITCH] = d.roll, d.pitch
        for slot, hit in zip((S_GAIN_CLAMPS, S_LIMIT_CLAMPS, S_JUMP_CLAMPS, S_TORQUE_CLAMPS),
                             d.flags):
            x[slot] += hit
        x[S_ESTOPS] += d.estop
        x[S_RESETS] += d.reset
        x[S_MAX_TORQUE] = d.worst_torque
        x[S_UPDATES] += 1
        x[S_SOFT_START_T0] = d.soft_t0
        x[_Q_START] = d.q_start
        if d.mode in (MODE_SOFT_START, MODE_RUNNING):
            x[_LAST_Q] = d.command[CMD_Q]
        else:
            x[_LAST_Q] = self._state.Eval(context)[robot_state.JOINT_Q]
        state.get_mutable_discrete_state(self._xd).SetFromVector(x)
        if d.new_msg is not None:
            state.get_mutable_abstract_state(self._last_msg).set_value(Shared(d.new_msg))
        if d.detail != context.get_abstract_state(self._reason_text).get_value():
            state.get_mutable_abstract_state(self._reason_text).set_value(d.detail)

    # ------------------------------------------------------------------------------ helpers
    def status(self, context) -> dict:
        """The stored status of this system's `context` as a dict (for logs and tests)."""
        x = context.get_discrete_state(self._xd).value()
        return {
            "mode": MODE_NAMES[int(x[S_MODE])],
            "reason": REASON_NAMES[int(x[S_REASON])],
            "detail": context.get_abstract_state(self._reason_text).get_value(),
            "mode_since": float(x[S_MODE_SINCE]),
            "progress": float(x[S_PROGRESS]),
            "state_age": float(x[S_STATE_AGE]),
            "roll": float(x[S_ROLL]),
            "pitch": float(x[S_PITCH]),
            "joint_limit_clamps": int(x[S_LIMIT_CLAMPS]),
            "jump_clamps": int(x[S_JUMP_CLAMPS]),
            "torque_clamps": int(x[S_TORQUE_CLAMPS]),
            "gain_clamps": int(x[S_GAIN_CLAMPS]),
            "estops": int(x[S_ESTOPS]),
            "resets": int(x[S_RESETS]),
            "max_torque": float(x[S_MAX_TORQUE]),
            "updates": int(x[S_UPDATES]),
        }
