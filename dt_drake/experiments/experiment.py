"""One `dt-drake experiment NAME`: its name, the options it reads, its pipeline and the lines it
prints.  Each experiment module defines its EXPERIMENT; dt_drake.experiments.registry lists them
and the CLI (dt_drake.experiments.cli) takes its names, checks, dispatch and summary from there.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

from dt_drake.experiments.common import REPORT_SEED, Settings

# The options an experiment may or may not read (argparse dest -> flag), in the order a refusal
# names them; --quick, --out, --seed and --data-root apply to every experiment.
OPTIONS = {"policy": "--policy", "runs": "--runs", "checkpoints": "--checkpoints",
           "doc": "--doc", "extended": "--extended", "episodes": "--episodes",
           "time_step": "--time-step", "workers": "--workers"}


@dc.dataclass(frozen=True)
class Request:
    """What the command line asks of a pipeline."""

    out: Path
    settings: Settings
    policies: tuple[str, ...] = ()  # --policy, in order
    runs: tuple[str, ...] | None = None
    checkpoints: int | None = None
    doc: str | None = None
    extended: bool = False
    command: str = ""  # the command line that makes this output again

    @property
    def policy(self) -> str | None:
        """The one --policy of an experiment that takes one, or None."""
        return self.policies[0] if self.policies else None


@dc.dataclass(frozen=True)
class Experiment:
    """An experiment of the CLI.  `run(request)` returns results.json's content; `summary(result,
    request)` the terminal lines (the CLI puts the stand-in label in front of each)."""

    name: str
    about: str  # the line of `dt-drake experiment --help`'s list
    run: Callable[[Request], dict]
    summary: Callable[[dict, Request], list[str]]
    takes: frozenset[str] = frozenset()  # OPTIONS it reads
    # Of those, the ones it takes once: why not more.
    once: Mapping[str, str] = dc.field(default_factory=dict)
    quick_only: frozenset[str] = frozenset()  # of those, the ones it reads only with --quick
    # OPTIONS it does not read: why (else the refusal names the experiments that do).
    refuses: Mapping[str, str] = dc.field(default_factory=dict)
    seed: int = REPORT_SEED  # the first episode's seed without --seed

    def __post_init__(self):
        unknown = (set(self.takes) | set(self.once) | set(self.quick_only)
                   | set(self.refuses)) - set(OPTIONS)
        assert not unknown, f"{self.name}: unknown options {sorted(unknown)}"
        assert set(self.once) | set(self.quick_only) <= set(self.takes), self.name


def misused_options(experiment: Experiment, args, experiments) -> list[str]:
    """The options given on the command line `args` that `experiment` does not read, each with
    why (`experiments`: all of them, to say which read it)."""
    wrong = []
    for dest, flag in OPTIONS.items():
        value = getattr(args, dest)
        if value is None or value is False:
            continue
        if dest not in experiment.takes or (dest in experiment.quick_only and not args.quick):
            why = experiment.refuses.get(dest) or "only " + ", ".join(
                e.name for e in experiments if dest in e.takes)
            wrong.append(f"{flag} ({why})")
        elif dest in experiment.once and len(value) > 1:
            wrong.append(f"{flag} more than once ({experiment.once[dest]})")
    return wrong


# What the three gap experiments share: they judge one policy.
ONE_POLICY = MappingProxyType({"policy": "only cot-speed takes one per gait"})
