"""Paper Table 1: CV of stride duration and length, and CoT, before and after the gait transition
of a gap-crossing policy over the gap series.

    dt-drake experiment table1 [--policy RUN] [--episodes N] [--quick] [--out DIR]

The policy (default models/policies/gap_crossing) is judged by `dt-drake evaluate` on the series
of 8 gaps of U[0.14, 0.20] m of paper Fig. 3 (Table 1 describes that figure's transition), 14
seeded episodes at 1 ms by default.  Each episode's Table 1 is evaluate's `table1`: split at the
first transition into pronk or bound (else the first transition, else where the feet reach the
gaps); "before" from 1 s (the start-up is not the run-up's gait) to the split, "after" up to the
next transition.  Ours are the means (± std) over the episodes that have a split; the paper's are
its Table 1 (0.38 -> 0.31, 0.44 -> 0.35, 0.84 -> 0.93, PyBullet, one policy).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from dt_drake.experiments import common as c
from dt_drake.experiments.experiment import ONE_POLICY, Experiment

NAME = "table1"
EPISODES = 14
NUM_GAPS = 8
LABELS = {"cv_stride_duration": "CV of stride duration", "cv_stride_length": "CV of stride length",
          "cot": "CoT"}


def run(out_dir, policy=None, settings: c.Settings | None = None) -> dict:
    """results.json, results.md and table1.png in out_dir."""
    from dt_drake.training.evaluate import PAPER_TABLE1, TABLE1_KEYS, table1_means

    settings = settings or c.Settings()
    with tempfile.TemporaryDirectory(prefix="dt_drake_table1_") as tmp:
        path, untrained = c.gap_policy(policy, settings, tmp, "table1")
        out = c.prepare_out(out_dir)
        changes = {"scenario.terrain.num_gaps": NUM_GAPS, "scenario.terrain.num_series": 1,
                   **c.gap_changes(untrained)}
        episodes = settings.n_episodes(EPISODES)
        time_step = settings.physics_step()
        ev = c.evaluate(path, settings, episodes, time_step, changes)
    s = ev["summary"]
    per_episode = []
    for e in ev["episodes"]:
        t1 = e.get("table1")
        per_episode.append({
            "seed": e["seed"], "gaps_crossed": e.get("gaps_crossed"),
            "gaps_total": e.get("gaps_total"), "termination_reason": e.get("termination_reason"),
            "fall_time_s": e.get("fall_time_s"), "fall_cause": e.get("fall_cause"),
            "run_up_gait": e.get("run_up_gait"), "gaps_gait": e.get("gaps_gait"),
            "transitions": [{k: tr[k] for k in ("time", "from", "to", "segment")}
                            for tr in e.get("transitions") or []],
            "table1": t1})
    with_split = [p for p in per_episode if p["table1"]]
    # Every split (at a transition, else where the gaps begin), each named in split_by.
    means = table1_means([p["table1"] for p in with_split])
    rows = {}
    for side in ("before", "after"):
        rows[side] = {}
        for key in TABLE1_KEYS:
            ours = means[side][key]
            paper = PAPER_TABLE1[side][key]
            rows[side][key] = {"ours": ours, "paper": paper,
                               "delta": None if ours is None else ours["mean"] - paper}
    statements = []
    for key, paper_says in (("cv_stride_duration", "decreases"), ("cv_stride_length", "decreases"),
                            ("cot", "increases")):
        b, a = rows["before"][key]["ours"], rows["after"][key]["ours"]
        holds = None if b is None or a is None else (
            a["mean"] < b["mean"] if paper_says == "decreases" else a["mean"] > b["mean"])
        statements.append({"statement": f"{LABELS[key]} {paper_says} after the transition "
                                        f"(paper: {PAPER_TABLE1['before'][key]} -> "
                                        f"{PAPER_TABLE1['after'][key]})", "holds": holds})
    split_by = {}
    for p in with_split:
        t1 = p["table1"]
        kind = t1["split_by"]
        if kind == "transition":
            into = next((tr["to"] for tr in p["transitions"]
                         if abs(tr["time"] - t1["split_s"]) < 1e-9), None)
            kind = f"transition to {into}" if into else kind
        split_by[kind] = split_by.get(kind, 0) + 1
    result = {
        "experiment": NAME, "paper": "Table 1 (with Fig. 3: 8 gaps of U[0.14, 0.20] m, PyBullet)",
        "policy": c.policy_note(path, untrained), "quick": settings.quick,
        **c.stand_in_note(c.stand_in_label(settings.quick, untrained)),
        "physics_step_s": time_step, "episodes": episodes, "seeds": ev["seeds"],
        "overrides": [*settings.episode_overrides(), *c.as_overrides(changes)],
        "table1": rows, "episodes_with_split": len(with_split), "split_by": split_by,
        "statements": statements,
        "gaps_crossed": s["gaps_crossed"], "gaps_total": s["gaps_total"],
        "success_rate": s["success_rate"], "falls": s["falls"],
        "trot_then_pronk_or_bound": s["trot_then_pronk_or_bound"],
        "stride_labels": s["stride_labels"], "per_episode": per_episode,
        "figures": ["table1.png"],
    }
    c.write_json(out / "results.json", result)
    _plot(result, out / "table1.png")
    (out / "results.md").write_text(_markdown(result))
    return result


def _plot(result: dict, path: Path) -> None:
    from dt_drake.training.evaluate import TABLE1_KEYS

    fig = c.figure(11, 3.6)
    axes = fig.subplots(1, 3)
    for ax, key in zip(axes, TABLE1_KEYS):
        for i, side in enumerate(("before", "after")):
            ours = result["table1"][side][key]["ours"]
            if ours is not None:
                ax.bar(i, ours["mean"], yerr=ours["std"] if ours["n"] > 1 else None,
                       color=("tab:blue", "tab:red")[i], alpha=0.7, capsize=3,
                       label="ours (mean ± std)" if i == 0 else None)
            else:
                ax.text(i, 0, "no split", ha="center", va="bottom", fontsize=8, color="0.4")
            ax.plot(i, result["table1"][side][key]["paper"], "kx", ms=10, mew=2,
                    label="paper Table 1" if i == 0 else None)
        for p in result["per_episode"]:  # each episode's before -> after
            t1 = p["table1"]
            if t1 and t1["before"][key] is not None and t1["after"][key] is not None:
                ax.plot([0, 1], [t1["before"][key], t1["after"][key]], "o-", color="0.5",
                        lw=0.6, ms=3, alpha=0.7)
        ax.set_xticks([0, 1], ["before", "after"])
        ax.set_title(LABELS[key], fontsize=10)
    axes[0].legend(fontsize=7, loc="best")
    n = result["episodes_with_split"]
    fig.suptitle(c.labelled(f"Table 1: before / after the gait transition ({n} of "
                            f"{result['episodes']} episodes with a split; grey: each episode)",
                            result["stand_in_label"]), fontsize=10)
    fig.savefig(path, dpi=c.DPI)


def _markdown(result: dict) -> str:
    from dt_drake.training.evaluate import TABLE1_KEYS, gait_text

    lines = ["# Table 1: before and after the gait transition", ""]
    lines += c.quick_note(result["policy"], c.Settings(quick=result["quick"]))
    lines += [f"Policy `{result['policy']['path']}`, {result['episodes']} seeded episodes "
              f"(seeds {result['seeds'][0]}-{result['seeds'][1]}) at "
              f"{result['physics_step_s'] * 1e3:g} ms physics, overrides "
              f"`{' '.join(result['overrides'])}`. Ours: mean ± std over the "
              f"{result['episodes_with_split']} episode(s) with a split "
              f"({', '.join(f'{k}: {v}' for k, v in result['split_by'].items()) or 'none'}); "
              "the paper's: its Table 1 (PyBullet).", ""]
    rows = []
    for side in ("before", "after"):
        for key in TABLE1_KEYS:
            r = result["table1"][side][key]
            delta = "–" if r["delta"] is None else format(r["delta"], "+.2f")
            rows.append([f"{side} the transition", LABELS[key], c.fmt(r["ours"]),
                         format(r["paper"], ".2f"), delta])
    lines += c.md_table(["", "quantity", "ours", "paper", "ours − paper"], rows)
    lines += ["", "The paper's statements on our numbers:", ""]
    lines += [f"- {s['statement']}: {_yes(s['holds'])}" for s in result["statements"]]
    rate = result["success_rate"]
    lines += ["", f"Gaps crossed {result['gaps_crossed']} / {result['gaps_total']} "
              f"(success {c.fmt(rate, '.0f', 100)} %), falls {result['falls']}; trot on the "
              "run-up and pronk or bound over the gaps in "
              + ("–" if result["trot_then_pronk_or_bound"] is None
                 else f"{result['trot_then_pronk_or_bound']:.0%}") + " of the episodes.", "",
              "![Table 1](table1.png)", ""]
    rows = []
    for p in result["per_episode"]:
        t1 = p["table1"]
        cells = [str(p["seed"]), f"{p['gaps_crossed']}/{p['gaps_total']}",
                 str(p["termination_reason"]),
                 f"{gait_text(p['run_up_gait'])} / {gait_text(p['gaps_gait'])}",
                 ", ".join(f"{tr['from']}->{tr['to']} at {tr['time']:.2f} s ({tr['segment']})"
                           for tr in p["transitions"]) or "none"]
        for key in TABLE1_KEYS:
            cells.append("–" if not t1 else
                         f"{c.fmt(t1['before'][key])} -> {c.fmt(t1['after'][key])}")
        rows.append(cells)
    lines += ["Per episode:", ""]
    lines += c.md_table(["seed", "gaps", "end", "gait run-up / gaps", "transitions",
                         *[LABELS[k] for k in TABLE1_KEYS]], rows)
    return "\n".join(lines) + "\n"


def _yes(value) -> str:
    return {True: "yes", False: "no", None: "cannot tell (no split)"}[value]


def summary(r: dict, request) -> list[str]:
    t = r["table1"]
    cells = []
    for key in ("cv_stride_duration", "cv_stride_length", "cot"):
        b, a = t["before"][key]["ours"], t["after"][key]["ours"]
        cells.append(f"{key} {c.fmt(b)} -> {c.fmt(a)} (paper {t['before'][key]['paper']} "
                     f"-> {t['after'][key]['paper']})")
    return [f"table1: {r['episodes_with_split']} of {r['episodes']} episodes with a split "
            f"({', '.join(f'{k}: {v}' for k, v in r['split_by'].items()) or 'none'}); "
            + "; ".join(cells)]


EXPERIMENT = Experiment(
    NAME, "Table 1: CV of stride duration / length and CoT before and after the gait "
    "transition of a gap policy over 8 gaps",
    lambda q: run(q.out, q.policy, q.settings), summary,
    takes=frozenset({"policy", "episodes", "time_step", "workers"}), once=ONE_POLICY)

__all__ = ["run", "summary", "EXPERIMENT", "NAME", "EPISODES", "NUM_GAPS"]
