"""OscillatorNetwork: the rhythm generator (RG) layer, four amplitude-controlled phase oscillators."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake import cpg, gaits
from dt_drake.config import CpgConfig


class OscillatorNetwork(LeafSystem):
    """Paper eqs. 1-2 as discrete state updated every `time_step` (1 ms: the paper integrates the
    oscillators at the physics rate, Supplementary S.1).

    @system
    name: OscillatorNetwork
    input_ports:
    - mu (4): intrinsic amplitudes, legs FR, FL, RR, RL
    - omega (4): intrinsic frequencies, rad/s
    output_ports:
    - cpg_state (16): r, r_dot, theta, theta_dot (four each)
    @endsystem

    The output is the state itself (no direct feedthrough), so a drive that reads `cpg_state`
    (e.g. a swing/stance-dependent omega) closes no algebraic loop.  Coupling weights w_ij and phase
    biases phi_ij come from the gait library (`dt_drake.gaits`); `none` disables coupling.
    """

    def __init__(self, config: CpgConfig | None = None, time_step: float = 1e-3):
        super().__init__()
        self.config = config = config or CpgConfig()
        config.validate()
        self.time_step = time_step
        self.weights = gaits.coupling_weights(config.gait, config.coupling_strength)
        self.biases = gaits.phase_biases(config.gait)
        self.oscillators = cpg.Oscillators(
            self.weights, self.biases, alpha=config.alpha, dt=time_step, law=config.amplitude_law,
            target_mode=config.amplitude_target, integrator=config.integrator)
        # `none` has no pattern of its own: start from the trot phases as the official code does.
        phases = gaits.gait_phases("trot" if config.gait == "none" else config.gait)
        self.default_state = cpg.initial_state(
            phases, config.initial_amplitude_max, np.random.default_rng(config.seed))
        self._mu = self.DeclareVectorInputPort("mu", 4)
        self._omega = self.DeclareVectorInputPort("omega", 4)
        state = self.DeclareDiscreteState(BasicVector(self.default_state))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("cpg_state", state)

    def _update(self, context, discrete_state):
        new = self.oscillators.step(context.get_discrete_state_vector().value(),
                                    self._mu.Eval(context), self._omega.Eval(context))
        discrete_state.get_mutable_vector().SetFromVector(new)

    def set_state(self, context, cpg_state) -> None:
        """Overwrite the oscillators' state in this system's `context`."""
        context.SetDiscreteState(np.asarray(cpg_state, dtype=float))
