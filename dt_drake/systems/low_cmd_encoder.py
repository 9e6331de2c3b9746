"""LowCmdEncoder: the SafetyLayer's motor command as the Unitree LowCmd struct for LCM."""

from __future__ import annotations

import logging

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from dt_drake.lcm.checks import SealedLowCmd
from dt_drake.lcm.unitree import DAMPING_KD, LOW_LEVEL, MODE_SERVO
from dt_drake.systems.safety_layer import CMD_DQ, CMD_KD, CMD_KP, CMD_Q, CMD_SIZE, CMD_TAU
from dt_drake.systems.shared_value import shared_copies

#: LowCmd sealed with a CRC-32 (dt_drake.lcm.checks; lcm_server overwrites the field with its own)
#: whose Drake copies (output cache, publisher) share the instance.
SentLowCmd = shared_copies(SealedLowCmd)

_log = logging.getLogger(__name__)


class LowCmdEncoder(LeafSystem):
    """Packs `motor_command` into a `LowCmd` (levelFlag 0xFF, motors 0..11 in servo mode 0x0A).

    @system
    name: LowCmdEncoder
    input_ports:
    - motor_command (60): q, dq, tau, kp, kd (SafetyLayer layout)
    output_ports:
    - low_cmd (abstract LowCmd, for LcmPublisherSystem)
    @endsystem

    The payload is sealed with a CRC-32 in its `crc` field (`dt_drake.lcm.checks`), which the
    simulated robot checks; lcm_server copies the payload over its LowCmd and its UDP sender
    computes its own CRC into that field.  Defence in depth: a non-finite command (the SafetyLayer never produces one) becomes
    the damping command instead of an exception in the publisher.
    """

    def __init__(self, damping_kd: float = DAMPING_KD):
        super().__init__()
        self.damping_kd = float(damping_kd)
        self._cmd = self.DeclareVectorInputPort("motor_command", CMD_SIZE)
        self.DeclareAbstractOutputPort(
            "low_cmd", lambda: AbstractValue.Make(SentLowCmd.damping(self.damping_kd)), self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._cmd.get_index())})

    def _calc(self, context, output):
        c = self._cmd.Eval(context)
        if np.isfinite(c).all():
            msg = SentLowCmd.from_joints(c[CMD_Q], c[CMD_DQ], c[CMD_TAU], c[CMD_KP], c[CMD_KD],
                                         mode=MODE_SERVO)
        else:
            _log.error("non-finite motor command reached the encoder; sending damping")
            msg = SentLowCmd.damping(self.damping_kd)
        msg.level_flag = LOW_LEVEL
        output.set_value(msg)
