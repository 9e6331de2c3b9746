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

import sys
from pathlib import Path

from dt_drake.experiments.common import labelled, stand_in_note
from dt_drake.experiments.run_folders import (bar_panel, case_entry, case_number, check_claim,
                                              claim, env_value, figure, fmt_bool, fmt_stat, scan,
                                              write_json)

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


def run(runs_dir, out_dir, label: str | None = None) -> dict:
    """results.json, results.md and couplings.png in out_dir from runs_dir's run folders
    (`label`: the stand-in label of untrained runs, dt_drake.experiments.common)."""
    runs_dir, out_dir = Path(runs_dir), Path(out_dir)
    groups = {c: [] for c in COUPLINGS}
    for r in scan(runs_dir):
        c = coupling_of(r.variant)
        if c:
            groups[c].append(r)
    rows, warnings = {}, []
    for c in COUPLINGS:
        entry = {"coupling": c, "observation_case": OBSERVATION_CASE[c], **case_entry(groups[c])}
        entry["paper_success"] = PAPER_SUCCESS[c]
        entry["vs_paper"] = check_claim(PAPER_SUCCESS[c], entry.get("success_rate"))
        for r in groups[c]:
            gait = env_value(r, "scenario.cpg.gait")
            strength = env_value(r, "scenario.cpg.coupling_strength")
            uncoupled = gait == "none" or strength == 0
            if gait is not None and (uncoupled != (c == "none") or (c != "none" and gait != c)):
                warnings.append(f"{r.path.name}: env.yaml has cpg.gait {gait!r} "
                                f"(coupling_strength {strength}), expected {c!r}")
        rows[c] = entry
    base = rows["none"].get("success_rate")
    statements = []
    for c in ("walk", "trot", "bound"):
        s = rows[c].get("success_rate")
        holds = None if base is None or s is None else s["mean"] < base["mean"]
        statements.append({"statement": f"{c} coupling lowers the success rate below none",
                           "holds": holds})
    result = {"experiment": "couplings", "figure": "Fig. 5, cases 1 and 11-13",
              "runs_dir": str(runs_dir), "couplings": list(rows.values()),
              "missing": [c for c in COUPLINGS if rows[c]["status"] == "missing"],
              "warnings": warnings, "statements": statements, **stand_in_note(label)}
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "results.json", result)
    fig = figure(5, 3.5)
    ax = fig.subplots()
    paper = [PAPER_SUCCESS[c]["min"] for c in COUPLINGS]
    bar_panel(ax, list(COUPLINGS), [rows[c].get("success_rate") for c in COUPLINGS],
              labelled("gap-crossing success by oscillator coupling", label), "%", 100,
              paper=paper, ylim=(0, 105))
    fig.savefig(out_dir / "couplings.png", dpi=110)
    (out_dir / "results.md").write_text(_markdown(result))
    return result


def _markdown(result: dict) -> str:
    lines = ["# Oscillator couplings in gap crossing (paper Fig. 5, cases 1, 11-13)", "",
             f"Run folders: `{result['runs_dir']}`. Ours: mean ± std over seeds of each run's "
             "success rate (gaps crossed / gaps met).", "",
             "| coupling | case | seeds | success % (ours) | gaps crossed / met | success (paper) "
             "| ours − paper (pp) |", "|---|---|---|---|---|---|---|"]
    for row in result["couplings"]:
        paper = row["paper_success"]["text"]
        if row["status"] == "missing":
            lines.append(f"| {row['coupling']} | {row['observation_case']} | – | missing | – "
                         f"| {paper} | – |")
            continue
        delta = row["vs_paper"].get("delta")
        lines.append(f"| {row['coupling']} | {row['observation_case']} | {len(row['seeds'])} "
                     f"| {fmt_stat(row['success_rate'], 100, '.1f')} "
                     f"| {row['gaps_crossed']} / {row['gaps_total']} | {paper} "
                     f"| {'' if delta is None else format(100 * delta, '+.1f')} |")
    lines += ["", "The text's statements on our numbers:", ""]
    lines += [f"- {s['statement']}: {fmt_bool(s['holds'])}" for s in result["statements"]]
    if result["missing"]:
        lines += ["", f"Missing (no finished run): {', '.join(result['missing'])}."]
    lines += [f"- warning: {w}" for w in result["warnings"]]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("use: python -m dt_drake.experiments.couplings RUNS_DIR OUT_DIR")
    print(run(sys.argv[1], sys.argv[2])["missing"])
