"""DriveGate: holds the CPG in a four-feet-down stance until the safety layer hands over."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from dt_drake.core import cpg
from dt_drake.core.hardware_config import HardwareConfig


class DriveGate(LeafSystem):
    """Passes the drive (mu, omega, x_offset) to the oscillators only while `run_enable` is 1.

    @system
    name: DriveGate
    input_ports:
    - mu (4)
    - omega (4, rad/s)
    - x_offset (4, m)
    - cpg_state (16)
    - run_enable (1): SafetyLayer's, 1 while running
    output_ports:
    - mu (4)
    - omega (4, rad/s)
    - x_offset (4, m)
    @endsystem

    While closed, mu and x_offset pass unchanged and omega = -hold_gain sin(2 theta): every
    phase settles on the nearest of 0 and pi, where the pattern formation puts each foot on the
    ground (sin theta = 0), so the soft start ramps to a still, four-feet-down stance with the
    amplitude the drive asks for, and the trot starts from there when the gate opens.  A
    non-finite drive passes through untouched in both states (the SafetyLayer sees it and damps).
    """

    def __init__(self, hold_gain: float = HardwareConfig.hold_gain):
        super().__init__()
        self.hold_gain = float(hold_gain)
        self._mu = self.DeclareVectorInputPort("mu", 4)
        self._omega = self.DeclareVectorInputPort("omega", 4)
        self._x_offset = self.DeclareVectorInputPort("x_offset", 4)
        self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._enable = self.DeclareVectorInputPort("run_enable", 1)
        tk = self.input_port_ticket
        self.DeclareVectorOutputPort("mu", 4, lambda c, o: o.SetFromVector(self._mu.Eval(c)),
                                     prerequisites_of_calc={tk(self._mu.get_index())})
        self.DeclareVectorOutputPort(
            "omega", 4, self._calc_omega,
            prerequisites_of_calc={tk(p.get_index())
                                   for p in (self._omega, self._cpg, self._enable)})
        self.DeclareVectorOutputPort(
            "x_offset", 4, lambda c, o: o.SetFromVector(self._x_offset.Eval(c)),
            prerequisites_of_calc={tk(self._x_offset.get_index())})

    def _calc_omega(self, context, output):
        omega = self._omega.Eval(context)
        if self._enable.Eval(context)[0] > 0.5 or not np.isfinite(omega).all():
            output.SetFromVector(omega)
        else:
            theta = self._cpg.Eval(context)[cpg.THETA]
            output.SetFromVector(-self.hold_gain * np.sin(2.0 * theta))
