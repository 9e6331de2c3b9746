"""Faults on one direction of a datagram link, seeded: what `dt-drake soak` puts between the
simulated A1 and the bridge (dt_drake.apps.soak moves the datagrams; this module decides their fate).

`Direction.decide(payload)` returns the deliveries of one datagram, `[(delay_s, bytes), ...]`
(none: dropped), by the direction's current `FaultRates`, and counts what it did per fault and
how many delivered payloads the receiver must refuse (`bad`): a truncated or bit-flipped one
(the payloads carry the CRC-32 seal of dt_drake.lcm.checks, so every single flipped bit shows)
or, on the LowState, one with a NaN, inf or impossible field.  Plain Python and numpy.
"""

from __future__ import annotations

import math
import struct
from collections import Counter

import numpy as np

from dt_drake.core import a1
from dt_drake.lcm.checks import seal
from dt_drake.core.soak_config import FaultRates

_F32 = struct.Struct("<f")
# LowState float fields by byte offset: IMU (quaternion 10, gyroscope 26, accelerometer 38,
# rpy 50), motor i's q at 63 + 38 i + 1, dq 4 bytes further.
_IMU, _MOTOR0, _MOTOR = 10, 63, 38
# An in-order datagram is due at least this long after the one before it (s of link time): far
# above the rounding of times to wall-clock seconds, far below any period of the link.
_AFTER = 1e-9


def truncate(payload: bytes, rng: np.random.Generator) -> bytes:
    """The payload cut short at a random length (0 .. len - 1)."""
    return payload[:int(rng.integers(0, len(payload)))]


def flip_bit(payload: bytes, rng: np.random.Generator) -> bytes:
    """The payload with one random bit flipped."""
    out = bytearray(payload)
    k = int(rng.integers(0, 8 * len(out)))
    out[k // 8] ^= 1 << (k % 8)
    return bytes(out)


def bad_field(state: bytes, rng: np.random.Generator) -> tuple[bytes, str]:
    """A LowState with one field made NaN, inf or impossible (a joint past its limit by 1 rad, a
    joint speed of 1000 rad/s, a gyroscope at 100 rad/s, a quaternion of norm 2), sealed again
    as the robot would send it; and what was done."""
    out = bytearray(state)
    kind = ("nan", "inf", "range")[int(rng.integers(0, 3))]
    joint = int(rng.integers(0, 12))
    if kind == "range":
        field = ("q", "dq", "gyroscope", "quaternion")[int(rng.integers(0, 4))]
        offset, value = {
            "q": (_MOTOR0 + _MOTOR * joint + 1, float(a1.Q_MAX[joint]) + 1.0),
            "dq": (_MOTOR0 + _MOTOR * joint + 5, 1000.0),
            "gyroscope": (_IMU + 16, 100.0),
            "quaternion": (_IMU, 2.0)}[field]
    else:
        field = ("q", "dq", "gyroscope", "accelerometer")[int(rng.integers(0, 4))]
        offset = {"q": _MOTOR0 + _MOTOR * joint + 1, "dq": _MOTOR0 + _MOTOR * joint + 5,
                  "gyroscope": _IMU + 16, "accelerometer": _IMU + 28}[field]
        value = math.nan if kind == "nan" else math.inf
    _F32.pack_into(out, offset, value)
    return seal(bytes(out)), f"{kind} {field}"


class Direction:
    """The faults of one direction: `rates` (a FaultRates, replaceable at any time), seeded."""

    def __init__(self, seed: int, stream: int, reorder_lag: float, states: bool):
        self.rng = np.random.default_rng([seed, stream])
        self.rates = FaultRates()
        self.reorder_lag = reorder_lag  # s a reordered datagram is held back
        self.states = states  # LowState direction: bad_field applies
        self.counts: Counter = Counter()  # per fault, and "datagrams", "delivered", "bad"
        self._due = -math.inf  # when the newest in-order delivery is due (link time, s)

    def decide(self, payload: bytes, now: float | None = None) -> list[tuple[float, bytes]]:
        """The deliveries of `payload`, got at link time `now` (s).  With `now`, the delays keep
        the direction in order: a datagram is never due before the one before it (jitter as
        queueing on one path), unless it is reordered.  Without, each delay is drawn alone."""
        r, rng, c = self.rates, self.rng, self.counts
        c["datagrams"] += 1
        if r.drop and rng.random() < r.drop:
            c["drop"] += 1
            return []
        bad = False
        u = rng.random()
        if u < r.truncate:
            payload, bad = truncate(payload, rng), True
            c["truncate"] += 1
        elif u < r.truncate + r.bit_flip:
            payload, bad = flip_bit(payload, rng), True
            c["bit_flip"] += 1
        elif self.states and u < r.truncate + r.bit_flip + r.bad_field:
            payload, what = bad_field(payload, rng)
            bad = True
            c["bad_field"] += 1
            c[f"bad_field {what.split()[0]}"] += 1
        copies = 1
        if r.duplicate and rng.random() < r.duplicate:
            copies = 2
            c["duplicate"] += 1
        out = []
        for _ in range(copies):
            delay = r.delay + (rng.random() * r.jitter if r.jitter else 0.0)
            if r.reorder and rng.random() < r.reorder:
                delay += self.reorder_lag
                c["reorder"] += 1
            elif now is not None:  # strictly after the one before: a tie may round either way
                delay = max(delay, self._due - now + _AFTER)
                self._due = now + delay
            out.append((delay, payload))
        if r.delay or r.jitter:
            c["delay"] += copies
        c["delivered"] += copies
        c["bad"] += copies * bad
        return out
