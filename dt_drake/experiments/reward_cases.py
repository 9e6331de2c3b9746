"""Paper Fig. 4: success, CoT and peak-force excess of the 27 gap-crossing reward cases.

    from dt_drake.experiments import reward_cases
    reward_cases.run("runs/reward_cases", "runs/reward_cases/results")
    python -m dt_drake.experiments.reward_cases RUNS_DIR OUT_DIR

A run folder `<NN>_<anything>_seed<k>` counts for case NN (training/configs/reward_cases/ and
training/sweeps/reward_cases.yaml name them so).  Case numbering as
training/configs/make_reward_cases.py: case = 9 i_viability + 3 i_cot + i_force + 1 (i = 0 low,
1 medium, 2 high; Supplementary Table S.2 weights).  Peak force is Fig. 4's measure: the mean
contact force in excess of 180 N (`force_excess_n`, the evaluation's mean_force_excess_n, formerly
peak_force_excess_n).  The paper's success numbers are those its text states (Results, "Emergence
of Gait Transitions in Gap Crossing Scenarios"); cases with no finished run are listed as missing.
"""

from pathlib import Path

import numpy as np

from dt_drake.experiments import tables
from dt_drake.experiments.common import labelled
from dt_drake.experiments.run_folders import (case_number, claim, env_value, figure, fmt_bool,
                                              fmt_stat)

LEVELS = ("low", "medium", "high")
# Supplementary Table S.2 (the weights of training/configs/reward_cases/).
WEIGHTS = {"forward_progress": (0.1, 4.0, 8.0), "power": (-0.00001, -0.0001, -0.001),
           "peak_contact_force": (-0.0001, -0.001, -0.01)}


def levels(case: int) -> tuple[str, str, str]:
    """(viability, CoT, peak force) levels of a case 1..27."""
    k = case - 1
    return LEVELS[k // 9], LEVELS[(k // 3) % 3], LEVELS[k % 3]


CASES = {n: "{:02d}_viability-{}_cot-{}_force-{}".format(n, *levels(n)) for n in range(1, 28)}

_STATIONARY = claim("stationary, no movement (0 %)", 0.0, 0.0)
PAPER_SUCCESS = {n: claim("not stated") for n in CASES}
PAPER_SUCCESS.update({
    1: claim("walks, stops before the gap (0 %)", 0.0, 0.0),
    **{n: _STATIONARY for n in range(2, 10)},
    **{n: claim("> 98 %", 0.98, None) for n in (10, 11, 20, 22)},
    **{n: claim("< 50 %", None, 0.5) for n in (12, 15, 24)},
    13: claim("below cases 10, 11 (value not in text)"),
    14: claim("below cases 10, 11 (value not in text)"),
    **{n: _STATIONARY for n in (16, 17, 18, 25, 26, 27)},
    19: claim("100 % (best)", 1.0, 1.0),
    23: claim("99.2 % (second best)", 0.992, 0.992),
})

def case_of(variant: str) -> int | None:
    number = case_number(variant)
    return number if number in CASES else None


def _weights_warning(run, case: int) -> str | None:
    v, c, f = (LEVELS.index(x) for x in levels(case))
    expected = {"forward_progress": WEIGHTS["forward_progress"][v], "power": WEIGHTS["power"][c],
                "peak_contact_force": WEIGHTS["peak_contact_force"][f]}
    weights = env_value(run, "reward.weights")
    if not isinstance(weights, dict):
        return None
    wrong = {k: weights.get(k) for k, w in expected.items()
             if not isinstance(weights.get(k), (int, float)) or not np.isclose(weights[k], w)}
    if wrong:
        return (f"{run.path.name}: env.yaml reward weights {wrong} differ from case {case}'s "
                f"{expected}")
    return None


def _statements(cases: dict) -> list[dict]:
    def check(text, ns, predicate, key="success_rate"):
        return tables.statement(cases, text, ns, predicate, key)

    every = list(CASES)
    return [
        check("case 19 has the highest success rate", every,
              lambda v: v[19] >= max(v.values())),
        check("case 23 has the second highest success rate", every,
              lambda v: sorted(v.values())[-2] <= v[23] and v[23] <= v[19]),
        check("case 12 succeeds less than cases 10 and 11", [10, 11, 12],
              lambda v: v[12] < min(v[10], v[11])),
        check("cases 13 and 14 succeed less than cases 10 and 11", [10, 11, 13, 14],
              lambda v: max(v[13], v[14]) < min(v[10], v[11])),
        check("cases 13 and 14 have a lower CoT than cases 10 and 11", [10, 11, 13, 14],
              lambda v: max(v[13], v[14]) < min(v[10], v[11]), "cot"),
    ]


def _plot(cases: dict, path: Path, label: str | None = None) -> None:
    """Three 3 x 9 grids (rows: viability weight; columns: CoT weight, then peak-force weight),
    each cell our mean with its case number; missing cells grey."""
    fig = figure(13, 7.5)
    axes = fig.subplots(3, 1)
    panels = (("success_rate", "success rate (%)", 100, "viridis", ".0f"),
              ("cot", "Cost of Transport", 1, "magma_r", ".2f"),
              ("force_excess_n", "mean contact force above 180 N (N)", 1, "magma_r", ".1f"))
    columns = [f"CoT {c}\nforce {f}" for c in LEVELS for f in LEVELS]
    for ax, (key, title, scale, cmap, spec) in zip(axes, panels):
        grid = np.full((3, 9), np.nan)
        for n, entry in cases.items():
            s = entry.get(key)
            if s is not None:
                grid[(n - 1) // 9, (n - 1) % 9] = s["mean"] * scale
        ax.set_facecolor("0.85")
        limits = {"vmin": 0, "vmax": 100} if key == "success_rate" else {}
        image = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, aspect="auto", **limits)
        fig.colorbar(image, ax=ax, fraction=0.02)
        for n in cases:
            i, j = (n - 1) // 9, (n - 1) % 9
            text = f"{n}\n" + ("missing" if np.isnan(grid[i, j]) else format(grid[i, j], spec))
            ax.text(j, i, text, ha="center", va="center", fontsize=7,
                    color="0.3" if np.isnan(grid[i, j]) else "black",
                    bbox=None if np.isnan(grid[i, j]) else
                    {"facecolor": "white", "alpha": 0.7, "linewidth": 0, "pad": 1})
        ax.set_xticks(range(9), columns, fontsize=7)
        ax.set_yticks(range(3), [f"viability {v}" for v in LEVELS], fontsize=7)
        ax.set_title(title, fontsize=9)
    fig.suptitle(labelled("Reward cases (paper Fig. 4): our runs, mean over seeds", label),
                 fontsize=10)
    fig.savefig(path, dpi=110)


def _row_line(c: dict) -> str:
    head = f"| {c['case']} | {c['viability']} | {c['cot_weight']} | {c['force_weight']} "
    paper = c["paper_success"]["text"]
    if c["status"] == "missing":
        return head + f"| – | missing | {paper} | – | – | – |"
    within = c["vs_paper"].get("within")
    return head + (f"| {len(c['seeds'])} | {fmt_stat(c['success_rate'], 100, '.1f')} "
                   f"| {paper} | {'' if within is None else fmt_bool(within)} "
                   f"| {fmt_stat(c['cot'])} | {fmt_stat(c['force_excess_n'], 1, '.1f')} |")


def _fields(n: int) -> dict:
    v, c, f = levels(n)
    return {"case": n, "name": CASES[n], "viability": v, "cot_weight": c, "force_weight": f}


TABLE = tables.SweepTable(
    name="reward-cases", module="reward_cases", about="Fig. 4 from a sweep's run folders",
    figure="Fig. 4", title="Reward cases (paper Fig. 4)",
    intro="Ours: mean ± std over seeds of each run's evaluation means (success = gaps crossed / "
          "gaps met; peak force = mean contact force above 180 N). Paper: what its text states.",
    rows_key="cases", names=CASES, paper=PAPER_SUCCESS, row_of=case_of, fields=_fields,
    statements=_statements, plot=_plot,
    header=("| case | viability | CoT | force | seeds | success % (ours) | success (paper) "
            "| consistent | CoT (ours) | force above 180 N (N, ours) |",
            "|---|---|---|---|---|---|---|---|---|---|"),
    row_line=_row_line,
    quick_variants=("19_viability-high_cot-low_force-low", "01_viability-low_cot-low_force-low"),
    run_warning=_weights_warning,
    missing_line=lambda missing: f"Missing (no finished run): {len(missing)} of 27 cases.")
EXPERIMENT = tables.experiment(TABLE)


def run(runs_dir, out_dir, label: str | None = None) -> dict:
    """results.json, results.md and reward_cases.png in out_dir from runs_dir's run folders
    (`label`: the stand-in label of untrained runs, dt_drake.experiments.common)."""
    return tables.run(TABLE, runs_dir, out_dir, label)


if __name__ == "__main__":
    tables.main(TABLE)
