"""The RG and PF math (paper eqs. 1-4), without Drake."""

import numpy as np
import pytest

from dt_drake.core import cpg, gaits

DT = 1e-3


def run(state, mu, omega, gait, seconds, alpha=150.0, **kw):
    w, phi = gaits.coupling_weights(gait), gaits.phase_biases(gait)
    theta_total = state[cpg.THETA].copy()
    for _ in range(int(round(seconds / DT))):
        new = cpg.oscillator_step(state, mu, omega, w, phi, alpha=alpha, dt=DT, **kw)
        theta_total += new[cpg.THETA_DOT] * DT
        state = new
    return state, theta_total


# Paper eq. 2 with the official alpha; the course's Hopf law with its alpha = 50 and r -> sqrt(mu).
@pytest.mark.parametrize("law, alpha, target", [("second_order", 150.0, "mu"),
                                                ("hopf", 50.0, "sqrt_mu")])
@pytest.mark.parametrize("integrator", cpg.INTEGRATORS)
def test_amplitudes_converge_to_their_targets(law, alpha, target, integrator):
    mu = np.array([0.5, 1.0, 2.0, 4.0])
    state = cpg.initial_state(gaits.gait_phases("trot"), 0.1, np.random.default_rng(1))
    state, _ = run(state, mu, np.full(4, 10.0), "none", 1.0, alpha=alpha, law=law,
                   target_mode=target, integrator=integrator)
    expected = mu if target == "mu" else np.sqrt(mu)
    np.testing.assert_allclose(state[cpg.R], expected, atol=1e-4)
    np.testing.assert_allclose(state[cpg.R_DOT], 0.0, atol=1e-3)


def test_sqrt_mu_target():
    mu = np.array([0.5, 1.0, 2.0, 4.0])
    state = cpg.initial_state(np.zeros(4), 0.1)
    state, _ = run(state, mu, np.zeros(4), "none", 1.0, target_mode="sqrt_mu")
    np.testing.assert_allclose(state[cpg.R], np.sqrt(mu), atol=1e-4)


def test_second_order_amplitude_is_critically_damped():
    # r_ddot = alpha (alpha/4 (mu - r) - r_dot): no overshoot from r = 0.
    state = np.zeros(16)
    w, phi = gaits.coupling_weights("none"), gaits.phase_biases("none")
    peak = 0.0
    for _ in range(500):
        state = cpg.oscillator_step(state, np.full(4, 2.0), np.zeros(4), w, phi, alpha=150.0, dt=DT)
        peak = max(peak, state[cpg.R].max())
    assert 1.999 < peak <= 2.0 + 1e-9


@pytest.mark.parametrize("gait", gaits.COUPLED_GAITS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_coupled_gaits_lock_to_their_pattern(gait, seed):
    rng = np.random.default_rng(seed)
    state = cpg.initial_state(rng.uniform(0, 2 * np.pi, 4), 0.1, rng)
    state, _ = run(state, np.ones(4), np.full(4, 2 * np.pi * 2.0), gait, 3.0)
    theta = state[cpg.THETA]
    measured = theta - theta[0]
    error = np.angle(np.exp(1j * (measured - gaits.gait_phases(gait))))
    assert np.abs(error).max() < 0.05, (gait, error)


def test_uncoupled_phases_advance_at_their_own_omega():
    omega = np.array([5.0, 10.0, 20.0, 40.0])
    state = cpg.initial_state(gaits.gait_phases("trot"), 0.1)
    start = state[cpg.THETA].copy()
    state, total = run(state, np.ones(4), omega, "none", 2.0)
    np.testing.assert_allclose(total - start, omega * 2.0, rtol=1e-12)
    np.testing.assert_allclose(state[cpg.THETA], np.mod(start + omega * 2.0, 2 * np.pi), atol=1e-9)
    np.testing.assert_allclose(state[cpg.THETA_DOT], omega)


def test_phases_stay_wrapped():
    state = cpg.initial_state(np.full(4, 6.2), 0.1)
    w, phi = gaits.coupling_weights("none"), gaits.phase_biases("none")
    state = cpg.oscillator_step(state, np.ones(4), np.full(4, 100.0), w, phi, alpha=150.0, dt=DT)
    assert np.all((state[cpg.THETA] >= 0) & (state[cpg.THETA] < 2 * np.pi))


@pytest.mark.parametrize("theta, x_factor, z_expected", [
    (0.0, -1.0, -0.30),                           # lift-off: foot at the back
    (np.pi / 2, 0.0, -0.30 + 0.07),               # mid swing: max clearance
    (np.pi, 1.0, -0.30),                          # touchdown: foot at the front
    (3 * np.pi / 2, 0.0, -0.30 - 0.01),           # mid stance: max penetration
    (np.pi / 6, -np.cos(np.pi / 6), -0.30 + 0.07 * 0.5),
    (7 * np.pi / 6, -np.cos(7 * np.pi / 6), -0.30 - 0.01 * 0.5),
])
def test_foot_targets_follow_eqs_3_4(theta, x_factor, z_expected):
    state = np.zeros(16)
    state[cpg.R] = [1.0, 2.0, 0.5, 1.5]
    state[cpg.THETA] = theta
    x_off = np.array([0.01, -0.02, 0.0, 0.03])
    feet = cpg.foot_targets(state, x_off, step_length=0.05, height=0.30, clearance=0.07,
                            penetration=0.01)
    np.testing.assert_allclose(feet[:, 0], x_off + x_factor * 0.05 * state[cpg.R], atol=1e-12)
    np.testing.assert_allclose(feet[:, 1], [-0.0838, 0.0838, -0.0838, 0.0838])
    np.testing.assert_allclose(feet[:, 2], z_expected, atol=1e-12)


def reference_step(state, mu, omega, w, phi, alpha, dt, law, target_mode, integrator):
    """Eqs. 1-2 written out directly with numpy (independent of the optimised stepper)."""
    target = mu if target_mode == "mu" else np.sqrt(mu)

    def f(r, rd, th):
        dth = omega + (w * np.sin(th[None, :] - th[:, None] - phi)) @ r
        if law == "second_order":
            return rd, alpha * (alpha / 4 * (target - r) - rd), dth
        return alpha * (target ** 2 - r ** 2) * r, np.zeros(4), dth

    r, rd, th = state[0:4], state[4:8], state[8:12]
    k1 = f(r, rd, th)
    if integrator == "euler":
        k = k1
    else:
        k2 = f(r + dt * k1[0], rd + dt * k1[1], th + dt * k1[2])
        k = [0.5 * (a + b) for a, b in zip(k1, k2)]
    new_rd = k[0] if law == "hopf" else rd + dt * k[1]
    return np.concatenate([r + dt * k[0], new_rd, np.mod(th + dt * k[2], 2 * np.pi), k[2]])


@pytest.mark.parametrize("law, target", [("second_order", "mu"), ("second_order", "sqrt_mu"),
                                         ("hopf", "sqrt_mu")])
@pytest.mark.parametrize("integrator", cpg.INTEGRATORS)
@pytest.mark.parametrize("gait", ["walk", "none"])
def test_stepper_matches_the_equations(law, target, integrator, gait):
    rng = np.random.default_rng(7)
    w, phi = gaits.coupling_weights(gait, 1.3), gaits.phase_biases(gait)
    osc = cpg.Oscillators(w, phi, alpha=60.0, dt=DT, law=law, target_mode=target,
                          integrator=integrator)
    state = np.concatenate([rng.uniform(0, 2, 4), rng.uniform(-1, 1, 4),
                            rng.uniform(0, 2 * np.pi, 4), np.zeros(4)])
    for _ in range(50):
        mu, omega = rng.uniform(0.5, 4, 4), rng.uniform(0, 40, 4)
        expected = reference_step(state, mu, omega, w, phi, 60.0, DT, law, target, integrator)
        state = osc.step(state, mu, omega)
        np.testing.assert_allclose(state, expected, rtol=1e-11, atol=1e-11)


def _angle_error(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


@pytest.mark.parametrize("law, target", [("second_order", "mu"), ("second_order", "sqrt_mu"),
                                         ("hopf", "sqrt_mu")])
@pytest.mark.parametrize("integrator", cpg.INTEGRATORS)
@pytest.mark.parametrize("gait", ["none", "trot"])
def test_trajectory_is_the_repeated_step(law, target, integrator, gait):
    """A held drive's period (closed form when uncoupled) equals n steps, to 1e-12."""
    rng = np.random.default_rng(11)
    w, phi = gaits.coupling_weights(gait), gaits.phase_biases(gait)
    osc = cpg.Oscillators(w, phi, alpha=150.0, dt=DT, law=law, target_mode=target,
                          integrator=integrator)
    assert osc.closed_form == (law == "second_order" and gait == "none")
    state = np.concatenate([rng.uniform(0, 2, 4), rng.uniform(-50, 50, 4),
                            rng.uniform(0, 2 * np.pi, 4), rng.uniform(0, 30, 4)])
    for _ in range(20):
        mu, omega = rng.uniform(0.5, 4, 4), rng.uniform(0, 70, 4)
        traj = osc.trajectory(state, mu, omega, 10)
        assert traj.shape == (11, 16)
        np.testing.assert_array_equal(traj[0], state)
        stepped = state
        for k in range(1, 11):
            stepped = osc.step(stepped, mu, omega)
            free = np.r_[0:8, 12:16]
            np.testing.assert_allclose(traj[k, free], stepped[free], rtol=0, atol=1e-12)
            assert _angle_error(traj[k, cpg.THETA], stepped[cpg.THETA]).max() < 1e-12
            assert np.all((0 <= traj[k, cpg.THETA]) & (traj[k, cpg.THETA] < 2 * np.pi))
        state = traj[-1]


@pytest.mark.parametrize("gait", ["trot", "none"])
def test_trajectory_with_phase_dependent_omega_is_the_per_tick_drive(gait):
    """omega_stance: each step's omega is the swing or stance value by the phase at its start,
    as the open-loop drive computes it from the state before each per-tick update: bit-equal."""
    import math

    rng = np.random.default_rng(5)
    osc = cpg.Oscillators(gaits.coupling_weights(gait), gaits.phase_biases(gait), alpha=150.0,
                          dt=DT)
    state = np.concatenate([rng.uniform(0, 2, 4), rng.uniform(-5, 5, 4),
                            rng.uniform(0, 2 * np.pi, 4), rng.uniform(0, 30, 4)])
    mu, swing, stance = rng.uniform(0.5, 4, 4), rng.uniform(30, 70, 4), rng.uniform(5, 25, 4)
    traj = osc.trajectory(state, mu, swing, 40, omega_stance=stance)
    stepped, phases_seen = state, set()
    for k in range(1, 41):
        theta = stepped[cpg.THETA]
        omega = np.where([math.sin(t) > 0.0 for t in theta], swing, stance)
        phases_seen.update(bool(math.sin(t) > 0.0) for t in theta)
        stepped = osc.step(stepped, mu, omega)
        np.testing.assert_array_equal(traj[k], stepped)
    assert phases_seen == {True, False}  # both omegas were used


@pytest.mark.parametrize("t, t_start, expected", [
    (0.0, 0.0, 0), (0.0005, 0.0, 1), (0.001, 0.0, 1), (0.0025, 0.0, 3), (0.005, 0.0, 5),
    (0.01, 0.0, 10), (0.02, 0.01, 10), (0.5, 0.49, 10), (0.4925, 0.49, 3), (1.0, 0.0, 10),
])
def test_sample_index_follows_drakes_discrete_semantics(t, t_start, expected):
    # The state s_(k+1) made by the update at t_k holds over (t_k, t_(k+1)]; n caps it.
    assert cpg.sample_index(t, t_start, 1e-3, 10) == expected


@pytest.mark.parametrize("gait", ["none", "trot", "pronk"])
@pytest.mark.parametrize("law,target", [("second_order", "mu"), ("hopf", "sqrt_mu")])
def test_trajectories_of_n_robots_equal_each_robots_trajectory(gait, law, target):
    """The batched engine's one numpy pass over N robots gives each robot's own trajectory."""
    from dt_drake.core import gaits

    osc = cpg.Oscillators(gaits.coupling_weights(gait, 1.0), gaits.phase_biases(gait),
                          alpha=150.0, dt=1e-3, law=law, target_mode=target)
    rng = np.random.default_rng(3)
    states = np.concatenate([rng.uniform(0, 2, (5, 8)), rng.uniform(0, 6.3, (5, 4)),
                             rng.uniform(0, 30, (5, 4))], axis=1)
    mu, omega = rng.uniform(0.5, 4, (5, 4)), rng.uniform(-5, 40, (5, 4))
    batch = osc.trajectories(states, mu, omega, 10)
    for k in range(5):
        assert np.allclose(batch[k], osc.trajectory(states[k], mu[k], omega[k], 10),
                           rtol=0, atol=1e-12)


def test_foot_targets_of_a_batch_equal_each_states_targets():
    rng = np.random.default_rng(4)
    states, x_off = rng.uniform(-3, 7, (3, 2, 16)), rng.uniform(-0.07, 0.07, (3, 2, 4))
    kw = dict(step_length=0.025, height=0.3, clearance=0.07, penetration=0.01)
    batch = cpg.foot_targets_batch(states, x_off, **kw)
    for i in range(3):
        for j in range(2):
            assert np.allclose(batch[i, j], cpg.foot_targets(states[i, j], x_off[i, j], **kw),
                               rtol=0, atol=1e-15)
