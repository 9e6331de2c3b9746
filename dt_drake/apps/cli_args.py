"""Argument helpers shared by the `dt-drake` subcommands (dt_drake.cli, dt_drake.apps.hardware_cli)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from dt_drake.core.config import ConfigError


def positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def positive_list(text: str) -> list[float]:
    """An argparse type: comma-separated finite numbers > 0 ("0.5" or "0.5,0.2,0.5")."""
    return [positive(part) for part in text.split(",")]


def positive_int(text: str) -> int:
    """An argparse type: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def writable(path: str | None) -> Path | None:
    """An output file whose folder exists (ConfigError otherwise), or None."""
    if path is None:
        return None
    path = Path(path)
    if not path.parent.exists():
        raise ConfigError(f"output folder does not exist: {path.parent}")
    return path


def flag_changes(args) -> dict:
    """The scenario fields that `args`'s own flags set (`--duration`, `--time-step`, `--seed`
    where the command has them), as typed (dotted path, value) changes."""
    changes = {}
    if getattr(args, "duration", None) is not None:
        changes["duration"] = args.duration
    if getattr(args, "time_step", None) is not None:
        changes["plant_config.time_step"] = args.time_step
    if getattr(args, "seed", None) is not None:
        changes.update({"terrain.seed": args.seed, "cpg.seed": args.seed})
    return changes


def load_scenario_args(args):
    """The scenario of `args`: the `scenario` file with the user's `--set` strings, then the
    command's flags (`flag_changes`; a flag wins over a `--set` of the same key), validated
    again; the hardware schema (a Scenario plus `hardware:` and `sim_robot:`) so that one YAML
    serves simulate, sim-robot and bridge."""
    from dt_drake.core.config import replace_paths
    from dt_drake.core.hardware_config import HardwareScenario
    from dt_drake.core.scenario import load_scenario

    scenario = load_scenario(args.scenario, list(args.set or []), HardwareScenario)
    changes = flag_changes(args)
    if changes:
        scenario = replace_paths(scenario, changes)
        scenario.validate()
    return scenario
