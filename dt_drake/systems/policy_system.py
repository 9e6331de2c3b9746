"""PolicySystem: a trained supraspinal drive inside the Diagram, acting at 100 Hz."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake.core.config import ConfigError
from dt_drake.core.rates import CONTROL_DT
from dt_drake.task.policy_io import PolicyIO


class PolicySystem(LeafSystem):
    """Reads the same ports as the env, assembles the same observation, outputs mu, omega, x_offset.

    @system
    name: PolicySystem
    input_ports:
    - one port per Diagram output the policy's observation groups need (e.g. robot_state,
      contact_forces, cpg_state, feet_gap_distances), same names and sizes
    output_ports:
    - mu (4)
    - omega (4)
    - x_offset (4)
    - action (n_a): the last action, in [-1, 1] (or +-1 / action.scale, its env's space)
    @endsystem

    State: the previous action and the drive it produced, updated every 10 ms (the paper's 100 Hz
    policy) by an unrestricted update, which Drake applies before the same tick's discrete
    updates.  So the CPG steps with the new drive from that tick on, as in the gym env, which
    fixes its inputs before stepping: with float64 actions a Diagram rollout repeats the env's to
    the bit (tests/systems/test_policy_system.py).  A non-finite policy output is replaced by 0
    (mid-range), as the env does: both go through one PolicyIO (dt_drake.task.policy_io).
    """

    def __init__(self, policy, port_sizes: dict[str, int], v_des: float | None = None):
        super().__init__()
        self.policy = policy
        self.io = io = PolicyIO(policy.env_config, port_sizes)
        lo, hi = policy.env_config.episode.v_des_range
        io.command((lo + hi) / 2 if v_des is None else v_des)
        if io.observation_size != policy.observation_size:
            raise ConfigError(f"policy: {policy.source} expects {policy.observation_size} "
                              f"observations, the diagram's ports give {io.observation_size}")
        self.port_names = io.port_names
        self._inputs = {name: self.DeclareVectorInputPort(name, port_sizes[name])
                        for name in self.port_names}
        n_a = io.action_size
        mu, omega, x_off = io.drive(np.zeros(n_a))
        self._n_a = n_a
        state = self.DeclareDiscreteState(
            BasicVector(np.concatenate([np.zeros(n_a), mu, omega, x_off])))
        # An unrestricted update: at each 10 ms tick Drake applies it before the tick's discrete
        # updates (oscillators, plant), so the new drive acts from that physics step on.
        self.DeclarePeriodicUnrestrictedUpdateEvent(CONTROL_DT, 0.0, self._update)
        for name, start in (("mu", n_a), ("omega", n_a + 4), ("x_offset", n_a + 8)):
            self.DeclareVectorOutputPort(
                name, 4, lambda c, o, s=start: o.SetFromVector(
                    c.get_discrete_state_vector().value()[s:s + 4]),
                prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "action", n_a, lambda c, o: o.SetFromVector(
                c.get_discrete_state_vector().value()[:n_a]),
            prerequisites_of_calc={self.xd_ticket()})
        self._state_index = state

    @property
    def v_des(self) -> float:
        return self.io.v_des

    @property
    def actions(self):
        return self.io.actions

    def _update(self, context, state):
        previous = context.get_discrete_state_vector().value()[:self._n_a]
        signals = {name: port.Eval(context) for name, port in self._inputs.items()}
        obs = self.io.observe(signals, previous)
        action, _, (mu, omega, x_off) = self.io.act(self.policy.act(obs))
        state.get_mutable_discrete_state().get_mutable_vector().SetFromVector(
            np.concatenate([action, mu, omega, x_off]))


def add_policy_system(builder, loaded, observations: dict, *, name: str = "policy",
                      v_des: float | None = None) -> dict:
    """Add a PolicySystem for `loaded` (dt_drake.builders.policy.LoadedPolicy) fed from `observations`
    ({port name: output port}, the same names as the locomotion Diagram's), commanded `v_des`
    (m/s; None or 0: the middle of its trained range); returns
    {"mu", "omega", "x_offset": its output ports, "system": it}.  Shared by the simulation
    Diagram and the hardware bridge."""
    from dt_drake.core.config import ConfigError

    system = builder.AddNamedSystem(name, PolicySystem(
        loaded, {k: port.size() for k, port in observations.items()}, v_des or None))
    for port_name in system.port_names:
        if port_name not in observations:
            raise ConfigError(f"policy: its observation needs port {port_name!r}, which this "
                              "diagram does not provide")
        builder.Connect(observations[port_name], system.GetInputPort(port_name))
    return {**{k: system.GetOutputPort(k) for k in ("mu", "omega", "x_offset")}, "system": system}
