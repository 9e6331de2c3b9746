"""`dt-drake soak`'s settings: how long, how fast, which faults at which rates (typed, loaded with
`yaml_load_typed` as the other configs; `--set key.path=value` overrides).

The soak runs the simulated A1 (`dt-drake sim-robot`) and the bridge (`dt-drake bridge`) as two
processes over LCM UDP multicast inside a network namespace of its own, with a fault injector
on the link (dt_drake.core.link_faults, dt_drake.apps.soak).  None of these numbers is the paper's: they
are the issue's (a mild link of 5 % drops and 2 ms jitter) and this project's choices of how
hard to push each fault.
(No `from __future__ import annotations` here: pydrake's yaml_load_typed needs real types.)
"""

import dataclasses as dc

from dt_drake.core.config import require, require_finite
from dt_drake.core.scenario import load_scenario

# The fault classes: per-datagram ones (FaultRates), events of the program, and the segments.
RATE_FAULTS = ("drop", "delay", "reorder", "duplicate", "truncate", "bit_flip", "bad_field")
EVENT_FAULTS = ("frozen_state", "state_stop", "command_stop", "stale_burst")
FAULTS = ("mild", *RATE_FAULTS, *EVENT_FAULTS, "mixed")
# A stream silent for this long in simulated time (its wall-clock gap times the rate), or a
# datagram delivered this late, is the host stalling a process, not the link (s).
STALL = 0.010


@dc.dataclass
class FaultRates:
    """Per-datagram faults of one direction of the link (probabilities in [0, 1), times in
    simulated seconds).  A datagram is dropped, else corrupted by at most one of truncate /
    bit_flip / bad_field, then duplicated, then delayed by delay + U(0, jitter) (+ the reorder
    lag when it is reordered, so the next datagrams overtake it; else no later than needed to
    stay behind the one before it, `SoakConfig.jitter_keeps_order`)."""

    drop: float = 0.0
    delay: float = 0.0
    jitter: float = 0.0
    reorder: float = 0.0
    duplicate: float = 0.0
    truncate: float = 0.0
    bit_flip: float = 0.0
    # LowState only: a NaN, inf or impossible value in one field, sealed as the robot would send
    # it (a sensor fault, not a link fault).
    bad_field: float = 0.0

    PROBABILITIES = ("drop", "reorder", "duplicate", "truncate", "bit_flip", "bad_field")

    def validate(self, prefix: str) -> None:
        for name in self.PROBABILITIES:
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(0 <= v < 1, f"{prefix}.{name}", f"must be in [0, 1), got {v}")
        require(self.truncate + self.bit_flip + self.bad_field < 1, f"{prefix}.truncate",
                "truncate + bit_flip + bad_field must stay below 1")
        for name in ("delay", "jitter"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(0 <= v <= 0.5, f"{prefix}.{name}", f"must be in [0, 0.5] s, got {v}")

    def active(self) -> bool:
        return any(getattr(self, f.name) for f in dc.fields(self))


def _alone() -> FaultRates:
    return FaultRates(drop=0.2, delay=0.004, jitter=0.004, reorder=0.1, duplicate=0.1,
                      truncate=0.05, bit_flip=0.05, bad_field=0.05)


@dc.dataclass
class SoakConfig:
    # The scenario both processes load (a `hardware:` and a `sim_robot:` section) and overrides
    # of it (key.path=value) for both.  The shipped flat_trot policy drives by default, after a
    # 0.3 s fold, 0.3 s soft start and a 0.1 s gain ramp instead of the scenario's 3.5 s, so that
    # a recovery fits the clean second after each outage.
    scenario: str = "diagrams/hardware_trot.yaml"
    scenario_overrides: list[str] = dc.field(default_factory=lambda: [
        "policy=models/policies/flat_trot", "hardware.soft_start_fold_duration=0.3",
        "hardware.soft_start_duration=0.3", "hardware.soft_start_gain_ramp=0.1"])
    # Simulated seconds of the robot's run; the bridge stops a little before it.
    duration: float = 60.0
    # Simulated seconds per wall second of both processes (a 2-core host cannot run the robot,
    # the bridge and the injector at 1; the bridge's watchdog and the faults are in simulated
    # time, so the figures are those of a real-time link).
    realtime_rate: float = 0.25
    seed: int = 0
    # Clean running the bridge must show (s) before each fault segment.
    settle: float = 1.0
    # The mild link the robot must keep trotting through (the 5 % drops, 2 ms jitter),
    # each direction, and for how long per cycle.
    mild: FaultRates = dc.field(default_factory=lambda: FaultRates(drop=0.05, jitter=0.002))
    mild_duration: float = 4.0
    # Each per-datagram fault class alone at its rate here (both directions; bad_field on the
    # LowState only) for `segment` s, then all of them together at the `mixed` rates for
    # 2 x `segment` s.
    alone: FaultRates = dc.field(default_factory=_alone)
    segment: float = 1.0
    mixed: FaultRates = dc.field(default_factory=lambda: FaultRates(
        drop=0.1, delay=0.002, jitter=0.002, reorder=0.05, duplicate=0.05, truncate=0.02,
        bit_flip=0.02, bad_field=0.02))
    # A frozen state (the same LowState repeated), a stopped state stream and a stopped command
    # stream last `outage` s; a burst of the commands held back over `stale_pause` s follows
    # that pause.  The watchdogs (20 ms) damp within either.
    outage: float = 0.1
    stale_pause: float = 0.06
    # The operator's reset of a latched damping, this long after the faults cleared (s).
    reset_after: float = 0.05
    # The fault classes of the program, in its order (default: all of FAULTS), e.g. [mild] for
    # a soak of the mild link alone.
    program: list[str] = dc.field(default_factory=lambda: list(FAULTS))
    # Jitter keeps a direction's datagrams in order, as queueing on one path does (only the
    # `reorder` fault lets the next datagrams overtake one).  False: each datagram's delay is
    # drawn alone and counted from when the injector got it, so jitter reorders the datagrams
    # a sender emits closer together than the jitter (a host catching up real time).
    jitter_keeps_order: bool = True

    def validate(self) -> None:
        for name in ("duration", "realtime_rate", "mild_duration", "segment", "outage",
                     "stale_pause"):
            v = getattr(self, name)
            require_finite(v, name)
            require(v > 0, name, f"must be > 0, got {v}")
        for name in ("settle", "reset_after"):
            v = getattr(self, name)
            require_finite(v, name)
            require(v >= 0, name, f"must be >= 0, got {v}")
        require(self.realtime_rate <= 1, "realtime_rate", f"must be <= 1, got "
                f"{self.realtime_rate}")
        require(bool(self.program), "program", "needs at least one fault class")
        for name in self.program:
            require(name in FAULTS, "program", f"unknown fault class {name!r}; expected some "
                    f"of {', '.join(FAULTS)}")
        self.mild.validate("mild")
        self.alone.validate("alone")
        self.mixed.validate("mixed")


def load_soak_config(path=None, overrides=()) -> SoakConfig:
    """The soak's config from a YAML file (or the defaults) with `key.path=value` overrides
    (ConfigError names a bad key)."""
    return load_scenario(path, overrides, SoakConfig)
