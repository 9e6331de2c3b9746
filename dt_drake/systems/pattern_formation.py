"""PatternFormation: the PF layer, CPG state -> foot trajectories -> joint targets by analytic IK."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from dt_drake import cpg, kinematics
from dt_drake.config import PatternConfig


_ZERO_VELOCITY = np.zeros(12)


class PatternFormation(LeafSystem):
    """Paper eqs. 3-4, then inverse kinematics, feeding the plant's joint PD.

    @system
    name: PatternFormation
    input_ports:
    - cpg_state (16)
    - x_offset (4): oscillation set-points along x, metres (supraspinal, bypasses the RG)
    output_ports:
    - foot_positions (12): desired foot centres in each leg's hip frame, legs FR, FL, RR, RL
    - joint_targets (24): desired joint positions (12, A1 order) then desired velocities (12, zero)
    - ik_reachable (4): 1 where the foot target was reachable as given, 0 where IK projected it
    @endsystem

    The desired joint velocity is zero, so Kd acts as joint damping (the official code's PD).
    Outputs depend on the inputs only; only `joint_targets` is pulled every physics step.
    """

    def __init__(self, config: PatternConfig | None = None):
        super().__init__()
        self.config = config = config or PatternConfig()
        config.validate()
        self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._x_offset = self.DeclareVectorInputPort("x_offset", 4)
        inputs = {self.all_input_ports_ticket()}
        self.DeclareVectorOutputPort("foot_positions", 12, self._calc_feet, prerequisites_of_calc=inputs)
        self.DeclareVectorOutputPort("joint_targets", 24, self._calc_targets, prerequisites_of_calc=inputs)
        self.DeclareVectorOutputPort("ik_reachable", 4, self._calc_reachable, prerequisites_of_calc=inputs)

    def feet(self, context) -> np.ndarray:
        c = self.config
        return cpg.foot_targets(
            self._cpg.Eval(context), self._x_offset.Eval(context), step_length=c.step_length,
            height=c.height, clearance=c.ground_clearance, penetration=c.ground_penetration)

    def _calc_feet(self, context, output):
        output.SetFromVector(self.feet(context).ravel())

    def _calc_targets(self, context, output):
        q, _ = kinematics.leg_ik(self.feet(context))
        output.SetFromVector(np.concatenate([q.ravel(), _ZERO_VELOCITY]))

    def _calc_reachable(self, context, output):
        _, reachable = kinematics.leg_ik(self.feet(context))
        output.SetFromVector(reachable.astype(float))
