"""Paper Fig. 5: the 13 observation / coupling cases of gap crossing, from a sweep's run folders.

    from dt_drake.experiments import observation_cases
    observation_cases.run("runs/observation_cases", "runs/observation_cases/results")
    python -m dt_drake.experiments.observation_cases RUNS_DIR OUT_DIR

A run folder `<NN>_<anything>_seed<k>` (NN = the case number, as the configs of
training/configs/observation_cases/ and training/sweeps/observation_cases.yaml name them) counts for
case NN.  Per case: success rate (gaps crossed / gaps met), lateral DCM offset, CoT, peak contact
force, body angular velocity and the CVs of stride duration and length, each the mean (and std)
over the seeds of every run's eval.json means.  Cases with no finished run are listed as missing.

The paper's numbers are those its text states (Results, "The Role of Sensory Features and
Oscillator Couplings"); the rest of Fig. 5 is a plot whose values the text does not give.
"""

from pathlib import Path

from dt_drake.experiments import tables
from dt_drake.experiments.common import labelled
from dt_drake.experiments.run_folders import (bar_panel, case_number, claim, env_value, figure,
                                              fmt_stat)

CASES = {
    1: ("01_all_feet_distances", "blind + distances of all feet to the gap"),
    2: ("02_front_feet_distances", "blind + front feet distances"),
    3: ("03_lidar", "blind + LiDAR"),
    4: ("04_no_contact_booleans", "case 1 without foot contact booleans"),
    5: ("05_no_proprioception", "case 1 without proprioception"),
    6: ("06_no_front_feet_distances", "blind + rear feet distances only"),
    7: ("07_no_vestibular", "case 1 without vestibular (IMU)"),
    8: ("08_base_distance", "blind + base distance to the gap"),
    9: ("09_penetration_only", "blind + feet-in-gap flags"),
    10: ("10_no_gap_information", "blind only"),
    11: ("11_walk_coupling", "case 1 + walk coupling"),
    12: ("12_trot_coupling", "case 1 + trot coupling"),
    13: ("13_bound_coupling", "case 1 + bound coupling"),
}
COUPLED_GAIT = {11: "walk", 12: "trot", 13: "bound"}

# What the text says about each case's success rate (no number where it gives none).
PAPER_SUCCESS = {
    1: claim("highest, with 2 and 3 (value not in text)"),
    2: claim("highest, with 1 and 3 (value not in text)"),
    3: claim("highest, with 1 and 2 (value not in text)"),
    4: claim("about 20 % lower (removing contact booleans)"),
    5: claim("about 20 % lower (removing proprioception)"),
    6: claim("50 % reduction"),
    7: claim("16 %", 0.16, 0.16),
    8: claim("23 %", 0.23, 0.23),
    9: claim("lowest, with 10"),
    10: claim("lowest, with 9"),
    11: claim("48 %", 0.48, 0.48),
    12: claim("13 %", 0.13, 0.13),
    13: claim("25 %", 0.25, 0.25),
}

def case_of(variant: str) -> int | None:
    number = case_number(variant)
    return number if number in CASES else None


def _statements(cases: dict) -> list[dict]:
    """The text's qualitative statements, checked on our means (None: a case is missing)."""

    def check(text, ns, predicate, key):
        return tables.statement(cases, text, ns, predicate, key)

    everything = list(CASES)
    others = [n for n in everything if n not in (1, 2, 3)]
    return [
        check("cases 1, 2, 3 have the highest success rates", everything,
              lambda v: min(v[1], v[2], v[3]) >= max(v[n] for n in others), "success_rate"),
        check("cases 9 and 10 have the lowest success rates", everything,
              lambda v: max(v[9], v[10]) <= min(v[n] for n in everything if n not in (9, 10)),
              "success_rate"),
        check("coupling (cases 11-13) lowers the success rate below case 1", [1, 11, 12, 13],
              lambda v: max(v[11], v[12], v[13]) < v[1], "success_rate"),
        check("of cases 1-3, cases 1 and 2 have the lower CoT", [1, 2, 3],
              lambda v: max(v[1], v[2]) < v[3], "cot"),
        check("cases 1 and 2 have the lowest lateral DCM offsets", everything,
              lambda v: max(v[1], v[2]) <= min(v[n] for n in everything if n not in (1, 2)),
              "mean_abs_dcm_offset_y"),
    ]


def _gait_warning(run, n: int) -> str | None:
    """A run whose env.yaml couples another gait than its case's."""
    want = COUPLED_GAIT.get(n, "none")
    gait = env_value(run, "scenario.cpg.gait")
    if gait is not None and gait != want:
        return f"{run.path.name}: env.yaml has cpg.gait {gait!r}, case {n} expects {want!r}"
    return None


def _plot(cases: dict, path: Path, label: str | None = None) -> None:
    fig = figure(12, 7)
    axes = fig.subplots(2, 2)
    labels = [str(n) for n in cases]
    paper = [c["paper_success"]["min"] if c["paper_success"]["min"] == c["paper_success"]["max"]
             else None for c in cases.values()]
    bar_panel(axes[0, 0], labels, [c.get("success_rate") for c in cases.values()],
              "success rate (gaps crossed / met)", "%", 100, paper=paper, ylim=(0, 105))
    bar_panel(axes[0, 1], labels, [c.get("mean_abs_dcm_offset_y") for c in cases.values()],
              "lateral DCM offset |y|", "m", color="tab:purple")
    bar_panel(axes[1, 0], labels, [c.get("cot") for c in cases.values()], "Cost of Transport", "-",
              color="tab:green")
    bar_panel(axes[1, 1], labels, [c.get("peak_force_n") for c in cases.values()],
              "peak contact force", "N", color="tab:orange")
    for ax in axes[1]:
        ax.set_xlabel("case (Fig. 5)", fontsize=8)
    fig.suptitle(labelled("Observation cases (paper Fig. 5): our runs, mean ± std over seeds",
                          label), fontsize=10)
    fig.savefig(path, dpi=110)


def _row_line(c: dict) -> str:
    paper = c["paper_success"]["text"]
    if c["status"] == "missing":
        return (f"| {c['case']} | {c['description']} | – | missing | {paper} "
                "| – | – | – | – | – |")
    delta = c["vs_paper"].get("delta")
    return (f"| {c['case']} | {c['description']} | {len(c['seeds'])} "
            f"| {fmt_stat(c['success_rate'], 100, '.1f')} | {paper} "
            f"| {'' if delta is None else format(100 * delta, '+.1f')} "
            f"| {fmt_stat(c['mean_abs_dcm_offset_y'], 1, '.3f')} | {fmt_stat(c['cot'])} "
            f"| {fmt_stat(c['peak_force_n'], 1, '.0f')} "
            f"| {fmt_stat(c['mean_angular_velocity'])} |")


TABLE = tables.SweepTable(
    name="observation-cases", module="observation_cases",
    about="Fig. 5 from a sweep's run folders", figure="Fig. 5",
    title="Observation cases (paper Fig. 5)",
    intro="Ours: mean ± std over seeds of each run's evaluation means (success = gaps crossed / "
          "gaps met); the paper's numbers are the ones its text states (the figure's other "
          "values are not in the text).",
    rows_key="cases", names={n: name for n, (name, _) in CASES.items()}, paper=PAPER_SUCCESS,
    row_of=case_of,
    fields=lambda n: {"case": n, "name": CASES[n][0], "description": CASES[n][1]},
    statements=_statements, plot=_plot,
    header=("| case | observation | seeds | success % (ours) | success (paper) "
            "| ours − paper (pp) | DCM offset y (m) | CoT | peak force (N) "
            "| angular velocity (rad/s) |", "|---|---|---|---|---|---|---|---|---|---|"),
    row_line=_row_line, quick_variants=("01_all_feet_distances", "10_no_gap_information"),
    run_warning=_gait_warning)
EXPERIMENT = tables.experiment(TABLE)


def run(runs_dir, out_dir, label: str | None = None) -> dict:
    """results.json, results.md and observation_cases.png in out_dir from runs_dir's run folders
    (`label`: the stand-in label of untrained runs, dt_drake.experiments.common)."""
    return tables.run(TABLE, runs_dir, out_dir, label)


if __name__ == "__main__":
    tables.main(TABLE)
