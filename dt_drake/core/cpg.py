"""The CPG's math in plain numpy: rhythm generator (paper eqs. 1-2) and pattern formation
(eqs. 3-4).

Shared by the `OscillatorNetwork` and `PatternFormation` LeafSystems, the tests, and anything that
replays hardware logs.  All arrays are per leg, legs FR, FL, RR, RL.
"""

from __future__ import annotations

import math

import numpy as np

from dt_drake.core import a1

TWO_PI = 2.0 * np.pi
AMPLITUDE_LAWS = ("second_order", "hopf")
AMPLITUDE_TARGETS = ("mu", "sqrt_mu")
INTEGRATORS = ("trapezoidal", "euler")

# cpg_state layout (16): r, r_dot, theta, theta_dot, four values each.
R, R_DOT, THETA, THETA_DOT = (slice(0, 4), slice(4, 8), slice(8, 12), slice(12, 16))


class Oscillators:
    """One integration step of the four oscillators (eqs. 1-2), set up once per configuration.

    Amplitude laws: `second_order` (paper eq. 2) r_ddot = alpha (alpha / 4 (target - r) - r_dot),
    critically damped; `hopf` (course code) first order r_dot = alpha (target^2 - r^2) r (the
    course uses alpha = 50 with target sqrt(mu), i.e. r_dot = alpha (mu - r^2) r).  The target is
    mu (paper) or sqrt(mu) (official code).

    Integrators: `trapezoidal` is Heun's method (the official code's trapezoidal rule with a
    predictor), `euler` forward Euler.  The second-order amplitude ODE is linear, so either
    integrator's step is a constant 2 x 2 map, precomputed here.  theta_dot is stored as the rate
    of the last step so it is part of the state (the output then has no direct feedthrough from the
    drive); phases are wrapped to [0, 2 pi).

    The step runs every physics step, on four legs: plain floats beat numpy on arrays this small
    (measured in docs/performance.md), so it loops over legs in Python.
    """

    def __init__(self, weights, biases, *, alpha, dt, law="second_order", target_mode="mu",
                 integrator="trapezoidal"):
        self.dt, self.alpha, self.law = dt, alpha, law
        self.sqrt_target = target_mode == "sqrt_mu"
        self.heun = integrator == "trapezoidal"
        # Coupled pairs only (gait `none` has none): (j, w_ij, phi_ij) per leg i.
        self.pairs = [[(j, w, b) for j, (w, b) in enumerate(zip(wr, br)) if w != 0.0]
                      for wr, br in zip(np.asarray(weights).tolist(), np.asarray(biases).tolist())]
        A = np.array([[0.0, 1.0], [-alpha * alpha / 4.0, -alpha]])
        b = np.array([0.0, alpha * alpha / 4.0])
        if self.heun:
            M, N = np.eye(2) + dt * A + dt * dt / 2 * A @ A, (dt * np.eye(2) + dt * dt / 2 * A) @ b
        else:
            M, N = np.eye(2) + dt * A, dt * b
        self.M, self.N = M.tolist(), N.tolist()
        # Uncoupled second-order amplitudes have a closed form over a held drive (trajectory()).
        self.closed_form = law == "second_order" and not any(self.pairs)
        self._powers = {}  # n -> (M^k, sum_{j<k} M^j N) for k = 0..n

    @classmethod
    def of(cls, config, gait: str, strength: float, dt: float) -> "Oscillators":
        """The oscillators of a CpgConfig (alpha, amplitude law and target, integrator) with
        `gait`'s phase biases coupled at w_ij = `strength` (`none` or 0: uncoupled)."""
        from dt_drake.core import gaits

        return cls(gaits.coupling_weights(gait, strength), gaits.phase_biases(gait),
                   alpha=config.alpha, dt=dt, law=config.amplitude_law,
                   target_mode=config.amplitude_target, integrator=config.integrator)

    def phase_rates(self, theta, r, omega):
        sin = math.sin
        return [omega[i] + sum(w * r[j] * sin(theta[j] - theta[i] - b) for j, w, b in pairs)
                for i, pairs in enumerate(self.pairs)]

    def hopf_rates(self, r, target):
        a = self.alpha
        return [a * (g * g - x * x) * x for x, g in zip(r, target)]

    def step(self, state, mu, omega) -> np.ndarray:
        """The new 16-vector cpg_state after one step of length dt with inputs mu, omega."""
        dt = self.dt
        s = state.tolist()
        r, r_dot, theta = s[0:4], s[4:8], s[8:12]
        omega = omega.tolist()
        target = [math.sqrt(max(m, 0.0)) for m in mu.tolist()] if self.sqrt_target else mu.tolist()
        if self.law == "second_order":
            (m00, m01), (m10, m11) = self.M
            n0, n1 = self.N
            new_r = [m00 * x + m01 * v + n0 * g for x, v, g in zip(r, r_dot, target)]
            new_r_dot = [m10 * x + m11 * v + n1 * g for x, v, g in zip(r, r_dot, target)]
            r_pred = [x + dt * v for x, v in zip(r, r_dot)]
        else:
            rate = self.hopf_rates(r, target)
            r_pred = [x + dt * v for x, v in zip(r, rate)]
            if self.heun:
                rate = [0.5 * (u + v) for u, v in zip(rate, self.hopf_rates(r_pred, target))]
            new_r = [x + dt * v for x, v in zip(r, rate)]
            new_r_dot = rate
        d_theta = self.phase_rates(theta, r, omega)
        if self.heun:
            predicted = [t + dt * d for t, d in zip(theta, d_theta)]
            d_theta = [0.5 * (u + v)
                       for u, v in zip(d_theta, self.phase_rates(predicted, r_pred, omega))]
        two_pi = TWO_PI
        new_theta = [(t + dt * d) % two_pi for t, d in zip(theta, d_theta)]
        return np.array(new_r + new_r_dot + new_theta + d_theta)


    def trajectory(self, state, mu, omega, n: int, omega_stance=None) -> np.ndarray:
        """The states after 0, 1, ..., n steps with mu and omega held: (n + 1, 16), row 0 = state.

        With `omega_stance`, omega is phase-dependent as the open-loop drive's: each step uses
        omega[i] for a leg in swing (sin theta_i > 0 at the step's start) and omega_stance[i]
        otherwise, exactly what a drive reading the state before every per-tick update feeds.
        Uncoupled second-order oscillators with one omega (gap crossing) use the closed form:
        amplitudes from the precomputed powers of the step's 2 x 2 map, phases advanced by
        omega dt per step (they match `step`'s to rounding).  Other cases repeat `step`."""
        state = np.asarray(state, dtype=float)
        mu, omega = np.asarray(mu, dtype=float), np.asarray(omega, dtype=float)
        out = np.empty((n + 1, 16))
        out[0] = state
        if omega_stance is not None:
            by_phase = list(zip(omega.tolist(), np.asarray(omega_stance, dtype=float).tolist()))
            sin = math.sin
            for k in range(n):
                w = np.array([swing if sin(t) > 0.0 else stance
                              for t, (swing, stance) in zip(out[k, THETA].tolist(), by_phase)])
                out[k + 1] = self.step(out[k], mu, w)
            return out
        if not self.closed_form:
            for k in range(n):
                out[k + 1] = self.step(out[k], mu, omega)
            return out
        powers, sums = self._power_tables(n)
        target = np.sqrt(np.maximum(mu, 0.0)) if self.sqrt_target else mu
        r0, v0 = state[R], state[R_DOT]
        out[1:, R] = powers[1:, 0, 0, None] * r0 + powers[1:, 0, 1, None] * v0 \
            + sums[1:, 0, None] * target
        out[1:, R_DOT] = powers[1:, 1, 0, None] * r0 + powers[1:, 1, 1, None] * v0 \
            + sums[1:, 1, None] * target
        out[1:, THETA] = np.remainder(state[THETA] + self._steps(n) * (self.dt * omega), TWO_PI)
        out[1:, THETA_DOT] = omega
        return out

    def trajectories(self, states, mu, omega, n: int) -> np.ndarray:
        """`trajectory` for N robots at once: states (N, 16), mu and omega (N, 4) held ->
        (N, n + 1, 16).  The batched engine's oscillators (one numpy pass for every robot of a
        plant); each robot's rows equal `trajectory`'s for that robot to rounding (the same
        operations, in arrays).  Not with a phase-dependent omega (the open-loop drive)."""
        states = np.asarray(states, dtype=float)
        mu, omega = np.asarray(mu, dtype=float), np.asarray(omega, dtype=float)
        out = np.empty((states.shape[0], n + 1, 16))
        out[:, 0] = states
        target = np.sqrt(np.maximum(mu, 0.0)) if self.sqrt_target else mu
        if self.closed_form:
            powers, sums = self._power_tables(n)
            r0, v0 = states[:, None, R], states[:, None, R_DOT]
            out[:, 1:, R] = powers[None, 1:, 0, 0, None] * r0 + powers[None, 1:, 0, 1, None] * v0 \
                + sums[None, 1:, 0, None] * target[:, None]
            out[:, 1:, R_DOT] = powers[None, 1:, 1, 0, None] * r0 \
                + powers[None, 1:, 1, 1, None] * v0 + sums[None, 1:, 1, None] * target[:, None]
            out[:, 1:, THETA] = np.remainder(
                states[:, None, THETA] + self._steps(n)[None] * (self.dt * omega[:, None]), TWO_PI)
            out[:, 1:, THETA_DOT] = omega[:, None]
            return out
        for k in range(n):
            out[:, k + 1] = self._step_batch(out[:, k], target, omega)
        return out

    def _coupling_arrays(self):
        """(W, B): w_ij and phi_ij as (4, 4) arrays over the coupled pairs (zeros elsewhere)."""
        W, B = np.zeros((4, 4)), np.zeros((4, 4))
        for i, pairs in enumerate(self.pairs):
            for j, w, b in pairs:
                W[i, j], B[i, j] = w, b
        return W, B

    def _phase_rates_batch(self, theta, r, omega, W, B):
        # sum_j w_ij r_j sin(theta_j - theta_i - phi_ij), for (N, 4) theta and r.
        coupling = W * r[:, None, :] * np.sin(theta[:, None, :] - theta[:, :, None] - B)
        return omega + coupling.sum(axis=2)

    def _step_batch(self, state, target, omega) -> np.ndarray:
        """`step` on (N, 16) states with (N, 4) amplitude targets (not mu) and omegas."""
        dt = self.dt
        r, r_dot, theta = state[:, R], state[:, R_DOT], state[:, THETA]
        if self.law == "second_order":
            (m00, m01), (m10, m11) = self.M
            n0, n1 = self.N
            new_r = m00 * r + m01 * r_dot + n0 * target
            new_r_dot = m10 * r + m11 * r_dot + n1 * target
            r_pred = r + dt * r_dot
        else:
            a = self.alpha
            rate = a * (target * target - r * r) * r
            r_pred = r + dt * rate
            if self.heun:
                rate = 0.5 * (rate + a * (target * target - r_pred * r_pred) * r_pred)
            new_r, new_r_dot = r + dt * rate, rate
        W, B = self._coupling_arrays()
        d_theta = self._phase_rates_batch(theta, r, omega, W, B)
        if self.heun:
            d_theta = 0.5 * (d_theta + self._phase_rates_batch(theta + dt * d_theta, r_pred,
                                                               omega, W, B))
        new_theta = np.remainder(theta + dt * d_theta, TWO_PI)
        return np.concatenate([new_r, new_r_dot, new_theta, d_theta], axis=1)

    @staticmethod
    def _steps(n: int) -> np.ndarray:
        return np.arange(1.0, n + 1.0)[:, None]

    def _power_tables(self, n: int):
        if n not in self._powers:
            M, N = np.array(self.M), np.array(self.N)
            powers, sums = [np.eye(2)], [np.zeros(2)]
            for _ in range(n):
                sums.append(sums[-1] + powers[-1] @ N)
                powers.append(M @ powers[-1])
            self._powers[n] = (np.array(powers), np.array(sums))
        return self._powers[n]


def sample_index(t: float, t_start: float, dt: float, n: int) -> int:
    """Which of the states s_0..s_n of a trajectory started at `t_start` holds at time `t`.

    Drake's discrete-state semantics: the state s_(k+1) computed by the update at t_k holds over
    (t_k, t_(k+1)], and at t_k itself (before the update) s_k; so a PD stepping at 2.5 ms sees
    at 2.5 ms the oscillators' state after their update at 2 ms, s_3."""
    k = math.ceil((t - t_start) / dt - 1e-6)
    return min(max(k, 0), n)


def oscillator_step(state, mu, omega, weights, biases, *, alpha, dt, law="second_order",
                    target_mode="mu", integrator="trapezoidal"):
    """One step of `Oscillators` (convenience for scripts and logs; systems keep an instance)."""
    return Oscillators(weights, biases, alpha=alpha, dt=dt, law=law, target_mode=target_mode,
                       integrator=integrator).step(np.asarray(state, float), np.asarray(mu, float),
                                                   np.asarray(omega, float))


def initial_state(phases, amplitude_max=0.1, rng=None):
    """theta = the gait's phases, r ~ U(0, amplitude_max) (official code), rates zero."""
    rng = np.random.default_rng(0) if rng is None else rng
    state = np.zeros(16)
    state[R] = rng.uniform(0.0, amplitude_max, 4)
    state[THETA] = np.mod(phases, TWO_PI)
    return state


def foot_targets(cpg_state, x_offset, *, step_length, height, clearance, penetration):
    """Eqs. 3-4: desired foot positions (4, 3) in each leg's hip frame.

    x = x_off - L_step r cos(theta), with L_step(r) = step_length * r;
    z = -h + L_clrnc sin(theta) in swing (sin > 0), -h + L_pntr sin(theta) in stance;
    y = side * l1 (the foot stays under the thigh).  Plain floats: this runs at every physics
    step (per tick) or for each physics step of a drive period (held drive).
    """
    s = cpg_state.tolist()
    sin, cos = math.sin, math.cos
    rows = []
    for r, theta, x_off, y in zip(s[0:4], s[8:12], x_offset.tolist(), _FOOT_Y):
        st = sin(theta)
        rows.append((x_off - step_length * r * cos(theta), y,
                     -height + (clearance if st > 0.0 else penetration) * st))
    return np.array(rows)


_FOOT_Y = (a1.LEG_SIDE * a1.L_HIP).tolist()
_FOOT_Y_ARRAY = np.asarray(_FOOT_Y)


def foot_targets_batch(cpg_states, x_offset, *, step_length, height, clearance, penetration):
    """`foot_targets` for any number of states at once: cpg_states (..., 16) and x_offset
    (..., 4) -> (..., 4, 3) (the batched engine's pattern formation, one numpy pass)."""
    cpg_states = np.asarray(cpg_states, dtype=float)
    r, theta = cpg_states[..., R], cpg_states[..., THETA]
    st = np.sin(theta)
    x = np.asarray(x_offset, dtype=float) - step_length * r * np.cos(theta)
    z = -height + np.where(st > 0.0, clearance, penetration) * st
    return np.stack([x, np.broadcast_to(_FOOT_Y_ARRAY, x.shape), z], axis=-1)

