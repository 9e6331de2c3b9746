"""The markdown of `dt-drake experiment transition`: results.md, and the document
(docs/results/transition.md) that is the same page with its links rebased and how to remake it."""

from __future__ import annotations

from dt_drake.experiments import common as c
from dt_drake.experiments import transition_verdict as v

SEGMENT_NAMES = {"run_up": "run-up", "gaps": "gaps", "after": "after"}
TABLE1_NAMES = {"cv_stride_duration": "CV of stride duration",
                "cv_stride_length": "CV of stride length", "cot": "CoT"}
# A gait share below this is left out of a cell (the cell says how much was left out).
SHOWN_SHARE = 0.05
# A run's paused time under this (s) is not stated apart from its wall time.
SHOWN_PAUSE_S = 180.0


def markdown(result: dict, base: str, document: bool = False) -> str:
    """The page; `base` prefixes every figure path (the output folder seen from the page)."""
    lines = ["# Does the trot -> pronk transition emerge? (issue 34)", ""]
    if document:
        lines += [f"This page is generated from the runs as they are: `{result['command']}` "
                  "judges them anew and rewrites it with its figures. Step 2 (the paper's "
                  "recipe to 3.5e7 samples) is `gap_official_none`; `--checkpoints` "
                  "judges its kept/ checkpoints, and runs kept elsewhere join with "
                  "`--runs NAME=FOLDER ...` (every run to judge named).", ""]
    if result["stand_in"]:
        lines += [f"**{result['stand_in_label']}**: untrained PPO stand-ins (0 samples) judged "
                  f"on {result['episodes']} short episode(s) at "
                  f"{result['physics_step_s'] * 1e3:g} ms on gaps of U[0.02, 0.04] m: these "
                  "numbers test the pipeline, they say nothing about the paper's results.", ""]
    lines += [f"**{result['verdict']['line']}**", ""]
    lines += [f"- {p['statement']}" for p in v.premises(result["verdict"])]
    lines += [f"- {p['statement']}" for p in result["verdict"]["plateau"].values()]
    lines += ["", f"The rules: {v.RULE_TEXT}. Only an uncoupled policy can show an emerging "
              "transition (a coupled one's gait is imposed); the verdict is \"reproduced\" when "
              "one transitions on the paper's geometry (a), \"reproduced in the authors' setting "
              "only\" when only on (b), else \"not reproduced at this budget\".", ""]
    lines += short_of_plan(result)
    lines += _what(result) + _runs(result) + _success(result)
    lines += _gaits(result) + _oscillator_gaits(result) + _table1(result)
    lines += _figures(result, base)
    if result["not_judged"]:
        lines += ["## Not judged", ""]
        lines += [f"- `{a['run']}` ({a['setting']}, coupling {a['coupling']}, `{a['folder']}`): "
                  f"{a['why']}" for a in result["not_judged"]]
        lines += [""]
    return "\n".join(lines).rstrip() + "\n"


def short_of_plan(result: dict) -> list[str]:
    """The lines for the runs whose newest judged policy is short of their planned samples:
    those on a plateau may stop there (the rule), the others are still early."""
    plateaus = result["verdict"]["plateau"]
    groups = {True: [], False: []}  # on a plateau or not -> "`run` at n of m planned samples"
    for e in result["runs"]:
        j, planned = e["judged"][-1], e["planned_samples"]
        if planned and j["samples"] < planned:
            groups[plateaus.get(e["run"], {}).get("outcome") == "plateau"].append(
                f"`{e['run']}` at {j['samples']:,} of {planned:,} planned samples "
                f"({j['samples'] / planned:.0%})")
    lines = []
    if groups[True]:
        lines += ["On a plateau, so they may stop short of their plan (the rule above): "
                  + ", ".join(groups[True]) + ".", ""]
    if groups[False]:
        lines += ["Early runs, judged before the end of their training: "
                  + ", ".join(groups[False])
                  + ". Their numbers say where they stand, not where they end.", ""]
    return lines


def _what(result: dict) -> list[str]:
    a, b = result["seeds"]
    every = result["checkpoints_every"]
    return ["## How the runs are judged", "",
            f"- Runs: {result['source']}.",
            "- Judged: each run's newest policy"
            + (f" and its checkpoints nearest every multiple of {every:,} samples" if every
               else "")
            + f", with the mean action at {result['physics_step_s'] * 1e3:g} ms physics on the "
            "run's own env (friction, run-up and course width as it trained), "
            f"{result['episodes']} seeded episodes per course, seeds {a}-{b} (no training or "
            "checkpoint choice used them).",
            "- (a) the paper's PyBullet geometry (Methods, \"Gap crossing\"): a course of 4 and "
            "one of 8 gaps of U[0.14, 0.20] m between 0.14 m platforms. The criterion's "
            "transition rate is the 4-gap course's; the gait shares, Table 1 and the figures "
            "are the 8-gap course's.",
            "- (b) the authors' Isaac terrain: the run's own course (its env.yaml); \"4 gaps\" "
            "and \"8 gaps\" are the first 4 and 8 gaps of it, \"all gaps\" all of them.",
            "- Success is gaps crossed / gaps met: the mean ± std over episodes, and pooled "
            "(crossed / met). The transition rate is the share of episodes that trot on the "
            "run-up and pronk or bound over the gaps (each segment's most frequent stride "
            "label).", ""]


def _runs(result: dict) -> list[str]:
    rows = []
    for e in result["runs"]:
        samples = ", ".join(f"{j['samples']:,}" for j in e["judged"])
        if e["planned_samples"]:
            samples += f" (of {e['planned_samples']:,} planned)"
        wall, idle = e["judged"][-1]["wall_s"], e["judged"][-1].get("idle_s") or 0.0
        step = e["trained_physics_step_s"]
        steps = (f"{step * 1e3:g} ms" if step else "–") + (
            f" (workers {', '.join(f'{h * 1e3:g}' for h in e['worker_time_steps'])} ms)"
            if e["worker_time_steps"] else "")
        rows.append([f"`{e['run']}`", e["setting"], v.coupling_label(e), samples,
                     "–" if wall is None else f"{wall / 3600:.1f} h" + (
                         f" ({(wall - idle) / 3600:.1f} h training, {idle / 3600:.1f} h paused)"
                         if idle >= SHOWN_PAUSE_S else ""),
                     f"{steps} / {result['physics_step_s'] * 1e3:g} ms",
                     f"{e['train_seed'] if e['train_seed'] is not None else '–'} / "
                     f"{result['seeds'][0]}-{result['seeds'][1]}",
                     _value(e["friction"]), _value(e["run_up_m"], " m")])
    if not rows:
        return []
    return ["## The runs", ""] + c.md_table(
        ["run", "setting", "coupling", "samples judged", "training wall time",
         "physics step trained / judged", "seed trained / judged", "friction", "run-up"],
        rows) + [""]


def _success(result: dict) -> list[str]:
    rows = []
    names = [n for n in ("4 gaps", "8 gaps", "all gaps")  # "all gaps" on (b) only
             if any(n in j["success"] for e in result["runs"] for j in e["judged"])]
    for e in result["runs"]:
        for j in e["judged"]:
            cells = [f"`{e['run']}`", f"{j['samples']:,}"]
            for row in names:
                s = j["success"].get(row)
                cells += ["–", "–"] if s is None else [
                    c.fmt(s["rate"], ".2f"), f"{s['crossed']} / {s['met']}"]
            cells.append(", ".join(f"{k['falls']} of {k['episodes']} ({name})"
                                   for name, k in j["courses"].items()))
            cells.append(_rate(j["transition_rate"]))
            training = j.get("training") or {}
            cells.append("–" if training.get("gap_success") is None
                         else f"{training['gap_success']:.3g}")
            rows.append(cells)
    if not rows:
        return []
    window = next((j["training"]["window"] for e in result["runs"] for j in e["judged"]
                   if j.get("training")), None)
    return ["## Success, falls and the transition rate", ""] + ([
        "The last column is the training rollouts' share of gaps crossed over the "
        f"{window:,} samples up to the policy (at its training physics step, with the training "
        "noise), from its learning curve.", ""] if window else []) + c.md_table(
        ["run", "samples", *[h for n in names for h in (f"{n}: success", "crossed / met")],
         "falls", "trot -> pronk/bound", "in training: gaps crossed"], rows) + [""]


def _gaits(result: dict) -> list[str]:
    rows = []
    for e in result["runs"]:
        for j in e["judged"]:
            k = j["courses"][e["figure_course"]]
            rows.append([f"`{e['run']}`", f"{j['samples']:,}", e["figure_course"],
                         *[_shares(k["gait_shares"].get(s)) for s in SEGMENT_NAMES],
                         _rate(k["trot_then_pronk_or_bound"])])
    if not rows:
        return []
    return ["## Gait share per segment", "",
            "The share of each segment's whole FR strides by gait label (`other`: no library "
            f"gait fits; shares below {SHOWN_SHARE:.2f} left out).", ""] + c.md_table(
        ["run", "samples", "course", *SEGMENT_NAMES.values(), "trot -> pronk/bound"],
        rows) + [""]


def _oscillator_gaits(result: dict) -> list[str]:
    from dt_drake.analysis.metrics import OSCILLATOR_TOLERANCE

    rows = []
    for e in result["runs"]:
        for j in e["judged"]:
            k = j["courses"][e["figure_course"]]
            if "oscillator_shares" not in k:  # judged before the oscillators were recorded
                continue
            shares = k["oscillator_shares"]
            rows.append([f"`{e['run']}`", v.coupling_label(e), f"{j['samples']:,}",
                         *[_shares(shares.get(s), "no sample") for s in SEGMENT_NAMES]])
    if not rows:
        return []
    return ["## The oscillators' phases per segment", "",
            "What the CPG sets the legs to, whatever the feet then do: the share of each "
            "segment's 10 ms samples (up to the fall) at which every leg's oscillator phase "
            f"relative to FR lies within {OSCILLATOR_TOLERANCE} rad of a library gait's "
            "(`other`: of none). A coupled run's drive can override its coupling "
            "(docs/training.md).", ""] + c.md_table(
        ["run", "coupling", "samples", *SEGMENT_NAMES.values()], rows) + [""]


def _table1(result: dict) -> list[str]:
    from dt_drake.training.evaluate import PAPER_TABLE1

    rows = []
    for e in result["runs"]:
        for j in e["judged"]:
            t = j["table1"]
            rows.append([f"`{e['run']}`", f"{j['samples']:,}", str(t["episodes"]),
                         *[f"{c.fmt(t['before'][k])} -> {c.fmt(t['after'][k])}"
                           for k in TABLE1_NAMES]])
    if not rows:
        return []
    rows.append(["paper (PyBullet, one policy)", "3.5e7", "–",
                 *[f"{PAPER_TABLE1['before'][k]} -> {PAPER_TABLE1['after'][k]}"
                   for k in TABLE1_NAMES]])
    return ["## Table 1: before -> after the transition", "",
            "On the course of the gait shares, over the episodes with a transition (split at "
            "the first one into pronk or bound, else at the first one); \"–\" where no episode "
            "has one.", ""] + c.md_table(
        ["run", "samples", "episodes with a transition", *TABLE1_NAMES.values()], rows) + [""]


def _figures(result: dict, base: str) -> list[str]:
    lines = []
    for e in result["runs"]:
        f = e["figures"]
        lines += [f"### `{e['run']}`", ""]
        lines += ([f"![learning curve of {e['run']}]({base}{f['learning_curve']})"]
                  if f["learning_curve"] else ["No learning_curve.csv: no learning curve."])
        shown = {p.rsplit("/", 1)[1]: p for p in f["episode"]}
        lines += [""] + [f"![{n} of {e['run']}]({base}{shown[n]})"
                         for n in ("footfall.png", "course.png") if n in shown]
        others = [f"[{n}]({base}{p})" for n, p in shown.items()
                  if n not in ("footfall.png", "course.png")]
        lines += ["", f"The episode: seed {f['episode_seed']}, the newest policy"
                  + (f"; also {', '.join(others)}." if others else ".")]
        lines += [f"- {n} not drawn: {why}" for n, why in f["skipped"].items()] + [""]
    return (["## Figures", "", "Per run: its learning curve (training rollouts; the judged "
             "policies' 4-gap success marked), and the first episode of its figure course "
             "(footfall = paper Fig. 3c; base and feet over the course = Fig. 3b).", ""] + lines
            if lines else [])


def _shares(shares: dict | None, empty: str = "no stride") -> str:
    if not shares:
        return empty
    shown = {k: s for k, s in shares.items() if s >= SHOWN_SHARE}
    rest = 1.0 - sum(shown.values())
    listed = ", ".join(f"{k} {s:.2f}" for k, s in shown.items())
    if rest <= 1e-9:
        return listed
    # a remainder that rounds to 0.00 is still said, but not as "+0.00"
    return listed + (f" (+{rest:.2f} others)" if rest >= 0.005 else " (under 0.01 others)")


def _rate(rate) -> str:
    return "–" if rate is None else f"{rate:.0%}"


def _value(value, unit: str = "") -> str:
    if value is None:
        return "–"
    if isinstance(value, list):  # a randomisation range: U[lo, hi], one number when fixed
        return f"{value[0]:g}" if len(set(value)) == 1 else \
            "U[" + ", ".join(f"{x:g}" for x in value) + "]"
    return f"{value:g}{unit}"
