"""PatternFormation: the PF layer, CPG state -> foot trajectories -> joint targets by analytic IK.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from dt_drake import cpg, kinematics, rates
from dt_drake.config import PatternConfig


_ZERO_VELOCITY = np.zeros(12)


class PatternFormation(LeafSystem):
    """Paper eqs. 3-4, then inverse kinematics, feeding the plant's joint PD.

    @system
    name: PatternFormation
    input_ports:
    - cpg_state (16), or cpg_trajectory (1 + 16 (n + 1)) when built for a held drive
    - x_offset (4): oscillation set-points along x, metres (supraspinal, bypasses the RG)
    output_ports:
    - foot_positions (12): desired foot centres in each leg's hip frame, legs FR, FL, RR, RL
    - joint_targets (24): desired joint positions (12, A1 order) then desired velocities (12, zero)
    - ik_reachable (4): 1 where the foot target was reachable as given, 0 where IK projected it
    @endsystem

    The desired joint velocity is zero, so Kd acts as joint damping (the official code's PD).

    Per tick (`oscillators=None`): outputs depend on the inputs only; only `joint_targets` is
    pulled every physics step.  Held drive (`oscillators` = an OscillatorNetwork built with a
    `drive_period`, and the plant's `time_step`): the input is the oscillators' period
    trajectory; the joint targets at the period's physics steps are computed together when the
    trajectory or x_offset changes (a cache entry), and `joint_targets` only picks the one for
    the context's time -- the one Python call per physics step.  The drive tick itself and any
    time off the physics grid are computed on their own, so every output reads at any time
    what the per-tick system would (to rounding).
    """

    def __init__(self, config: PatternConfig | None = None, oscillators=None,
                 time_step: float = rates.PHYSICS_DT):
        super().__init__()
        self.config = config = config or PatternConfig()
        config.validate()
        self._oscillators = oscillators
        held = oscillators is not None and oscillators.drive_period is not None
        if held:
            self._traj = self.DeclareVectorInputPort("cpg_trajectory", oscillators.trajectory_size)
        else:
            self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._x_offset = self.DeclareVectorInputPort("x_offset", 4)
        inputs = {self.all_input_ports_ticket()}
        if held:
            if not rates.divides(time_step, oscillators.drive_period):
                raise ValueError(f"time_step {time_step} s does not divide the drive period "
                                 f"{oscillators.drive_period} s")
            self._period = oscillators.drive_period
            steps = round(self._period / time_step)
            dt, n = oscillators.time_step, oscillators.substeps
            # Sub-step index holding at each physics step of a period: ceil(j h / dt).
            indices = sorted({cpg.sample_index(j * time_step, 0.0, dt, n)
                              for j in range(1, steps)})
            self._rows = {k: i for i, k in enumerate(indices)}
            self._period_targets = self.DeclareCacheEntry(
                "joint targets at the period's physics steps",
                ValueProducer(allocate=AbstractValue.Make([]).Clone,
                              calc=self._calc_period_targets),
                prerequisites_of_calc=inputs)
            self.cpg_state = self._held_cpg_state
            calc_targets = self._calc_held_targets
            targets_prerequisites = {self.time_ticket(), *inputs}
        else:
            self.cpg_state = lambda context: self._cpg.Eval(context)
            calc_targets = self._calc_targets
            targets_prerequisites = inputs
        every = {self.time_ticket(), *inputs} if held else inputs
        self.DeclareVectorOutputPort("foot_positions", 12, self._calc_feet,
                                     prerequisites_of_calc=every)
        self.DeclareVectorOutputPort("joint_targets", 24, calc_targets,
                                     prerequisites_of_calc=targets_prerequisites)
        self.DeclareVectorOutputPort("ik_reachable", 4, self._calc_reachable,
                                     prerequisites_of_calc=every)

    def _held_cpg_state(self, context) -> np.ndarray:
        return self._oscillators.state_at(self._traj.Eval(context), context.get_time())

    def _feet_of(self, cpg_states, x_offset) -> np.ndarray:
        c = self.config
        return cpg.foot_targets(cpg_states, x_offset, step_length=c.step_length, height=c.height,
                                clearance=c.ground_clearance, penetration=c.ground_penetration)

    def feet(self, context) -> np.ndarray:
        return self._feet_of(self.cpg_state(context), self._x_offset.Eval(context))

    def _calc_feet(self, context, output):
        output.SetFromVector(self.feet(context).ravel())

    def _calc_targets(self, context, output):
        q, _ = kinematics.leg_ik(self.feet(context))
        output.SetFromVector(np.concatenate([q.ravel(), _ZERO_VELOCITY]))

    def _calc_period_targets(self, context, value):
        traj = self._traj.Eval(context)
        x_offset = self._x_offset.Eval(context)
        # One pose at a time: the scalar IK beats numpy's batch on a few rows in this callback.
        value.set_value([np.concatenate([kinematics.leg_ik(
            self._feet_of(traj[1 + 16 * k:17 + 16 * k], x_offset))[0].ravel(), _ZERO_VELOCITY])
            for k in self._rows])

    def _calc_held_targets(self, context, output):
        t = context.get_time()
        period = self._period
        k = cpg.sample_index(t - math.floor(t / period + 1e-9) * period, 0.0,
                             self._oscillators.time_step, self._oscillators.substeps)
        row = self._rows.get(k)
        if row is None:
            # A drive tick (k = 0: before the oscillators' update the last state of the old
            # trajectory, after it the first of the new one, the same state; the cache would be
            # recomputed on the old trajectory for the new x_offset) or off the physics grid.
            q, _ = kinematics.leg_ik(self.feet(context))
            output.SetFromVector(np.concatenate([q.ravel(), _ZERO_VELOCITY]))
        else:
            output.SetFromVector(self._period_targets.Eval(context)[row])

    def _calc_reachable(self, context, output):
        _, reachable = kinematics.leg_ik(self.feet(context))
        output.SetFromVector(reachable.astype(float))
