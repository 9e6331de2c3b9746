"""Paper Fig. 3 (one episode over 8 gaps) and the gap-crossing success over the three test sets.

    dt-drake experiment gap-crossing [--policy RUN] [--episodes N] [--quick] [--out DIR]

The policy (default models/policies/gap_crossing) is judged by `dt-drake evaluate` on

* the 4-gap set (the env's terrain: 4 gaps of U[0.14, 0.20] m; paper Fig. 5, 14 attempts),
* the 8-gap set (`scenario.terrain.num_gaps=8`; paper Fig. 3),
* the 6+6 set (`num_gaps=6, num_series=2`: two series of 6 gaps 2 m apart; paper Fig. 4, 200
  attempts of 12 gaps in Isaac Gym),

14 seeded episodes each at 1 ms by default.  The first episode of the 8-gap set is Fig. 3: its
signals (fig3_episode.npz, the keys of `evaluate --log`) drawn by dt_drake.analysis.plots.plot_run
into fig3/ (footfall.png = Fig. 3c, base.png = 3d with the time over each gap shaded,
contact_forces.png = 3e, drive.png = the supraspinal drive of Supplementary Fig. S.4, cpg.png,
dcm_offset.png) plus course.png (3b: base and feet in the XZ plane over the terrain).

Success = gaps crossed / gaps met, over episodes (mean ± std) and pooled.  The paper states no
success number for the 4-gap or 8-gap set; for the 6+6 set its best reward case (19) crossed 100 %
of 2400 gaps, but with a height-map observation in Isaac Gym, not this policy's setting.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from dt_drake.experiments import common as c
from dt_drake.experiments.experiment import ONE_POLICY, Experiment

NAME = "gap-crossing"
EPISODES = 14
TEST_SETS = {  # evaluate's typed `changes`
    "4 gaps": {"scenario.terrain.num_gaps": 4, "scenario.terrain.num_series": 1},
    "8 gaps": {"scenario.terrain.num_gaps": 8, "scenario.terrain.num_series": 1},
    "6+6 gaps": {"scenario.terrain.num_gaps": 6, "scenario.terrain.num_series": 2},
}
FIG3_SET = "8 gaps"
PAPER_SUCCESS = {
    "4 gaps": {"text": "not stated (Fig. 5 case 1 among the highest; 14 attempts)", "value": None},
    "8 gaps": {"text": "not stated (Fig. 3 shows one episode crossing all 8)", "value": None},
    "6+6 gaps": {"text": "100 % over 2400 gaps (Fig. 4 case 19; Isaac Gym, height-map "
                         "observation)", "value": 1.0},
}
PAPER_FIG3 = {
    "gaps_crossed": "8 of 8",
    "gaits": "trot before the gaps, pronk over them (all feet in phase)",
    "speed": "v_des 1 m/s; the policy speeds up to 1.5 m/s over the gaps",
    "peak_force": "contact peak forces increase after the trot-pronk transition",
}


def run(out_dir, policy=None, settings: c.Settings | None = None) -> dict:
    """results.json, results.md, success.png and fig3/ in out_dir."""
    settings = settings or c.Settings()
    episodes = settings.n_episodes(EPISODES)
    time_step = settings.physics_step()
    sets = {}
    with tempfile.TemporaryDirectory(prefix="dt_drake_gaps_") as tmp:
        path, untrained = c.gap_policy(policy, settings, tmp, NAME)
        out = c.prepare_out(out_dir)
        terrain = c.gap_changes(untrained)
        log = out / "fig3_episode.npz"
        for name, changes in TEST_SETS.items():
            ev = c.evaluate(path, settings, episodes, time_step, {**changes, **terrain},
                            log=log if name == FIG3_SET else None)
            sets[name] = _set_entry(name, ev, [*settings.episode_overrides(),
                                               *c.as_overrides({**changes, **terrain})])
            if name == FIG3_SET:
                first = ev["episodes"][0]
    with np.load(log) as z:
        logs = {k: z[k] for k in z.files}
    gaps = [tuple(g) for g in np.asarray(logs["gaps"]).reshape(-1, 2)]
    label = c.stand_in_label(settings.quick, untrained)
    plots = c.episode_plots(logs, out / "fig3", gaps, f"{FIG3_SET}, seed {first['seed']}", label)
    result = {
        "experiment": NAME, "paper": "Fig. 3 (8 gaps) and the test sets of Figs. 3-5",
        "policy": c.policy_note(path, untrained), "quick": settings.quick,
        **c.stand_in_note(label),
        "physics_step_s": time_step, "episodes_per_set": episodes,
        "test_sets": sets, "fig3": {**_fig3_entry(first, logs, gaps), "plots": plots,
                                    "log": "fig3_episode.npz", "paper": PAPER_FIG3},
        "figures": ["success.png", *[f"fig3/{n}" for n in plots["names"]]],
    }
    c.write_json(out / "results.json", result)
    _plot(result, out / "success.png")
    (out / "results.md").write_text(_markdown(result))
    return result


def _set_entry(name: str, ev: dict, overrides: list[str]) -> dict:
    s = ev["summary"]
    return {
        "overrides": overrides, "seeds": ev["seeds"], "episodes": s["episodes"],
        "gaps_crossed": s["gaps_crossed"], "gaps_total": s["gaps_total"],
        "success_rate": s["success_rate"], "success_rate_pooled": s["success_rate_pooled"],
        "falls": s["falls"], "mean_forward_speed_mps": s["mean_forward_speed_mps"],
        "cot": s["cot"], "peak_force_n": s["peak_force_n"],
        "trot_then_pronk_or_bound": s["trot_then_pronk_or_bound"],
        "stride_labels": s["stride_labels"],
        "per_episode": [{"seed": e["seed"], "gaps_crossed": e.get("gaps_crossed"),
                         "gaps_total": e.get("gaps_total"),
                         "success_rate": e.get("success_rate"),
                         "termination_reason": e.get("termination_reason"),
                         "fall_time_s": e.get("fall_time_s"), "fall_cause": e.get("fall_cause"),
                         "run_up_gait": e.get("run_up_gait"), "gaps_gait": e.get("gaps_gait")}
                        for e in ev["episodes"]],
        "paper_success": PAPER_SUCCESS[name],
    }


def segment_speeds(logs: dict, gaps) -> dict:
    """Speeds of one logged episode by course segment (dt_drake.training.evaluate.segment_of):
    mean forward speed (dx / dt) on the run-up after the start-up (from SETTLE_S) and over the
    gap series, and the peak forward velocity over the gap series."""
    from dt_drake.core import robot_state
    from dt_drake.training.evaluate import SETTLE_S, segment_of

    t = np.asarray(logs["t"], dtype=float)
    x = np.asarray(logs["robot_state"], dtype=float)
    bx, vx = x[:, robot_state.POS][:, 0], x[:, robot_state.LIN_VEL][:, 0]
    seg = np.array([segment_of(v, gaps) for v in bx])

    def mean_speed(mask):
        idx = np.flatnonzero(mask)
        if len(idx) < 2 or t[idx[-1]] <= t[idx[0]]:
            return None
        return float((bx[idx[-1]] - bx[idx[0]]) / (t[idx[-1]] - t[idx[0]]))

    over = seg == "gaps"
    return {"run_up_mean_speed_mps": mean_speed((seg == "run_up") & (t >= SETTLE_S)),
            "gaps_mean_speed_mps": mean_speed(over),
            "gaps_peak_speed_mps": float(vx[over].max()) if over.any() else None,
            "peak_speed_mps": float(vx.max()) if len(vx) else None}


def _fig3_entry(episode: dict, logs: dict, gaps) -> dict:
    keys = ("seed", "gaps_crossed", "gaps_total", "success_rate", "termination_reason",
            "fall_time_s", "fall_cause", "mean_forward_speed_mps", "cot", "peak_force_n",
            "run_up_gait", "gaps_gait", "duration_s", "distance_m")
    entry = {k: episode.get(k) for k in keys}
    entry["gaps"] = [list(g) for g in gaps]
    entry["transitions"] = episode.get("transitions") or []
    entry["table1"] = episode.get("table1")
    entry.update(segment_speeds(logs, gaps))
    return entry


def _plot(result: dict, path: Path) -> None:
    names = list(result["test_sets"])
    fig = c.figure(6.5, 3.6)
    ax = fig.subplots()
    for i, name in enumerate(names):
        s = result["test_sets"][name]
        rate = s["success_rate"]
        if rate is None:
            ax.text(i, 1, "no gaps", ha="center", fontsize=8)
            continue
        bars = ax.bar(i, 100 * rate["mean"], yerr=100 * rate["std"], capsize=3,
                      color="tab:blue", alpha=0.8)
        ax.bar_label(bars, labels=[f"{s['gaps_crossed']}/{s['gaps_total']}"], fontsize=7,
                     padding=2)
        paper = result["test_sets"][name]["paper_success"]["value"]
        if paper is not None:
            ax.plot(i, 100 * paper, "rx", ms=9, mew=2,
                    label="paper (Isaac Gym, height map)" if name == "6+6 gaps" else "paper")
    ax.set_xticks(range(len(names)), names)
    ax.set_ylim(0, 110)
    ax.set_ylabel("gaps crossed (%)")
    ax.set_title(c.labelled(f"gap-crossing success, {result['episodes_per_set']} episodes a set "
                            "(mean ± std over episodes; label: crossed / met)",
                            result["stand_in_label"]), fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="lower right")
    fig.savefig(path, dpi=c.DPI)


def _markdown(result: dict) -> str:
    from dt_drake.training.evaluate import gait_text

    lines = ["# Gap crossing: Fig. 3 and the test sets", ""]
    lines += c.quick_note(result["policy"], c.Settings(quick=result["quick"]))
    lines += [f"Policy `{result['policy']['path']}`, {result['episodes_per_set']} seeded "
              f"episodes a set at {result['physics_step_s'] * 1e3:g} ms physics.", ""]
    rows = []
    for name, s in result["test_sets"].items():
        rows.append([name, f"`{' '.join(s['overrides'])}`", str(s["episodes"]),
                     f"{s['gaps_crossed']} / {s['gaps_total']}",
                     c.fmt(s["success_rate"], ".1f", 100), str(s["falls"]),
                     c.fmt(s["mean_forward_speed_mps"]),
                     "–" if s["trot_then_pronk_or_bound"] is None
                     else f"{s['trot_then_pronk_or_bound']:.0%}",
                     s["paper_success"]["text"]])
    lines += c.md_table(["test set", "overrides", "episodes", "gaps crossed / met",
                         "success % (ours)", "falls", "speed (m/s)",
                         "trot -> pronk/bound", "success (paper)"], rows)
    f3 = result["fig3"]
    paper = f3["paper"]
    transitions = ", ".join(f"{tr['from']} -> {tr['to']} at {tr['time']:.2f} s "
                            f"(x {tr['base_x']:.2f} m, {tr['segment']})"
                            for tr in f3["transitions"]) or "none"
    lines += ["", "![success](success.png)", "",
              f"## Fig. 3: one episode over 8 gaps (seed {f3['seed']})", ""]
    lines += c.md_table(["", "ours", "paper (Fig. 3)"], [
        ["gaps crossed", f"{f3['gaps_crossed']} of {f3['gaps_total']} "
                         f"({f3['termination_reason']})", paper["gaps_crossed"]],
        ["gait on the run-up / over the gaps",
         f"{gait_text(f3['run_up_gait'])} / {gait_text(f3['gaps_gait'])}",
         paper["gaits"]],
        ["transitions", transitions, "trot -> pronk at the gaps"],
        ["speed (m/s): run-up mean / over-gaps mean / over-gaps peak",
         f"{c.fmt(f3['run_up_mean_speed_mps'])} / {c.fmt(f3['gaps_mean_speed_mps'])} / "
         f"{c.fmt(f3['gaps_peak_speed_mps'])}", paper["speed"]],
        ["peak contact force (N)", c.fmt(f3["peak_force_n"], ".0f"), paper["peak_force"]],
    ])
    lines += ["", "Panels (signals in `fig3_episode.npz`):", ""]
    captions = {"course.png": "3b: base and feet in the XZ plane",
                "footfall.png": "3c: foot contacts and each stride's gait",
                "base.png": "3d: forward speed (time over a gap shaded) and height",
                "contact_forces.png": "3e: normal contact forces",
                "drive.png": "the supraspinal drive (mu, omega, x_off per leg)",
                "cpg.png": "oscillator amplitudes and phases",
                "dcm_offset.png": "DCM offset"}
    for name in f3["plots"]["names"]:
        lines += [f"- {captions.get(name, name)}: ![{name}](fig3/{name})"]
    for name, why in f3["plots"]["skipped"].items():
        lines += [f"- {name} not drawn: {why}"]
    return "\n".join(lines) + "\n"


def summary(r: dict, request) -> list[str]:
    from dt_drake.training.evaluate import gait_text

    lines = [f"{name}: gaps crossed {s['gaps_crossed']} / {s['gaps_total']} "
             f"(success {c.fmt(s['success_rate'], '.1f', 100)} %), falls {s['falls']}"
             for name, s in r["test_sets"].items()]
    f3 = r["fig3"]
    return lines + [f"Fig. 3 episode (seed {f3['seed']}): {f3['gaps_crossed']} / "
                    f"{f3['gaps_total']} gaps, gait {gait_text(f3['run_up_gait'])} -> "
                    f"{gait_text(f3['gaps_gait'])} over the gaps, {len(r['figures']) - 1} "
                    f"panels in {request.out / 'fig3'}"]


EXPERIMENT = Experiment(
    NAME, "Fig. 3 (one episode over 8 gaps) and the success over the 4-gap, 8-gap and 6+6 "
    "test sets", lambda q: run(q.out, q.policy, q.settings), summary,
    takes=frozenset({"policy", "episodes", "time_step", "workers"}), once=ONE_POLICY)
