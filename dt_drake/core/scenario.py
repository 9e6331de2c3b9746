"""The typed scenario: everything needed to build and run one locomotion Diagram.

Loaded from YAML with pydrake's `yaml_load_typed` (Drake's hardware_sim idiom), after a schema walk
that names any unknown key or wrongly typed value by its full path, so a bad file stops before any
system is built.  `--set key.path=value` overrides are applied to the raw YAML first.
"""


import copy
import dataclasses as dc
import math
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from dt_drake.core.config import (ConfigError, CpgConfig, DriveConfig, PatternConfig, PdConfig,
                             ScheduledChange, replace_path, require, require_finite,
                             validate_schedule)
from dt_drake.core.rates import PHYSICS_DT, check_physics_step
from dt_drake.core.terrain import TerrainConfig

CONTACT_APPROXIMATIONS = ("lagged", "sap", "similar")
# pydrake's config structs do not pickle: a pickled Scenario carries them as their fields.
_STRUCTS = {"plant_config": MultibodyPlantConfig, "simulator_config": SimulatorConfig}
STATE_SOURCES = ("ground_truth", "estimated")


def default_plant_config() -> MultibodyPlantConfig:
    # 1 ms, the paper's physics step (Supplementary S.1); training may run coarser
    # (docs/training.md).
    # Point contact between sphere feet and the ground: the cheap model.  SAP rather than Drake's
    # default "lagged": about 20 % less CPU per trotting step here, same gaits
    # (docs/performance.md).
    return MultibodyPlantConfig(time_step=PHYSICS_DT, contact_model="point",
                                discrete_contact_approximation="sap")


@dc.dataclass
class Scenario:
    # Simulated time, seconds.
    duration: float = 10.0
    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    simulator_config: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
    # Robot model file; empty means the shipped models/a1/a1.urdf.
    model: str = ""
    cpg: CpgConfig = dc.field(default_factory=CpgConfig)
    pattern: PatternConfig = dc.field(default_factory=PatternConfig)
    pd: PdConfig = dc.field(default_factory=PdConfig)
    # The open-loop drive, used when `policy` is empty.
    drive: DriveConfig = dc.field(default_factory=DriveConfig)
    terrain: TerrainConfig = dc.field(default_factory=lambda: TerrainConfig(kind="flat"))
    # A trained policy (run directory or policy .zip) that drives mu, omega, x_offset at 100 Hz.
    policy: str = ""
    # The speed (m/s) commanded to the policy (its v_des observation); 0 = the middle of the
    # range it was trained on.
    v_des: float = 0.0
    # What the policy observes: "ground_truth" (the plant's state and contacts) or "estimated"
    # (the hardware bridge's StateEstimator on a simulated LowState: IMU, joint encoders, foot
    # forces), to judge a policy on estimated state before it meets the robot.  "estimated" also
    # exports the `estimated_*` ports (dt_drake.diagrams.locomotion).
    state_source: str = "ground_truth"
    # Period of the inspectable-port logs written by `simulate --log` and used for the metrics.
    log_period: float = 0.01
    # Scripted changes of the open-loop drive, the coupling and the pattern, at a time or a base
    # x, each blended in over a ramp (dt_drake.core.config.ScheduledChange; carried out by the
    # Diagram's DriveSchedule, dt_drake.systems.drive_schedule): a gait transition scripted, to
    # study it open loop (diagrams/trot_to_pronk.yaml).
    schedule: list[ScheduledChange] = dc.field(default_factory=list)

    def validate(self) -> None:
        require_finite(self.duration, "duration")
        require(self.duration > 0, "duration", f"must be > 0 s, got {self.duration}")
        pc = self.plant_config
        check_physics_step(pc.time_step, "plant_config.time_step")  # > 0: a discrete plant
        require(pc.discrete_contact_approximation in CONTACT_APPROXIMATIONS,
                "plant_config.discrete_contact_approximation",
                f"expected one of {CONTACT_APPROXIMATIONS} (in-plant PD needs them), got "
                f"{pc.discrete_contact_approximation!r}")
        require(self.state_source in STATE_SOURCES, "state_source",
                f"expected one of {STATE_SOURCES}, got {self.state_source!r}")
        require(self.log_period >= pc.time_step, "log_period",
                f"must be >= plant_config.time_step ({pc.time_step}), got {self.log_period}")
        if self.model:
            require(Path(self.model).is_file(), "model", f"model file not found: {self.model}")
        self.cpg.validate("cpg")
        self.pattern.validate("pattern")
        self.pd.validate("pd")
        self.drive.validate("drive")
        self.terrain.validate("terrain")
        require(self.v_des >= 0, "v_des",
                f"must be >= 0 m/s (0: the policy's own), got {self.v_des}")
        if self.policy:
            require(Path(self.policy).exists(), "policy", f"policy not found: {self.policy}")
        if self.schedule:
            require(not self.policy, "schedule",
                    "scripts the open-loop drive; this scenario is driven by a policy")
            validate_schedule(self.schedule, self.cpg, self.drive, self.pattern)

    # Pickling (so a typed config, a Scenario or an env config, travels to worker processes and
    # Ray tasks as it is): the pydrake structs as their fields.
    def __getstate__(self) -> dict:
        return {k: {f.name: getattr(v, f.name) for f in type(v).__fields__} if k in _STRUCTS
                else v for k, v in self.__dict__.items()}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update({k: _STRUCTS[k](**v) if k in _STRUCTS else v
                              for k, v in state.items()})


def with_time_step(scenario: Scenario, time_step: float) -> Scenario:
    """A copy of `scenario` stepping its physics at `time_step` (validated)."""
    out = replace_path(scenario, "plant_config.time_step", time_step)
    out.validate()
    return out



# A dataclass field with this metadata is the code's, not the file's: not a YAML key.
NOT_YAML = {"yaml": False}


def _fields(schema):
    """(name, type) pairs of a dataclass (its YAML keys) or a pydrake config struct."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dc.fields(schema)
                if f.metadata.get("yaml", True)}
    return {f.name: f.type for f in getattr(schema, "__fields__", ())}


def _is_struct(tp) -> bool:
    return dc.is_dataclass(tp) or hasattr(tp, "__fields__")


def _normalize(value, tp, key: str):
    """Check `value` against type `tp`; returns it with YAML 1.1 number strings ('1e-6') as floats.
    """
    if _is_struct(tp):
        return check_schema(value, tp, key)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):  # Optional[T]: null or a T
        if value is None:
            return None
        (tp,) = [a for a in typing.get_args(tp) if a is not type(None)]
        return _normalize(value, tp, key)
    if typing.get_origin(tp) is list:
        require(isinstance(value, list), key, f"expected a list, got {value!r}")
        (item,) = typing.get_args(tp)
        return [_normalize(v, item, f"{key}[{i}]") for i, v in enumerate(value)]
    if tp is bool:
        require(isinstance(value, bool), key, f"expected true or false, got {value!r}")
    elif tp is int:
        require(isinstance(value, int) and not isinstance(value, bool), key,
                f"expected an integer, got {value!r}")
    elif tp is float:
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                pass
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        require(ok and math.isfinite(value), key, f"expected a finite number, got {value!r}")
    elif tp is str:
        require(isinstance(value, str), key, f"expected a string, got {value!r}")
    return value


def check_schema(data, schema, prefix: str = "") -> dict:
    """Raise ConfigError naming the first unknown key or wrongly typed value in `data`.

    Returns `data` normalised (number strings that YAML 1.1 leaves as text become floats).
    """
    where = prefix or "scenario"
    require(isinstance(data, dict), where, f"expected a mapping, got {data!r}")
    fields = _fields(schema)
    out = {}
    for key, value in data.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        require(key in fields, path, f"unknown key; known keys here: {', '.join(fields)}")
        out[key] = _normalize(value, fields[key], path)
    return out


def apply_override(data: dict, assignment: str) -> None:
    """Apply one `key.path=value` override (value parsed as YAML) to the raw scenario mapping."""
    key, sep, text = assignment.partition("=")
    require(bool(sep) and bool(key.strip()), "--set",
            f"expected key.path=value, got {assignment!r}")
    parts = key.strip().split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        require(isinstance(node, dict), key, f"{part!r} is not a mapping")
    node[parts[-1]] = yaml.safe_load(text)


def load_scenario(path: str | Path | None = None, overrides: typing.Sequence[str] = (),
                  schema=Scenario):
    """Load, override, check and validate a scenario; any error is a ConfigError naming the key."""
    data = {}
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"scenario file not found: {path}")
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as e:
            raise ConfigError(f"{path}: not valid YAML: {e}") from None
    return load_typed(data, overrides, schema, source=str(path or ""))


def with_overrides(config, overrides: typing.Sequence[str]):
    """A copy of the typed `config` with a user's `key.path=value` overrides (from `--set`, a
    sweep file) applied through its YAML, checked and validated as a loaded file is."""
    from pydrake.common.yaml import yaml_dump_typed

    return load_typed(yaml.safe_load(yaml_dump_typed(config)), overrides, type(config),
                      source=type(config).__name__)


def load_typed(data: dict, overrides: typing.Sequence[str] = (), schema=Scenario, source: str = ""):
    """`data` (a raw YAML mapping, not modified) with `overrides` applied, checked against
    `schema`, loaded with yaml_load_typed over the schema's defaults, then validated."""
    data = copy.deepcopy(data)
    for assignment in overrides:
        apply_override(data, assignment)
    data = check_schema(data, schema)
    try:
        loaded = yaml_load_typed(schema=schema, data=yaml.safe_dump(data), defaults=schema())
    except (RuntimeError, ValueError, TypeError) as e:
        raise ConfigError(f"{source or schema.__name__}: {e}") from None
    loaded.validate()
    return loaded
