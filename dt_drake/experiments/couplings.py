"""Oscillator couplings in gap crossing: success with walk, trot and bound coupling against none.

    from dt_drake.experiments import couplings
    couplings.run("runs/couplings", "runs/couplings/results")
    python -m dt_drake.experiments.couplings RUNS_DIR OUT_DIR

Paper (Results, "The Role of Sensory Features and Oscillator Couplings"; Fig. 5 cases 11-13):
walk, trot and bound coupling reach 48, 13 and 25 % success; without coupling (case 1, blind +
all-feet gap distances) the success is among the highest of the 13 cases, a value the text does
not state.  Run folders are `<coupling>_seed<k>` with coupling none / walk / trot / bound
(training/sweeps/couplings.yaml), or the observation-case names 01_*, 11_*, 12_*, 13_*, so the
table also reads an observation_cases sweep.  Missing couplings are listed, never filled in.
"""

from pathlib import Path

from dt_drake.experiments import tables
from dt_drake.experiments.common import labelled
from dt_drake.experiments.run_folders import (bar_panel, case_number, claim, env_value, figure,
                                              fmt_stat)

COUPLINGS = ("none", "walk", "trot", "bound")
OBSERVATION_CASE = {"none": 1, "walk": 11, "trot": 12, "bound": 13}
PAPER_SUCCESS = {
    "none": claim("among the highest (case 1; value not in text)"),
    "walk": claim("48 %", 0.48, 0.48),
    "trot": claim("13 %", 0.13, 0.13),
    "bound": claim("25 %", 0.25, 0.25),
}


def coupling_of(variant: str) -> str | None:
    if variant in COUPLINGS:
        return variant
    number = case_number(variant)
    for name, case in OBSERVATION_CASE.items():
        if number == case:
            return name
    return None


def _coupling_warning(run, c: str) -> str | None:
    """A run whose env.yaml couples otherwise than its row says."""
    gait = env_value(run, "scenario.cpg.gait")
    strength = env_value(run, "scenario.cpg.coupling_strength")
    uncoupled = gait == "none" or strength == 0
    if gait is not None and (uncoupled != (c == "none") or (c != "none" and gait != c)):
        return (f"{run.path.name}: env.yaml has cpg.gait {gait!r} (coupling_strength {strength}), "
                f"expected {c!r}")
    return None


def _statements(rows: dict) -> list[dict]:
    base = rows["none"].get("success_rate")
    statements = []
    for c in ("walk", "trot", "bound"):
        s = rows[c].get("success_rate")
        holds = None if base is None or s is None else s["mean"] < base["mean"]
        statements.append({"statement": f"{c} coupling lowers the success rate below none",
                           "holds": holds})
    return statements


def _plot(rows: dict, path: Path, label: str | None = None) -> None:
    fig = figure(5, 3.5)
    ax = fig.subplots()
    paper = [PAPER_SUCCESS[c]["min"] for c in COUPLINGS]
    bar_panel(ax, list(COUPLINGS), [rows[c].get("success_rate") for c in COUPLINGS],
              labelled("gap-crossing success by oscillator coupling", label), "%", 100,
              paper=paper, ylim=(0, 105))
    fig.savefig(path, dpi=110)


def _row_line(row: dict) -> str:
    paper = row["paper_success"]["text"]
    if row["status"] == "missing":
        return (f"| {row['coupling']} | {row['observation_case']} | – | missing | – "
                f"| {paper} | – |")
    delta = row["vs_paper"].get("delta")
    return (f"| {row['coupling']} | {row['observation_case']} | {len(row['seeds'])} "
            f"| {fmt_stat(row['success_rate'], 100, '.1f')} "
            f"| {row['gaps_crossed']} / {row['gaps_total']} | {paper} "
            f"| {'' if delta is None else format(100 * delta, '+.1f')} |")


TABLE = tables.SweepTable(
    name="couplings", module="couplings", about="Fig. 5 cases 1, 11-13 from a sweep's run folders",
    figure="Fig. 5, cases 1 and 11-13",
    title="Oscillator couplings in gap crossing (paper Fig. 5, cases 1, 11-13)",
    intro="Ours: mean ± std over seeds of each run's success rate (gaps crossed / gaps met).",
    rows_key="couplings", names={c: c for c in COUPLINGS}, paper=PAPER_SUCCESS,
    row_of=coupling_of,
    fields=lambda c: {"coupling": c, "observation_case": OBSERVATION_CASE[c]},
    statements=_statements, plot=_plot,
    header=("| coupling | case | seeds | success % (ours) | gaps crossed / met | success (paper) "
            "| ours − paper (pp) |", "|---|---|---|---|---|---|---|"),
    row_line=_row_line, quick_variants=("none", "walk"), run_warning=_coupling_warning)
EXPERIMENT = tables.experiment(TABLE)


def run(runs_dir, out_dir, label: str | None = None) -> dict:
    """results.json, results.md and couplings.png in out_dir from runs_dir's run folders
    (`label`: the stand-in label of untrained runs, dt_drake.experiments.common)."""
    return tables.run(TABLE, runs_dir, out_dir, label)


if __name__ == "__main__":
    tables.main(TABLE)
