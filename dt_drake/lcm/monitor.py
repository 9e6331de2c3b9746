"""Per-payload accounting of one LCM channel, independent of Drake's subscriber systems.

``LcmSubscriberSystem`` keeps only the newest raw payload between two updates, so a guarded
``decode`` (and its rejection counter) sees at most one payload per update: a bad payload followed
by a good one before the next update is never decoded nor counted.  ``ChannelMonitor`` subscribes
to the channel directly (``DrakeLcm.Subscribe``) and strictly decodes *every* payload, counting
received / rejected (per reason) messages and ``tick`` progress, so a bridge can report drops.
Its counts are its own; it does not touch :func:`dt_drake.lcm.unitree.rejections`.
"""

from __future__ import annotations

import threading
from collections import Counter

from .unitree import LowState, PayloadError

__all__ = ["ChannelMonitor"]


class ChannelMonitor:
    """Count every payload on ``channel`` of ``lcm`` (any ``DrakeLcmInterface``).

    The handler never raises.  Messages arrive while something pumps ``lcm``
    (``HandleSubscriptions`` or an ``LcmInterfaceSystem`` in a running diagram).  ``lcm_type``
    needs a strict ``decode`` raising :class:`PayloadError`; if its messages have an integer
    ``tick`` attribute (LowState), tick steps are tracked too (uint32 wrap-around handled).
    """

    def __init__(self, lcm, channel: str, lcm_type=LowState):
        self.channel = channel
        self._type = lcm_type
        self._lock = threading.Lock()
        self._received = 0
        self._rejected: Counter = Counter()
        self._last_error = None
        self._latest = None
        self._last_tick = None
        self._max_tick_step = 0
        self._tick_repeats = 0
        lcm.Subscribe(channel, self._handle)

    def _handle(self, data) -> None:
        try:
            msg = self._type.decode(data)
            error = None
        except PayloadError as exc:
            msg, error, reason = None, str(exc), exc.reason
        except Exception as exc:  # noqa: BLE001 - a handler called from C must never raise
            msg, error, reason = None, f"{type(exc).__name__}: {exc}", "error"
        with self._lock:
            self._received += 1
            if msg is None:
                self._rejected[reason] += 1
                self._last_error = error
                return
            self._latest = msg
            tick = getattr(msg, "tick", None)
            if isinstance(tick, int):
                if self._last_tick is not None:
                    step = (tick - self._last_tick) & 0xFFFFFFFF
                    if step == 0:
                        self._tick_repeats += 1
                    self._max_tick_step = max(self._max_tick_step, step)
                self._last_tick = tick

    @property
    def received(self) -> int:
        with self._lock:
            return self._received

    @property
    def rejected(self) -> int:
        with self._lock:
            return sum(self._rejected.values())

    @property
    def latest(self):
        """The newest valid message (or None)."""
        with self._lock:
            return self._latest

    def snapshot(self) -> dict:
        """Counts so far: received, rejected (total and per reason), last_error, last_tick,
        max_tick_step (largest tick increment between consecutive valid messages, us) and
        tick_repeats (consecutive valid messages with the same tick)."""
        with self._lock:
            return {
                "received": self._received,
                "rejected": sum(self._rejected.values()),
                "rejected_by_reason": dict(self._rejected),
                "last_error": self._last_error,
                "last_tick": self._last_tick,
                "max_tick_step": self._max_tick_step,
                "tick_repeats": self._tick_repeats,
            }
