"""BridgeTelemetry: the bridge's status on LCM and its LowCmd / drive records in the LCM log."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.core.hardware_config import HardwareConfig
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, LowCmd
from dt_drake.systems import low_state_decoder as dec
from dt_drake.systems import safety_layer as sl

_HW = HardwareConfig()  # the `hardware:` section's defaults are the telemetry's


class BridgeTelemetry(LeafSystem):
    """Publishes `bridge_status_t`, and writes the commands and drive to the bridge's LCM log.

    @system
    name: BridgeTelemetry
    input_ports:
    - low_cmd (abstract LowCmd): what is (or, in a dry run, would be) sent
    - safety_status (16, SafetyLayer layout)
    - safety_reason (abstract str)
    - decoder_status (7, LowStateDecoder layout)
    - drive (12): mu, omega, x_offset as fed to the oscillators
    output_ports: (none)
    @endsystem

    Periodic publish events: every `command_period` the LowCmd goes to `log` on LCM_Low_Cmd
    (the same value the LcmPublisherSystem sends at the same instants); every `status_period` a
    `dt_lcm.bridge_status_t` on `status_channel` (published when `publish` is true, logged when a
    log is given); every `action_period` a `dt_lcm.policy_action_t` of the drive on
    `action_channel` (same rule).  `log` is any object with `write(channel, data)` (see
    `dt_drake.diagrams.hardware.BridgeLog`).  `sent` counts the commands published (it is telemetry, kept
    in the Python object, not in the Context).
    """

    def __init__(self, lcm, log, *, command_period: float,
                 status_period: float = 1.0 / _HW.status_rate,
                 action_period: float = 1.0 / _HW.action_rate, publish: bool = True,
                 commands_published: bool = True, status_channel: str = _HW.status_channel,
                 action_channel: str = _HW.action_channel):
        super().__init__()
        self._lcm, self._log = lcm, log
        self._publish = bool(publish)
        self._commands_published = bool(commands_published)
        self.status_channel, self.action_channel = status_channel, action_channel
        self.sent = 0
        self._cmd = self.DeclareAbstractInputPort("low_cmd", AbstractValue.Make(LowCmd()))
        self._status = self.DeclareVectorInputPort("safety_status", sl.STATUS_SIZE)
        self._reason = self.DeclareAbstractInputPort("safety_reason", AbstractValue.Make(""))
        self._decoder = self.DeclareVectorInputPort("decoder_status", dec.STATUS_SIZE)
        self._drive = self.DeclareVectorInputPort("drive", 12)
        self.DeclarePeriodicPublishEvent(command_period, 0.0, self._on_command)
        if self._publish or log is not None:
            self.DeclarePeriodicPublishEvent(status_period, 0.0, self._on_status)
            self.DeclarePeriodicPublishEvent(action_period, 0.0, self._on_action)

    @staticmethod
    def _utime(context) -> int:
        return int(round(context.get_time() * 1e6))

    def _emit(self, channel: str, data: bytes) -> None:
        if self._publish:
            self._lcm.Publish(channel, data, None)
        if self._log is not None:
            self._log.write(channel, data)

    def _on_command(self, context):
        if self._commands_published:
            self.sent += 1
        if self._log is not None:
            self._log.write(CHANNEL_LOW_CMD, self._cmd.Eval(context).encode())

    def _on_status(self, context):
        from dt_drake.lcm.dt_lcm import bridge_status_t

        s = self._status.Eval(context)
        d = self._decoder.Eval(context)
        msg = bridge_status_t()
        msg.utime = self._utime(context)
        mode = int(s[sl.S_MODE])
        msg.mode = mode
        reason = self._reason.Eval(context)
        msg.reason = reason if reason else sl.REASON_NAMES[int(s[sl.S_REASON])]
        age = s[sl.S_STATE_AGE]
        msg.state_age_us = int(min(age, 9e12) * 1e6) if math.isfinite(age) else -1
        msg.rejected_payloads = int(d[dec.ST_REJECTED])
        msg.sent = int(self.sent)
        msg.last_tick = int(d[dec.ST_LAST_TICK])
        self._emit(self.status_channel, msg.encode())

    def _on_action(self, context):
        from dt_drake.lcm.dt_lcm import policy_action_t

        v = self._drive.Eval(context)  # NaN is recorded as NaN (LCM doubles carry it)
        msg = policy_action_t()
        msg.utime = self._utime(context)
        msg.mu, msg.omega, msg.x_offset = ([float(x) for x in v[i:i + 4]] for i in (0, 4, 8))
        self._emit(self.action_channel, msg.encode())
