"""Action scaling (paper Methods "Action Space"): policy output in [-1, 1] -> mu, omega, x_off.

scale(u, lo, hi) = lo + (u + 1)(hi - lo) / 2 after clipping u to [-1, 1], so -1, 0, 1 map to lo,
the middle and hi.  u = action.scale * a of the policy's raw output a (1 by default: u = a; the
official Isaac code's 0.25 makes a in [-4, 4] span the ranges).  Layout: [mu (4), omega (4),
x_off (4)] (gap crossing) or [mu (4), omega (4)] (flat terrain, x_off = 0); legs FR, FL, RR, RL.
"""

from __future__ import annotations

import numpy as np


def scale(u, lo, hi):
    """lo + (u + 1)(hi - lo) / 2 of u clipped to [-1, 1] (elementwise)."""
    u = np.clip(np.asarray(u, dtype=float), -1.0, 1.0)
    return lo + (u + 1.0) * (hi - lo) / 2.0


class ActionMap:
    """Maps normalised actions to the Diagram's mu, omega, x_offset inputs for one ActionConfig."""

    def __init__(self, config):
        self.config = config
        self.size = config.size
        self.scale = float(config.scale)
        # The raw action's box, [-bound, bound]: the action space, and sanitize()'s clip.
        self.bound = 1.0 / self.scale
        self.mu_range = tuple(float(v) for v in config.mu_range)
        self.omega_min = float(config.omega_range[0])
        self.omega_max = float(config.omega_range[1])
        self.x_offset_range = tuple(float(v) for v in config.x_offset_range)
        self._zeros = np.zeros(4)
        self._set_bounds()

    def _set_bounds(self) -> None:
        lo = [self.mu_range[0]] * 4 + [self.omega_min] * 4
        hi = [self.mu_range[1]] * 4 + [self.omega_max] * 4
        if self.size == 12:
            lo += [self.x_offset_range[0]] * 4
            hi += [self.x_offset_range[1]] * 4
        self.low, self.high = np.array(lo), np.array(hi)
        self._half = (self.high - self.low) / 2.0

    def set_omega_max(self, omega_max: float) -> None:
        """The episode's omega upper bound (flat terrain: f(v_des))."""
        self.omega_max = float(omega_max)
        self._set_bounds()

    def sanitize(self, action) -> tuple[np.ndarray, bool]:
        """(float action clipped to [-bound, bound], whether non-finite entries were replaced
        by 0)."""
        a = np.asarray(action, dtype=float)
        if a.shape != (self.size,):
            a = a.reshape(-1)
            if a.shape != (self.size,):
                raise ValueError(f"action: expected {self.size} values, got shape "
                                 f"{np.shape(action)}")
        finite = np.isfinite(a)
        nonfinite = not finite.all()
        if nonfinite:
            if self.config.nonfinite == "raise":
                raise ValueError("action: non-finite entries at "
                                 f"{np.flatnonzero(~finite).tolist()}")
            a = np.where(finite, a, 0.0)
        return np.clip(a, -self.bound, self.bound), nonfinite

    def normalised(self, a) -> np.ndarray:
        """u = clip(scale * a, -1, 1) of raw actions (any leading axes): what the ranges scale."""
        return np.clip(self.scale * np.asarray(a, dtype=float), -1.0, 1.0)

    def drive(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(mu, omega, x_offset), each (4,), from a sanitised action (= scale() of each block)."""
        u = self.low + (self.normalised(a) + 1.0) * self._half
        x_off = u[8:12] if self.size == 12 else self._zeros.copy()
        return u[0:4], u[4:8], x_off
