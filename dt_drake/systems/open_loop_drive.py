"""OpenLoopDrive: a constant supraspinal drive for running the CPG without a policy."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from dt_drake.core import cpg
from dt_drake.core.config import DriveConfig


class OpenLoopDrive(LeafSystem):
    """Constant mu and x_offset; omega switches between a swing and a stance value by phase.

    @system
    name: OpenLoopDrive
    input_ports:
    - cpg_state (16)
    output_ports:
    - mu (4)
    - omega (4)
    - x_offset (4)
    - omega_swing (4)
    - omega_stance (4)
    @endsystem

    `mu` and `x_offset` depend on nothing (computed once and cached); `omega` depends on the
    oscillator phases, which are state of the OscillatorNetwork, so there is no algebraic loop.
    `omega_swing` and `omega_stance` are the two constants: an OscillatorNetwork built with
    `phase_omega` takes them and picks between them itself, once per drive period.
    """

    def __init__(self, config: DriveConfig | None = None):
        super().__init__()
        self.config = config = config or DriveConfig()
        config.validate()
        self._mu = np.array(config.mu, dtype=float)
        self._x_offset = np.array(config.x_offset, dtype=float)
        self._omegas = list(zip(config.omega_swing, config.omega_stance))
        self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        constant = {self.nothing_ticket()}
        self.DeclareVectorOutputPort("mu", 4, lambda c, o: o.SetFromVector(self._mu),
                                     prerequisites_of_calc=constant)
        # A constant omega (swing = stance) depends on nothing; otherwise on the phases.
        constant_omega = config.omega_swing == config.omega_stance
        self.DeclareVectorOutputPort(
            "omega", 4, self._calc_omega,
            prerequisites_of_calc=constant if constant_omega else
            {self.input_port_ticket(self._cpg.get_index())})
        self.DeclareVectorOutputPort("x_offset", 4, lambda c, o: o.SetFromVector(self._x_offset),
                                     prerequisites_of_calc=constant)
        for name, values in (("omega_swing", config.omega_swing),
                             ("omega_stance", config.omega_stance)):
            values = np.array(values, dtype=float)
            self.DeclareVectorOutputPort(name, 4, lambda c, o, v=values: o.SetFromVector(v),
                                         prerequisites_of_calc=constant)

    def _calc_omega(self, context, output):
        theta = self._cpg.Eval(context)[cpg.THETA].tolist()
        output.SetFromVector([swing if math.sin(t) > 0.0 else stance
                              for t, (swing, stance) in zip(theta, self._omegas)])
