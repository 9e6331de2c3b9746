"""The one pipeline of the sweep tables (observation_cases, reward_cases, couplings): a table of
rows (the paper's cases) read from a sweep's run folders `<variant>_seed<k>/eval.json`.

A table module states only what is its own, as a SweepTable: which run counts for which row, a
row's leading fields, the paper's claims, the checks of a run's env.yaml, the text's statements,
the figure and the markdown rows.  This module does the rest once: group the runs, the rows'
numbers (dt_drake.experiments.run_folders.case_entry) against the paper's claims, results.json,
results.md, the figure, the `python -m` entry and the `dt-drake experiment` entry (a sweep's
folder, or with --quick untrained runs of two of its variants).
"""

from __future__ import annotations

import dataclasses as dc
import sys
from pathlib import Path
from typing import Callable, Hashable, Mapping

from dt_drake.core.config import ConfigError
from dt_drake.experiments import common as c
from dt_drake.experiments.experiment import Experiment, Request
from dt_drake.experiments.run_folders import (Run, case_entry, check_claim, fmt_bool, scan,
                                              write_json)

Key = Hashable


@dc.dataclass(frozen=True)
class SweepTable:
    name: str  # the CLI's name, e.g. "observation-cases"
    module: str  # the module, its sweep (training/sweeps/<module>.yaml) and runs/<module>
    about: str  # the line of `dt-drake experiment --help`'s list
    figure: str  # results.json's "figure": the paper's figure the table is
    title: str  # results.md's heading
    intro: str  # results.md's sentence after the run folder: what the numbers are
    rows_key: str  # results.json's key of the rows ("cases", "couplings")
    names: Mapping[Key, str]  # row -> its name (results.json's "missing" lists them)
    paper: Mapping[Key, dict]  # row -> the paper's claim on its success rate (run_folders.claim)
    row_of: Callable[[str], Key | None]  # a run's variant -> its row, None: not one of them
    fields: Callable[[Key], dict]  # a row's leading fields in results.json
    statements: Callable[[dict], list[dict]]  # the text's statements checked on {row: entry}
    plot: Callable[[dict, Path, str | None], None]  # {row: entry}, the PNG, the stand-in label
    header: tuple[str, str]  # the markdown table's header and rule
    row_line: Callable[[dict], str]  # a row's markdown line (a missing row included)
    quick_variants: tuple[str, str]  # --quick: the two variants run untrained
    run_warning: Callable[[Run, Key], str | None] = lambda run, key: None  # env.yaml vs the row
    missing_line: Callable[[list[str]], str] = (
        lambda missing: f"Missing (no finished run): {', '.join(missing)}.")


def run(table: SweepTable, runs_dir, out_dir, label: str | None = None,
        quick: dict | None = None) -> dict:
    """results.json, results.md and <module>.png in out_dir from runs_dir's run folders.
    `label`: the stand-in label of untrained runs (dt_drake.experiments.common); `quick`: what
    a --quick run judged (results.json's "quick"), with `note` (results.md's lines saying so)."""
    runs_dir, out_dir = Path(runs_dir), Path(out_dir)
    groups = {key: [] for key in table.names}
    unmatched = []
    for r in scan(runs_dir):
        key = table.row_of(r.variant)
        (groups[key] if key is not None else unmatched).append(r)
    rows, warnings = {}, []
    for key, runs in groups.items():
        entry = {**table.fields(key), **case_entry(runs)}
        entry["paper_success"] = table.paper[key]
        entry["vs_paper"] = check_claim(table.paper[key], entry.get("success_rate"))
        warnings += [w for w in (table.run_warning(r, key) for r in runs) if w]
        rows[key] = entry
    result = {"experiment": table.module, "figure": table.figure, "runs_dir": str(runs_dir),
              table.rows_key: list(rows.values()),
              "missing": [table.names[k] for k, e in rows.items() if e["status"] == "missing"],
              "unmatched": [str(r.path) for r in unmatched], "warnings": warnings,
              "statements": table.statements(rows), **c.stand_in_note(label)}
    note = []
    if quick is not None:
        quick = dict(quick)
        note = quick.pop("note")
        result["quick"] = quick
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "results.json", result)
    table.plot(rows, out_dir / f"{table.module}.png", label)
    (out_dir / "results.md").write_text(markdown(table, result, note))
    return result


def statement(rows: dict, text: str, keys, holds: Callable[[dict], bool],
              metric: str = "success_rate") -> dict:
    """A statement of the paper's text checked on our means of `metric` over the rows `keys`:
    holds({row: mean}), None while a row has no number (those rows listed as missing)."""
    values = {k: (rows[k].get(metric) or {}).get("mean") for k in keys}
    ok = None if any(v is None for v in values.values()) else bool(holds(values))
    return {"statement": text, "holds": ok, "missing": [k for k, v in values.items() if v is None]}


def markdown(table: SweepTable, result: dict, note=()) -> str:
    lines = [f"# {table.title}", "", *note,
             f"Run folders: `{result['runs_dir']}`. {table.intro}", "", *table.header]
    lines += [table.row_line(row) for row in result[table.rows_key]]
    lines += ["", "The text's statements on our numbers:", ""]
    for s in result["statements"]:
        missing = s.get("missing")
        extra = f" (missing cases {', '.join(map(str, missing))})" if missing else ""
        lines.append(f"- {s['statement']}: {fmt_bool(s['holds'])}{extra}")
    if result["missing"]:
        lines += ["", table.missing_line(result["missing"])]
    lines += [f"- warning: {w}" for w in result["warnings"]]
    return "\n".join(lines) + "\n"


def main(table: SweepTable, argv=None) -> None:
    """`python -m dt_drake.experiments.<module> RUNS_DIR OUT_DIR`."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        sys.exit(f"use: python -m dt_drake.experiments.{table.module} RUNS_DIR OUT_DIR")
    print(run(table, *argv)["missing"])


# -------------------------------------------------------------------- dt-drake experiment NAME


def experiment(table: SweepTable) -> Experiment:
    """The table's `dt-drake experiment` entry: it reads the sweep folder --runs DIR (default
    runs/<module>); with --quick and no --runs, untrained runs of its two quick_variants."""
    return Experiment(
        table.name, table.about, lambda request: run_request(table, request),
        lambda result, request: [f"{table.name}: {len(result['missing'])} case(s) missing; "
                                 f"table from {result['runs_dir']}"],
        takes=frozenset({"runs", "episodes"}), once={"runs": "a table reads one sweep folder"},
        quick_only=frozenset({"episodes"}),
        refuses={"policy": "it reads run folders: --runs",
                 "episodes": "a table's sweep sets its episodes",
                 "time_step": "a table's sweep sets its physics step"})


def run_request(table: SweepTable, request: Request) -> dict:
    settings = request.settings
    if request.runs is not None:
        runs = Path(request.runs[0])
        if not runs.is_dir():
            raise ConfigError(f"--runs: no such folder: {runs}")
    elif not settings.quick:
        runs = Path("runs") / table.module
        if not runs.is_dir():
            raise ConfigError(f"no sweep folder {runs}: run `dt-drake sweep "
                              f"training/sweeps/{table.module}.yaml` first, or pass --runs DIR "
                              "(or --quick to try the pipeline on untrained runs)")
    out = c.prepare_out(request.out)
    if not settings.quick or request.runs is not None:
        return run(table, runs, out)
    variants = table.quick_variants
    runs = c.quick_sweep(table.module, variants, out / "quick_runs", settings)
    note = c.quick_note({"untrained": True}, settings)
    note[0] += (f" Run folders: untrained runs of {', '.join(variants)} (seed 0) in "
                f"`{c.rel(runs)}`, {settings.n_episodes(0)} episode(s) of "
                f"{c.QUICK_EPISODE_S:g} s at {settings.physics_step() * 1e3:g} ms on gaps of "
                "U[0.02, 0.04] m.")
    return run(table, runs, out, c.STAND_IN_UNTRAINED,
               {"untrained": True, "variants": list(variants), "runs": c.rel(runs),
                "note": note})

