"""The experiments of `dt-drake experiment NAME`, in the order its help lists them.

Adding one: a module defining its EXPERIMENT (dt_drake.experiments.experiment.Experiment; a table
of a sweep's run folders: a SweepTable and `tables.experiment(TABLE)`), and its line here.
"""

from __future__ import annotations

from dt_drake.experiments import (cot_speed, couplings, gap_crossing, hardware_course,
                                  observation_cases, reward_cases, table1, transition)
from dt_drake.experiments.experiment import Experiment

MODULES = (table1, gap_crossing, hardware_course, cot_speed, observation_cases, couplings,
           reward_cases, transition)
EXPERIMENTS: dict[str, Experiment] = {m.EXPERIMENT.name: m.EXPERIMENT for m in MODULES}
assert len(EXPERIMENTS) == len(MODULES), "two experiments share a name"


def listing(indent: int = 4, width: int = 100) -> str:
    """The help's list: each experiment's name, what it reproduces and its module."""
    import textwrap

    column = indent + max(map(len, EXPERIMENTS)) + 1
    blocks = []
    for module in MODULES:
        e = module.EXPERIMENT
        text = f"{e.about} ({module.__name__})"
        blocks.append(textwrap.fill(text, width, initial_indent=" " * indent + e.name.ljust(
            column - indent), subsequent_indent=" " * column))
    return "\n".join(blocks)
