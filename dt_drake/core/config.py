"""Typed configuration of the CPG, the pattern formation, the PD and the open-loop drive.

Plain dataclasses (loadable with pydrake's `yaml_load_typed`); defaults are the paper's values with
the section cited.  Each has `validate(prefix)` raising `ConfigError` that names the offending key.
"""


import copy
import dataclasses as dc
import math
import typing

from dt_drake.core import a1, cpg, gaits


class ConfigError(ValueError):
    """A configuration value is wrong; the message names the key."""


def require(condition: bool, key: str, message: str) -> None:
    if not condition:
        raise ConfigError(f"{key}: {message}")


def require_finite(value, key: str) -> None:
    values = value if isinstance(value, (list, tuple)) else [value]
    for v in values:
        require(isinstance(v, (int, float)) and math.isfinite(v), key,
                f"must be finite, got {value!r}")


def replace_path(obj, path: str, value):
    """A copy of the typed config `obj` with the field at the dotted `path` (e.g.
    "scenario.plant_config.time_step") set to `value`: `dataclasses.replace` along the path, for
    dataclasses and pydrake's config structs alike; the objects off the path are shared, and
    nothing is validated (the caller validates the whole).  The code's way to change a typed
    config; `key=value` strings are for what a user writes (`--set`, `env_overrides`)."""
    def replaced(node, names: list[str]):
        name = names[0]
        require(hasattr(node, name) and not callable(getattr(node, name)), path,
                f"{type(node).__name__} has no field {name!r}")
        out = copy.copy(node)
        setattr(out, name, replaced(getattr(node, name), names[1:]) if names[1:] else value)
        return out

    return replaced(obj, path.split("."))


def replace_paths(obj, changes: typing.Mapping[str, object]):
    """`replace_path` for each (path, value) of `changes`, in order."""
    for path, value in changes.items():
        obj = replace_path(obj, path, value)
    return obj


def require_four(values, key: str) -> None:
    require(len(values) == 4, key, f"needs 4 values (FR, FL, RR, RL), got {len(values)}")
    require_finite(list(values), key)


@dc.dataclass
class CpgConfig:
    """Rhythm generator (paper Methods "Rhythm Generator (RG) Layer", eqs. 1-2)."""

    # Gait library entry giving w_ij and phi_ij (Supplementary S.4); `none` = w = 0 (gap crossing).
    gait: str = "trot"
    # w_ij for coupled gaits (paper Methods "Action Space / Flat Terrain": w_ij = 1).
    coupling_strength: float = 1.0
    # Convergence factor; the paper gives no value, 150 is the authors' official code.
    alpha: float = 150.0
    # second_order = paper eq. 2; hopf = the EPFL course code's first-order Hopf amplitude.
    amplitude_law: str = "second_order"
    # r -> mu (paper eq. 2) or r -> sqrt(mu) (official code).
    amplitude_target: str = "mu"
    integrator: str = "trapezoidal"
    # Initial r ~ U(0, initial_amplitude_max) (official code), phases = the gait's pattern.
    initial_amplitude_max: float = 0.1
    seed: int = 0

    def validate(self, prefix: str = "cpg") -> None:
        require(self.gait in gaits.GAITS, f"{prefix}.gait",
                f"unknown gait {self.gait!r}; expected one of {', '.join(gaits.GAITS)}")
        require(self.amplitude_law in cpg.AMPLITUDE_LAWS, f"{prefix}.amplitude_law",
                f"expected one of {cpg.AMPLITUDE_LAWS}, got {self.amplitude_law!r}")
        require(self.amplitude_target in cpg.AMPLITUDE_TARGETS, f"{prefix}.amplitude_target",
                f"expected one of {cpg.AMPLITUDE_TARGETS}, got {self.amplitude_target!r}")
        require(self.integrator in cpg.INTEGRATORS, f"{prefix}.integrator",
                f"expected one of {cpg.INTEGRATORS}, got {self.integrator!r}")
        require_finite(self.alpha, f"{prefix}.alpha")
        require(self.alpha > 0, f"{prefix}.alpha", f"must be > 0, got {self.alpha}")
        require_finite(self.coupling_strength, f"{prefix}.coupling_strength")
        require(self.coupling_strength >= 0, f"{prefix}.coupling_strength", "must be >= 0")
        require(0 <= self.initial_amplitude_max, f"{prefix}.initial_amplitude_max", "must be >= 0")


@dc.dataclass
class PatternConfig:
    """Pattern formation (paper Methods "Pattern Formation (PF) Layer", eqs. 3-4)."""

    # L_step(r) = step_length * r (official code: 0.03-0.1 m scaled by the amplitude).
    step_length: float = 0.05
    # Nominal leg length h (official course code 2024: 0.30 m).
    height: float = 0.30
    # Max ground clearance in swing and penetration in stance (official code: 0.07, 0.01 m).
    ground_clearance: float = 0.07
    ground_penetration: float = 0.01

    def validate(self, prefix: str = "pattern") -> None:
        for name in ("step_length", "height", "ground_clearance", "ground_penetration"):
            value = getattr(self, name)
            require_finite(value, f"{prefix}.{name}")
            require(value >= 0, f"{prefix}.{name}", f"must be >= 0, got {value}")
        reach = a1.L_THIGH + a1.L_CALF
        require(0.05 < self.height < reach, f"{prefix}.height",
                f"must lie in (0.05, {reach}) m, got {self.height}")


@dc.dataclass
class PdConfig:
    """Joint PD at 1 kHz (paper Supplementary S.1: Kp = 100, Kd = 2); torque clamped to 33.5 N m."""

    kp: float = a1.KP_DEFAULT
    kd: float = a1.KD_DEFAULT

    def validate(self, prefix: str = "pd") -> None:
        for name in ("kp", "kd"):
            value = getattr(self, name)
            require_finite(value, f"{prefix}.{name}")
            require(value >= 0, f"{prefix}.{name}", f"must be >= 0, got {value}")


@dc.dataclass
class DriveConfig:
    """Open-loop supraspinal drive used when no policy is attached.

    mu and x_offset are constant; omega is `omega_swing` while a leg swings and `omega_stance`
    while it is in stance (the course code's trick to get a duty factor above 0.5; equal values
    give a constant drive as the paper's policy would hold it).
    """

    mu: list[float] = dc.field(default_factory=lambda: [1.0] * 4)
    omega_swing: list[float] = dc.field(default_factory=lambda: [2 * math.pi * 2.0] * 4)
    omega_stance: list[float] = dc.field(default_factory=lambda: [2 * math.pi * 2.0] * 4)
    x_offset: list[float] = dc.field(default_factory=lambda: [0.0] * 4)

    def validate(self, prefix: str = "drive") -> None:
        for name in ("mu", "omega_swing", "omega_stance", "x_offset"):
            require_four(getattr(self, name), f"{prefix}.{name}")
        require(min(self.mu) > 0, f"{prefix}.mu", f"must be > 0, got {self.mu}")


def open_loop_trot() -> DriveConfig:
    """The tuned open-loop trot: stride frequency f = 2.5 Hz with duty factor 0.67, so omega =
    pi f / (1 - duty) = 23.80 rad/s while a leg swings and pi f / duty = 11.72 rad/s in stance
    (two decimals, as the scenario files write them), mu = 1, no x offset.  `dt-drake bench`
    runs it; the scenario files that trot open loop (diagrams/flat_trot.yaml, gaps_open_loop.yaml,
    gaps_hardware.yaml, hardware_trot.yaml) write the same drive out, and
    tests/core/test_scenario.py holds them to it."""
    return DriveConfig(mu=[1.0] * 4, omega_swing=[23.80] * 4, omega_stance=[11.72] * 4,
                       x_offset=[0.0] * 4)


# --------------------------------------------------------------------------------------------------
# scripted changes (a scenario's `schedule:`; not in the paper, whose transitions emerge from a
# policy: a schedule scripts one, to study it open loop)


@dc.dataclass
class CpgChange:
    """New CPG coupling: a gait of the library (its phase biases) and / or w_ij; None keeps it."""

    gait: typing.Optional[str] = None
    coupling_strength: typing.Optional[float] = None


@dc.dataclass
class DriveChange:
    """New open-loop drive values (four each, legs FR, FL, RR, RL); None keeps them."""

    mu: typing.Optional[list[float]] = None
    omega_swing: typing.Optional[list[float]] = None
    omega_stance: typing.Optional[list[float]] = None
    x_offset: typing.Optional[list[float]] = None


@dc.dataclass
class PatternChange:
    """New pattern-formation values (m); None keeps them."""

    step_length: typing.Optional[float] = None
    height: typing.Optional[float] = None
    ground_clearance: typing.Optional[float] = None
    ground_penetration: typing.Optional[float] = None


@dc.dataclass
class ScheduledChange:
    """One change of a schedule: at `time` (s) or once the base's x reaches `x` (m), exactly one
    of them, the given values replace those in effect, blended in linearly over `ramp` s (a new
    coupling gait fades the old one out over the first half of the ramp and itself in over the
    second).  Changes happen in list order: one waits for the one before it, and one that comes
    during the ramp before it takes the blend over, from the values of that moment to its own
    (which hold the earlier change's) over its own ramp."""

    time: typing.Optional[float] = None
    x: typing.Optional[float] = None
    ramp: float = 0.0
    cpg: CpgChange = dc.field(default_factory=CpgChange)
    drive: DriveChange = dc.field(default_factory=DriveChange)
    pattern: PatternChange = dc.field(default_factory=PatternChange)

    def applied(self, cpg_config: CpgConfig, drive: DriveConfig, pattern: PatternConfig):
        """(cpg, drive, pattern) with this change's values put in."""
        def given(change):
            return {k: v for k, v in dc.asdict(change).items() if v is not None}

        return (dc.replace(cpg_config, **given(self.cpg)), dc.replace(drive, **given(self.drive)),
                dc.replace(pattern, **given(self.pattern)))

    def validate(self, prefix: str) -> None:
        require((self.time is None) != (self.x is None), prefix,
                "needs exactly one of time (s) or x (m, the base's) to say when")
        if self.time is not None:
            require_finite(self.time, f"{prefix}.time")
            require(self.time >= 0, f"{prefix}.time", f"must be >= 0 s, got {self.time}")
        require_finite(self.ramp, f"{prefix}.ramp")
        require(self.ramp >= 0, f"{prefix}.ramp", f"must be >= 0 s, got {self.ramp}")
        changes = (dc.asdict(self.cpg), dc.asdict(self.drive), dc.asdict(self.pattern))
        require(any(v is not None for c in changes for v in c.values()), prefix,
                "changes nothing: give cpg, drive or pattern values")


def validate_schedule(schedule, cpg_config: CpgConfig, drive: DriveConfig, pattern: PatternConfig,
                      prefix: str = "schedule") -> None:
    """Each change checked on its own and on what it makes of the values before it."""
    last_time = 0.0
    for k, change in enumerate(schedule):
        key = f"{prefix}[{k}]"
        change.validate(key)
        if change.time is not None:
            require(change.time >= last_time, f"{key}.time",
                    f"{change.time} s comes before the change above it ({last_time} s)")
            last_time = change.time
        cpg_config, drive, pattern = change.applied(cpg_config, drive, pattern)
        cpg_config.validate(f"{key}.cpg")
        drive.validate(f"{key}.drive")
        pattern.validate(f"{key}.pattern")
