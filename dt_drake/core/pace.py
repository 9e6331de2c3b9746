"""How far a real-time run falls behind its pace, step by step.

A Simulator with a target real-time rate sleeps while it is ahead of the wall clock and runs
flat out while it is behind.  While it catches up, its simulated time runs ahead of the
messages arriving in wall time, so a bridge that the host starved for a few milliseconds sees
its newest LowState age by about as much: a watchdog trip that no link fault explains.  The
record kept here lets a soak tell such a trip from the bridge's own failing."""

from __future__ import annotations

import time


class PaceRecord:
    """Lag behind the pace (simulated s the run is behind `rate` x the wall clock since
    `restart`), sampled at every `update`: the largest, and every episode beyond `threshold`
    as [simulated s at its start, its largest lag s] (an episode ends once the lag is back
    under half the threshold)."""

    def __init__(self, rate: float, threshold: float):
        if not rate > 0 or not threshold > 0:
            raise ValueError(f"PaceRecord: rate and threshold must be > 0, got {rate}, "
                             f"{threshold}")
        self.rate, self.threshold = rate, threshold
        self.max_lag = 0.0
        self.episodes: list[list[float]] = []
        self._start: tuple[float, float] | None = None
        self._open = False

    def restart(self, sim_time: float) -> None:
        """Count the pace from now, at simulated time `sim_time`."""
        self._start = (time.perf_counter(), sim_time)
        self._open = False

    def lag(self, sim_time: float) -> float:
        if self._start is None:
            return 0.0
        wall, t0 = self._start
        return (time.perf_counter() - wall) * self.rate - (sim_time - t0)

    def update(self, sim_time: float) -> float:
        """Sample the lag at `sim_time` (a Simulator monitor calls this after every step)."""
        lag = self.lag(sim_time)
        self.max_lag = max(self.max_lag, lag)
        if lag > self.threshold:
            if self._open:
                self.episodes[-1][1] = max(self.episodes[-1][1], lag)
            else:
                self.episodes.append([sim_time, lag])
                self._open = True
        elif lag < self.threshold / 2:
            self._open = False
        return lag
