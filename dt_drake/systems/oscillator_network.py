"""OscillatorNetwork: the rhythm generator (RG) layer, four amplitude-controlled phase oscillators.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake.core import cpg, gaits, rates
from dt_drake.core.config import CpgConfig


class OscillatorNetwork(LeafSystem):
    """Paper eqs. 1-2, integrated in 1 ms sub-steps (`rates.CPG_DT`; the paper integrates the
    oscillators at its 1 kHz physics rate, Supplementary S.1) whatever the physics step.

    @system
    name: OscillatorNetwork
    input_ports:
    - mu (4): intrinsic amplitudes, legs FR, FL, RR, RL
    - omega (4): intrinsic frequencies, rad/s (with `phase_omega`: while a leg swings)
    - omega_stance (4): only with `phase_omega`: the intrinsic frequencies while in stance
    output_ports:
    - cpg_state (16): r, r_dot, theta, theta_dot (four each)
    - cpg_trajectory (1 + 16 (n + 1)): only with `drive_period`; see below
    @endsystem

    `num_robots` = N > 1 (held drive only: the batched engine, `dt_drake.builders.fleet`): every
    port holds N robots one after the other (mu, omega 4 N; cpg_state 16 N) and one update
    computes all N trajectories in one numpy pass (`cpg.Oscillators.trajectories`); the
    trajectory is [t_start, robot 0's s_0..s_n, robot 1's, ...].  N = 1 is the system above.

    Per tick (`drive_period=None`): the state is cpg_state, updated every 1 ms from the inputs of
    that instant (a drive that reads cpg_state at every tick, such as the hardware's DriveGate).

    Held drive (`drive_period`, e.g. the policy's 10 ms): the drive only changes at those ticks,
    and within a period the oscillators do not feed back on the body, so one update per period
    computes the period's n = drive_period / 1 ms sub-steps at once (closed form when uncoupled,
    `cpg.Oscillators.trajectory`).  The state is `cpg_trajectory` = [t_start, s_0, ..., s_n];
    `cpg_state` picks the sub-step state that holds at the context's time (`cpg.sample_index`),
    so it reads exactly as the per-tick state would at any time it is pulled (tests compare
    them).  PatternFormation reads the trajectory and computes the period's joint targets once.
    `phase_omega` (held only) takes the open-loop drive's phase-dependent omega as two held
    inputs, omega (swing) and omega_stance, and picks one per leg at every sub-step from the
    phase at its start, as the per-tick drive does (`cpg.Oscillators.trajectory`).

    The output has no direct feedthrough from the drive, so a drive that reads `cpg_state`
    closes no algebraic loop.  Coupling weights w_ij and phase biases phi_ij come from the gait
    library (`dt_drake.core.gaits`); `none` disables coupling.
    """

    def __init__(self, config: CpgConfig | None = None, drive_period: float | None = None,
                 phase_omega: bool = False, num_robots: int = 1):
        super().__init__()
        if phase_omega and drive_period is None:
            raise ValueError("phase_omega needs a drive_period (per tick, the drive computes omega "
                             "from cpg_state itself)")
        if num_robots < 1 or (num_robots > 1 and (drive_period is None or phase_omega)):
            raise ValueError(f"num_robots {num_robots}: more than one robot needs a held drive "
                             "(drive_period) without phase_omega")
        self.num_robots = N = num_robots
        self.config = config = config or CpgConfig()
        config.validate()
        self.time_step = dt = rates.CPG_DT
        self.set_coupling(config.gait, config.coupling_strength)
        # `none` has no pattern of its own: start from the trot phases as the official code does.
        phases = gaits.gait_phases("trot" if config.gait == "none" else config.gait)
        self.default_state = cpg.initial_state(
            phases, config.initial_amplitude_max, np.random.default_rng(config.seed))
        self._mu = self.DeclareVectorInputPort("mu", 4 * N)
        self._omega = self.DeclareVectorInputPort("omega", 4 * N)
        self.drive_period = drive_period
        if drive_period is None:
            self.substeps = 0
            state = self.DeclareDiscreteState(BasicVector(self.default_state))
            self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
            self.DeclareStateOutputPort("cpg_state", state)
            return
        # The oscillators' 1 ms sub-step must divide the drive period.
        self.substeps = rates.steps_per_period(dt, drive_period, "oscillator sub-step",
                                               "drive_period")
        self._omega_stance = self.DeclareVectorInputPort("omega_stance", 4) if phase_omega \
            else None
        state = self.DeclareDiscreteState(BasicVector(self._packed(
            0.0, np.tile(self.default_state, (N, 1)))))
        self.DeclarePeriodicDiscreteUpdateEvent(
            drive_period, 0.0, self._update_period if N == 1 else self._update_robots)
        self.DeclareVectorOutputPort("cpg_state", 16 * N, self._calc_state,
                                     prerequisites_of_calc={self.time_ticket(), self.xd_ticket()})
        self.DeclareStateOutputPort("cpg_trajectory", state)

    def set_coupling(self, gait: str, strength: float) -> None:
        """Couple the oscillators with `gait`'s phase biases at w_ij = `strength` (`none`: not at
        all), from the next update on; the config and every context stay as they are.  Outside
        construction only the training aid `coupling_assist` calls it (dt_drake.envs), between
        episodes or, for an assist on the run-up only, when the base reaches its release line."""
        self.weights = gaits.coupling_weights(gait, strength)
        self.biases = gaits.phase_biases(gait)
        self.oscillators = cpg.Oscillators.of(self.config, gait, strength, rates.CPG_DT)

    @property
    def trajectory_size(self) -> int:
        return 1 + 16 * (self.substeps + 1) * self.num_robots

    def _packed(self, t_start: float, state) -> np.ndarray:
        """[t_start, s_0..s_n] with every s_k = `state` ((16,), or (N, 16) for N robots)."""
        rows = np.repeat(np.reshape(state, (-1, 1, 16)), self.substeps + 1, axis=1)
        return np.concatenate([[t_start], rows.ravel()])

    def robot_trajectories(self, packed: np.ndarray) -> np.ndarray:
        """The packed trajectory's states as (N, n + 1, 16) (a view)."""
        return packed[1:].reshape(self.num_robots, self.substeps + 1, 16)

    def state_at(self, packed: np.ndarray, t: float) -> np.ndarray:
        """The cpg_state (16 N) holding at time t in a packed trajectory [t_start, s_0, ...]."""
        k = cpg.sample_index(t, packed[0], self.time_step, self.substeps)
        if self.num_robots == 1:
            return packed[1 + 16 * k:17 + 16 * k]
        return self.robot_trajectories(packed)[:, k].ravel()

    def _update(self, context, discrete_state):
        new = self.oscillators.step(context.get_discrete_state_vector().value(),
                                    self._mu.Eval(context), self._omega.Eval(context))
        discrete_state.get_mutable_vector().SetFromVector(new)

    def _update_period(self, context, discrete_state):
        t = context.get_time()
        now = self.state_at(context.get_discrete_state_vector().value(), t)
        stance = None if self._omega_stance is None else self._omega_stance.Eval(context)
        traj = self.oscillators.trajectory(now, self._mu.Eval(context), self._omega.Eval(context),
                                           self.substeps, omega_stance=stance)
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([[t], traj.ravel()]))

    def _update_robots(self, context, discrete_state):
        t = context.get_time()
        packed = context.get_discrete_state_vector().value()
        N = self.num_robots
        now = self.state_at(packed, t).reshape(N, 16)
        traj = self.oscillators.trajectories(now, self._mu.Eval(context).reshape(N, 4),
                                             self._omega.Eval(context).reshape(N, 4),
                                             self.substeps)
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([[t], traj.ravel()]))

    def _calc_state(self, context, output):
        output.SetFromVector(self.state_at(context.get_discrete_state_vector().value(),
                                           context.get_time()))

    def set_state(self, context, cpg_state, robot: int | None = None) -> None:
        """Overwrite the oscillators' state in this system's `context` (from its time on): all
        robots' (16 N), or with `robot` that robot's alone (16; the batched engine's reset of one
        robot while the others run on)."""
        cpg_state = np.asarray(cpg_state, dtype=float)
        if self.drive_period is None:
            context.SetDiscreteState(cpg_state)
            return
        if robot is None:
            context.SetDiscreteState(self._packed(context.get_time(), cpg_state))
            return
        packed = context.get_mutable_discrete_state_vector().get_mutable_value()
        self.robot_trajectories(packed)[robot] = cpg_state  # every sub-step: holds at any time
