"""Run-up restarts: a training aid that starts episodes from states the policy itself reached on
the run-up or among the gaps (not in the paper; evaluation always starts from a standstill).
From a standstill the robot needs about 1 s of run-up before its front feet meet the first gap,
so most of a gap episode's samples are spent on flat ground (docs/journal/training-sessions.md,
session 6).  With restarts, each standard episode saves one snapshot -- the whole Diagram context
plus the env's own episode state -- when its base first passes a save line drawn in `save_x`,
and a later reset starts, with probability `probability`, from one of the last `capacity`
snapshots instead: on the same built terrain (the snapshot belongs to its Diagram), at the saved
time, mid-stride and at speed.  The snapshots are the policy's own recent states, so the
restarted episodes stay on its state distribution; they only skip the part of the course the
policy already ran.  A save line among the gaps puts the restarts where the policy fails (the
shipped policy crosses the first gap and falls at the second or third,
docs/journal/training-sessions.md, session 7); with `confirm_steps` a snapshot is kept only once
its episode has survived that many control steps past the line, so a restart does not begin in
a fall already under way.

The aid that runs this buffer in an env: dt_drake.envs.aids.RunUpRestartsAid.
"""

from __future__ import annotations

import collections
import dataclasses as dc
import math

import numpy as np

from dt_drake.core.config import ConfigError
from dt_drake.task.config import CONTROL_DT


@dc.dataclass
class Snapshot:
    """One saved moment of an episode: enough to continue it exactly."""

    terrain_key: object  # the env's Diagram cache key (terrain seed)
    # Which build of that Diagram: a rebuilt terrain of the same key (after a curriculum step,
    # or an eviction from the cache) has new geometry ids, and the context would not fit it.
    build: int
    context: object  # a Clone() of the Diagram context at `time`
    step: int  # control steps since the episode's start
    applied: np.ndarray  # the action in the Diagram's drive inputs
    prev_action: np.ndarray
    queue: list  # pending actions of the action latency
    v_des: float
    omega_max: float

    @property
    def time(self) -> float:
        return self.step * CONTROL_DT


class RunUpRestarts:
    """The snapshot buffer and the restart draws of one env (see the module doc)."""

    def __init__(self, probability: float, save_x: tuple[float, float], capacity: int = 32,
                 confirm_steps: int = 0):
        probability = float(probability)
        low, high = (float(v) for v in save_x)
        if not (math.isfinite(probability) and 0.0 <= probability <= 1.0):
            raise ConfigError(f"run_up_restarts.probability: must lie in [0, 1], got "
                              f"{probability}")
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ConfigError(f"run_up_restarts.save_x: needs finite [low, high] with low <= "
                              f"high, got [{low}, {high}]")
        if int(capacity) < 1:
            raise ConfigError(f"run_up_restarts.capacity: must be >= 1, got {capacity}")
        if int(confirm_steps) != confirm_steps or confirm_steps < 0:
            raise ConfigError(f"run_up_restarts.confirm_steps: must be a whole number >= 0, got "
                              f"{confirm_steps}")
        self.probability = probability
        self.save_x = (low, high)
        self.confirm_steps = int(confirm_steps)
        self._buffer: collections.deque[Snapshot] = collections.deque(maxlen=int(capacity))

    def save_line(self, rng) -> float:
        """Base x at which this episode saves its snapshot."""
        return float(rng.uniform(*self.save_x))

    def choose(self, rng, available) -> Snapshot | None:
        """The snapshot to restart from, or None for a standard episode.  `available(snapshot)`
        tells whether the Diagram the snapshot was taken in is still built.  Both draws are made
        every time, so the stream's later draws do not depend on the buffer's size."""
        u, k = float(rng.random()), int(rng.integers(0, 2**31 - 1))
        if u >= self.probability:
            return None
        candidates = [s for s in self._buffer if available(s)]
        return candidates[k % len(candidates)] if candidates else None

    def add(self, snapshot: Snapshot) -> None:
        self._buffer.append(snapshot)

    def clear(self) -> None:
        self._buffer.clear()
