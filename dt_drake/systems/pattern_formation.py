"""PatternFormation: the PF layer, CPG state -> foot trajectories -> joint targets by analytic IK.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from dt_drake.core import cpg, kinematics, rates
from dt_drake.core.config import PatternConfig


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

    With an `oscillators` of `num_robots` = N > 1 (held drive only: the batched engine), every
    port holds N robots one after the other (x_offset 4 N, foot_positions 12 N, joint_targets
    24 N, ik_reachable 4 N) and the period's targets of all N robots come from one batched IK
    pass (`kinematics.leg_ik` on (N, steps, 4, 3)).
    """

    def __init__(self, config: PatternConfig | None = None, oscillators=None,
                 time_step: float = rates.PHYSICS_DT):
        super().__init__()
        self.config = config = config or PatternConfig()
        config.validate()
        self._oscillators = oscillators
        held = oscillators is not None and oscillators.drive_period is not None
        self.num_robots = N = oscillators.num_robots if held else 1
        if held:
            self._traj = self.DeclareVectorInputPort("cpg_trajectory", oscillators.trajectory_size)
        else:
            self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._x_offset = self.DeclareVectorInputPort("x_offset", 4 * N)
        inputs = {self.all_input_ports_ticket()}
        if held:
            self._period = oscillators.drive_period
            steps = rates.steps_per_period(time_step, self._period, "time_step", "drive period")
            dt, n = oscillators.time_step, oscillators.substeps
            # Sub-step index holding at each physics step of a period: ceil(j h / dt).
            indices = sorted({cpg.sample_index(j * time_step, 0.0, dt, n)
                              for j in range(1, steps)})
            self._rows = {k: i for i, k in enumerate(indices)}
            self._period_targets = self.DeclareCacheEntry(
                "joint targets at the period's physics steps",
                ValueProducer(allocate=AbstractValue.Make([]).Clone,
                              calc=self._calc_period_targets if N == 1
                              else self._calc_robots_period_targets),
                prerequisites_of_calc=inputs)
            self.cpg_state = self._held_cpg_state
            calc_targets = self._calc_held_targets
            targets_prerequisites = {self.time_ticket(), *inputs}
        else:
            self.cpg_state = lambda context: self._cpg.Eval(context)
            calc_targets = self._calc_targets
            targets_prerequisites = inputs
        every = {self.time_ticket(), *inputs} if held else inputs
        self.DeclareVectorOutputPort("foot_positions", 12 * N, self._calc_feet,
                                     prerequisites_of_calc=every)
        self.DeclareVectorOutputPort("joint_targets", 24 * N, calc_targets,
                                     prerequisites_of_calc=targets_prerequisites)
        self.DeclareVectorOutputPort("ik_reachable", 4 * N, self._calc_reachable,
                                     prerequisites_of_calc=every)

    def _held_cpg_state(self, context) -> np.ndarray:
        return self._oscillators.state_at(self._traj.Eval(context), context.get_time())

    def _feet_of(self, cpg_states, x_offset) -> np.ndarray:
        c = self.config
        return cpg.foot_targets(cpg_states, x_offset, step_length=c.step_length, height=c.height,
                                clearance=c.ground_clearance, penetration=c.ground_penetration)

    def feet(self, context) -> np.ndarray:
        """The foot targets (4, 3), or (N, 4, 3) for N robots."""
        if self.num_robots == 1:
            return self._feet_of(self.cpg_state(context), self._x_offset.Eval(context))
        c = self.config
        return cpg.foot_targets_batch(self.cpg_state(context).reshape(-1, 16),
                                      self._x_offset.Eval(context).reshape(-1, 4),
                                      step_length=c.step_length, height=c.height,
                                      clearance=c.ground_clearance,
                                      penetration=c.ground_penetration)

    def _targets_of(self, feet) -> np.ndarray:
        """Joint targets (24 N) for foot targets (4, 3) or (N, 4, 3)."""
        q, _ = kinematics.leg_ik(feet)
        q = q.reshape(-1, 12)
        return np.concatenate([q, np.zeros_like(q)], axis=1).ravel()

    def _calc_feet(self, context, output):
        output.SetFromVector(self.feet(context).ravel())

    def _calc_targets(self, context, output):
        output.SetFromVector(self._targets_of(self.feet(context)))

    def _calc_period_targets(self, context, value):
        traj = self._traj.Eval(context)
        x_offset = self._x_offset.Eval(context)
        # One pose at a time: the scalar IK beats numpy's batch on a few rows in this callback.
        value.set_value([np.concatenate([kinematics.leg_ik(
            self._feet_of(traj[1 + 16 * k:17 + 16 * k], x_offset))[0].ravel(), _ZERO_VELOCITY])
            for k in self._rows])

    def _calc_robots_period_targets(self, context, value):
        osc = self._oscillators
        traj = osc.robot_trajectories(self._traj.Eval(context))[:, list(self._rows)]
        x_offset = self._x_offset.Eval(context).reshape(-1, 4)
        c = self.config
        feet = cpg.foot_targets_batch(traj, x_offset[:, None], step_length=c.step_length,
                                      height=c.height, clearance=c.ground_clearance,
                                      penetration=c.ground_penetration)  # (N, rows, 4, 3)
        q, _ = kinematics.leg_ik(feet)
        q = q.reshape(q.shape[0], q.shape[1], 12)
        rows = np.concatenate([q, np.zeros_like(q)], axis=2)  # (N, rows, 24)
        value.set_value([rows[:, i].ravel() for i in range(rows.shape[1])])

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
            output.SetFromVector(self._targets_of(self.feet(context)))
        else:
            output.SetFromVector(self._period_targets.Eval(context)[row])

    def _calc_reachable(self, context, output):
        _, reachable = kinematics.leg_ik(self.feet(context))
        output.SetFromVector(reachable.astype(float))
