"""OscillatorNetwork as a Drake system: same numbers as the numpy math, 1 kHz discrete updates."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from dt_drake.core import cpg, gaits
from dt_drake.core.config import ConfigError, CpgConfig
from dt_drake.systems.oscillator_network import OscillatorNetwork


def simulate(config, mu, omega, seconds):
    builder = DiagramBuilder()
    net = builder.AddSystem(OscillatorNetwork(config))
    builder.Connect(builder.AddSystem(ConstantVectorSource(mu)).get_output_port(),
                    net.GetInputPort("mu"))
    builder.Connect(builder.AddSystem(ConstantVectorSource(omega)).get_output_port(),
                    net.GetInputPort("omega"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(seconds)
    context = net.GetMyContextFromRoot(simulator.get_context())
    return net, net.get_output_port().Eval(context)


def test_system_matches_numpy_steps():
    config = CpgConfig(gait="walk", seed=3)
    mu, omega = np.array([1.0, 1.5, 2.0, 0.5]), np.array([10.0, 12.0, 14.0, 16.0])
    net, out = simulate(config, mu, omega, 0.5)
    state = net.default_state.copy()
    w, phi = gaits.coupling_weights("walk"), gaits.phase_biases("walk")
    for _ in range(500):  # updates at t = 0, 1, ..., 499 ms
        state = cpg.oscillator_step(state, mu, omega, w, phi, alpha=150.0, dt=1e-3)
    np.testing.assert_allclose(out, state, atol=1e-12)


def test_initial_state_follows_gait_and_seed():
    a, b = OscillatorNetwork(CpgConfig(seed=1)), OscillatorNetwork(CpgConfig(seed=1))
    np.testing.assert_array_equal(a.default_state, b.default_state)
    assert not np.array_equal(a.default_state, OscillatorNetwork(CpgConfig(seed=2)).default_state)
    np.testing.assert_allclose(a.default_state[cpg.THETA], gaits.gait_phases("trot"))
    assert np.all((0 <= a.default_state[cpg.R]) & (a.default_state[cpg.R] <= 0.1))
    # Gap crossing (`none`) starts from the trot pattern, uncoupled.
    none = OscillatorNetwork(CpgConfig(gait="none"))
    np.testing.assert_allclose(none.default_state[cpg.THETA], gaits.gait_phases("trot"))
    assert np.all(none.weights == 0)


def test_coupled_network_locks_in_simulation():
    _, out = simulate(CpgConfig(gait="bound", seed=5), np.ones(4), np.full(4, 12.0), 3.0)
    rel = out[cpg.THETA] - out[cpg.THETA][0]
    assert np.abs(np.angle(np.exp(1j * (rel - gaits.gait_phases("bound"))))).max() < 0.05



def test_set_coupling_couples_an_uncoupled_network_and_takes_it_away():
    """The coupling assist's hook: `none` built, pronk-coupled from the next update on (phases
    near the trot lock into the pronk), and back to none (it then keeps its phases)."""
    net = OscillatorNetwork(CpgConfig(gait="none", seed=5))
    builder = DiagramBuilder()
    builder.AddSystem(net)
    for name, value in (("mu", np.ones(4)), ("omega", np.full(4, 12.0))):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        net.GetInputPort(name))
    simulator = Simulator(builder.Build())
    context = net.GetMyMutableContextFromRoot(simulator.get_mutable_context())

    def spread_at(t):  # largest phase distance from FR at time t
        simulator.AdvanceTo(t)
        theta = net.get_output_port().Eval(context)[cpg.THETA]
        return np.abs(np.angle(np.exp(1j * (theta - theta[0])))).max()

    assert spread_at(1.0) == pytest.approx(np.pi, abs=1e-9)  # uncoupled: still the trot
    net.set_coupling("pronk", 1.0)
    state = net.get_output_port().Eval(context).copy()
    state[cpg.THETA] += [0.0, 0.4, -0.5, 0.3]  # off the trot, which the pronk coupling balances
    net.set_state(context, state)
    assert np.all(net.weights == 1 - np.eye(4)) and np.all(net.biases == 0)
    assert spread_at(4.0) < 0.05 and net.config.gait == "none"
    net.set_coupling("none", 0.0)
    assert not any(net.oscillators.pairs) and net.oscillators.closed_form
    state = net.get_output_port().Eval(context).copy()
    state[cpg.THETA] = np.mod(gaits.gait_phases("bound"), 2 * np.pi)
    net.set_state(context, state)
    assert spread_at(5.0) == pytest.approx(np.pi, abs=1e-9)

def test_output_has_no_direct_feedthrough():
    net = OscillatorNetwork()
    assert not net.HasAnyDirectFeedthrough()


@pytest.mark.parametrize("field, value, key", [
    ("gait", "gallop", "cpg.gait"), ("alpha", -1.0, "cpg.alpha"),
    ("amplitude_law", "linear", "cpg.amplitude_law"), ("integrator", "rk4", "cpg.integrator"),
])
def test_bad_parameters_name_the_key(field, value, key):
    with pytest.raises(ConfigError, match=key):
        OscillatorNetwork(CpgConfig(**{field: value}))


def test_held_drive_network_reads_as_the_per_tick_one_at_every_millisecond():
    """drive_period=10 ms: one update per period, and cpg_state at every 1 ms instant reads as
    the per-tick network's state, with a drive changing every 10 ms.  (Each AdvanceTo stops
    before the updates at its end time, as the loggers and the plant see the state.)"""
    builder = DiagramBuilder()
    config = CpgConfig(gait="none", seed=4)
    tick = builder.AddSystem(OscillatorNetwork(config))
    held = builder.AddSystem(OscillatorNetwork(config, drive_period=0.01))
    assert held.GetOutputPort("cpg_trajectory").size() == held.trajectory_size == 1 + 16 * 11
    for name in ("mu", "omega"):
        port = builder.ExportInput(tick.GetInputPort(name), name)
        builder.ConnectInput(port, held.GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    rng = np.random.default_rng(0)
    tick_ctx, held_ctx = (s.GetMyContextFromRoot(context) for s in (tick, held))
    worst = 0.0
    for period in range(50):
        diagram.GetInputPort("mu").FixValue(context, rng.uniform(0.5, 4, 4))
        diagram.GetInputPort("omega").FixValue(context, rng.uniform(0, 70, 4))
        for k in range(1, 11):
            simulator.AdvanceTo((10 * period + k) * 1e-3)
            a = tick.get_output_port().Eval(tick_ctx)
            b = held.GetOutputPort("cpg_state").Eval(held_ctx)
            d = np.abs(a - b)
            d[cpg.THETA] = np.abs(np.angle(np.exp(1j * (a[cpg.THETA] - b[cpg.THETA]))))
            worst = max(worst, d.max())
    assert worst < 1e-12


def test_held_drive_set_state_holds_until_the_next_tick():
    net = OscillatorNetwork(CpgConfig(gait="none"), drive_period=0.01)
    context = net.CreateDefaultContext()
    state = np.arange(16.0) * 0.1
    context.SetTime(0.003)
    net.set_state(context, state)
    context.SetTime(0.008)
    np.testing.assert_array_equal(net.GetOutputPort("cpg_state").Eval(context), state)
    with pytest.raises(ValueError, match="drive_period"):
        OscillatorNetwork(drive_period=0.0105)


def test_phase_omega_network_takes_a_stance_omega_and_only_when_held():
    held = OscillatorNetwork(CpgConfig(gait="trot"), drive_period=0.01, phase_omega=True)
    assert held.GetInputPort("omega_stance").size() == 4
    assert not OscillatorNetwork(CpgConfig(gait="trot"), drive_period=0.01).HasInputPort(
        "omega_stance")
    with pytest.raises(ValueError, match="phase_omega needs a drive_period"):
        OscillatorNetwork(CpgConfig(gait="trot"), phase_omega=True)


def test_a_network_of_n_robots_runs_each_robot_as_its_own_network():
    """num_robots = 3 (the batched engine): robot k's cpg_state equals a one-robot network's fed
    robot k's drive, and set_state with `robot` resets that robot alone."""
    config = CpgConfig(gait="trot")
    many = OscillatorNetwork(config, drive_period=0.01, num_robots=3)
    ones = [OscillatorNetwork(config, drive_period=0.01) for _ in range(3)]
    rng = np.random.default_rng(0)
    mu, omega = rng.uniform(0.5, 4, (3, 4)), rng.uniform(5, 40, (3, 4))
    sims = []
    for system, m, w in [(many, mu.ravel(), omega.ravel())] + list(zip(ones, mu, omega)):
        sim = Simulator(system)
        ctx = sim.get_mutable_context()
        system.GetInputPort("mu").FixValue(ctx, m)
        system.GetInputPort("omega").FixValue(ctx, w)
        sims.append(sim)
    fresh = np.concatenate([np.full(4, 0.3), np.zeros(4), np.arange(4.0), np.zeros(4)])
    for step in range(1, 31):
        for sim in sims:
            sim.AdvanceTo(step * 0.01)
        if step == 15:
            many.set_state(sims[0].get_mutable_context(), fresh, robot=1)
            ones[1].set_state(sims[2].get_mutable_context(), fresh)
        batch = many.GetOutputPort("cpg_state").Eval(sims[0].get_context())
        for k, (system, sim) in enumerate(zip(ones, sims[1:])):
            one = system.GetOutputPort("cpg_state").Eval(sim.get_context())
            assert np.allclose(batch[16 * k:16 * k + 16], one, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="held drive"):
        OscillatorNetwork(config, num_robots=2)
