"""Issue 34's rules on judged runs: does a policy transition, does the viability premise hold in a
setting, and the overall verdict.  Plain functions of the numbers `transition.py` measures (each
judged policy as a dict), so that the rules are tested on made-up numbers.

A judged policy: {"run", "setting" ("a" | "b"), "coupling" ("none", "trot", ...),
"coupling_strength" (w_ij; 1 when absent), "samples", "success": {"4 gaps": {"crossed", "met",
...}, ...}, "transition_rate", "gaps_pronk_bound"} (the transition rate, and the share of the gap
segment's strides that pronk or bound, on the course of the "4 gaps" row).

The premise is judged twice where it can be: with the paper's coupling (w_ij = 1), and with a
forced trot (a stronger w_ij, which the drive's omega spread cannot override: docs/training.md).
"""

from __future__ import annotations

SETTING_NAMES = {"a": "(a) the paper's PyBullet geometry",
                 "b": "(b) the authors' Isaac terrain"}

# A policy transitions (issue 34, Acceptance): >= 80 % of the episodes trot on the run-up and then
# pronk or bound over the gaps, and it crosses >= 95 % of the 4-gap course's gaps.
TRANSITION_RATE = 0.80
TRANSITION_SUCCESS = 0.95
# The premise (paper Fig. 5: trot coupling 13 % against the uncoupled case among the highest): the
# uncoupled policy crosses (>= CROSSES of its 4-gap gaps) and the trot-coupled one fails where it
# does not (at most FAILS_SHARE of the uncoupled policy's success).
CROSSES = 0.75
FAILS_SHARE = 0.5
# Step 2 (the paper's recipe to 3.5e7 samples) may stop earlier on a plateau (issue 34,
# Acceptance): the judged policies of an uncoupled run over its last PLATEAU_SPAN samples gain
# nothing on the one judged at the span's start.  "Nothing" is at most GAIN in each measure: 0.05
# is about 1.4 binomial standard deviations of a pooled share of 200 gaps at 0.5.  Seed noise
# passes for a gain more often than it hides one, and a false gain only keeps the run training.
PLATEAU_SPAN = 10_000_000
GAIN = 0.05
PLATEAU_MEASURES = {"success_4_gaps": "4-gap success",
                    "gaps_pronk_bound": "share of the gap strides that pronk or bound",
                    "transition_rate": "transition rate"}

RULE_TEXT = (f"the premise holds in a setting when its uncoupled policy crosses at least "
             f"{CROSSES:.0%} of the 4-gap course's gaps and its trot-coupled policy at most "
             f"{FAILS_SHARE:.0%} of what the uncoupled one crosses, the two judged at about the "
             "same sample count (the trot-coupled run's last judged policy against the uncoupled "
             "policy judged nearest to it), once with the paper's coupling (w_ij = 1) and once "
             "with a forced trot (the strongest w_ij above 1 judged) where one is; it does not "
             "hold when the trot-coupled policy crosses more; it cannot be decided while the "
             f"uncoupled policy crosses less than {CROSSES:.0%} (a failing trot then shows "
             "nothing). A policy transitions when at "
             f"least {TRANSITION_RATE:.0%} of its episodes trot on the run-up and pronk or bound "
             f"over the gaps and it crosses at least {TRANSITION_SUCCESS:.0%} of the 4-gap "
             "course's gaps; step 2's run may stop before 3.5e7 samples on a plateau: its "
             f"policies judged over its last {PLATEAU_SPAN:,} samples gain at most {GAIN:.2f} on "
             "the one judged at the span's start in the 4-gap success, the share of the gap "
             "strides that pronk or bound, and the transition rate")


PAPER_STRENGTH = 1.0  # w_ij (paper Methods "Action Space / Flat Terrain")


def strength(judged: dict) -> float:
    return float(judged.get("coupling_strength", PAPER_STRENGTH))


def coupling_label(run: dict) -> str:
    """"none", "trot", or "trot, w_ij = 20" for a coupling other than the paper's."""
    if run["coupling"] == "none" or strength(run) == PAPER_STRENGTH:
        return run["coupling"]
    return f"{run['coupling']}, w_ij = {strength(run):g}"


def pooled(judged: dict, row: str = "4 gaps") -> float | None:
    """Gaps crossed / gaps met of a success row, None without gaps."""
    s = (judged.get("success") or {}).get(row)
    return s["crossed"] / s["met"] if s and s.get("met") else None


def transitions(judged: dict) -> bool:
    """Whether an uncoupled policy's trot -> pronk / bound emerged (issue 34's criterion); a coupled
    one's gait is imposed, never emerged."""
    rate, success = judged.get("transition_rate"), pooled(judged)
    return (judged["coupling"] == "none" and rate is not None and success is not None
            and rate >= TRANSITION_RATE and success >= TRANSITION_SUCCESS)


def premise(judged: list[dict], setting: str, forced: bool = False) -> dict:
    """The premise in one setting: {"setting", "outcome" ("holds" | "does not hold" | "undecided"
    | "not judged"), "uncoupled", "trot" (the two policies compared, or None), "statement"}.
    With `forced`, the trot-coupled policies are those of a stronger coupling than the paper's
    (the strongest judged), else those of the paper's."""
    mine = [j for j in judged if j["setting"] == setting]
    trot_runs = [j for j in mine if j["coupling"] == "trot"
                 and (strength(j) > PAPER_STRENGTH if forced else strength(j) == PAPER_STRENGTH)]
    if forced and trot_runs:
        strongest = max(map(strength, trot_runs))
        trot_runs = [j for j in trot_runs if strength(j) == strongest]
    none = [j for j in mine if j["coupling"] == "none" and pooled(j) is not None]
    name = SETTING_NAMES[setting] + (
        f" with the trot forced (w_ij = {strength(trot_runs[0]):g})" if forced and trot_runs
        else "")
    if not trot_runs or not none:
        missing = " and ".join(k for k, v in (("an uncoupled", none), ("a trot-coupled", trot_runs))
                               if not v)
        return {"setting": setting, "outcome": "not judged", "uncoupled": None, "trot": None,
                "statement": f"Premise in {name}: not judged ({missing} policy not judged yet)."}
    trot = max(trot_runs, key=lambda j: j["samples"])
    uncoupled = min(none, key=lambda j: (abs(j["samples"] - trot["samples"]), -j["samples"]))
    u, t = pooled(uncoupled), pooled(trot)
    if u < CROSSES:
        outcome = "undecided"
    elif t is not None and t <= FAILS_SHARE * u:
        outcome = "holds"
    else:
        outcome = "does not hold"
    numbers = (f"uncoupled `{uncoupled['run']}` at {uncoupled['samples']:,} samples crosses "
               f"{_share(u)} of the 4-gap course's gaps, trot-coupled `{trot['run']}` at "
               f"{trot['samples']:,} samples {_share(t)}")
    why = {"holds": "the trot-coupled policy fails where the uncoupled one does not",
           "does not hold": "the trot-coupled policy crosses too: the trot is viable here",
           "undecided": f"the uncoupled policy does not cross yet (below {CROSSES:.0%})"}[outcome]
    return {"setting": setting, "outcome": outcome, "uncoupled": _ref(uncoupled),
            "trot": _ref(trot),
            "statement": f"Premise in {name}: {outcome}: {why} ({numbers})."}


def plateau(judged: list[dict]) -> dict:
    """One uncoupled run's judged policies -> {"run", "outcome" ("plateau" | "gaining" | "too
    short"), "start", "end" (samples), "gains" ([(measure, samples, value)]), "statement"}.  The
    span starts at the newest policy judged at least PLATEAU_SPAN samples before the newest one;
    a measure without a value (no gap met, no stride over the gaps) counts as 0."""
    judged = sorted(judged, key=lambda j: j["samples"])
    newest = judged[-1]
    name = newest["run"]
    before = [j for j in judged if j["samples"] <= newest["samples"] - PLATEAU_SPAN]
    if not before:
        return {"run": name, "outcome": "too short", "start": judged[0]["samples"],
                "end": newest["samples"], "gains": [],
                "statement": f"Plateau of `{name}` (step 2 may stop on one): not yet: "
                + (f"one policy judged ({newest['samples']:,} samples)" if len(judged) == 1 else
                   f"its judged policies span {newest['samples'] - judged[0]['samples']:,} "
                   f"samples ({judged[0]['samples']:,} to {newest['samples']:,})")
                + f"; a plateau needs judged policies {PLATEAU_SPAN:,} samples apart "
                "(a run's kept/ checkpoints count when `--checkpoints` judges them)."}
    start = before[-1]
    base = _measures(start)
    later = {j["samples"]: _measures(j) for j in judged if j["samples"] > start["samples"]}
    gains = [(m, at, values[m]) for at, values in later.items() for m in PLATEAU_MEASURES
             if values[m] - base[m] > GAIN]
    outcome = "gaining" if gains else "plateau"
    best = {m: max(values[m] for values in later.values()) for m in PLATEAU_MEASURES}
    numbers = "; ".join(f"{label} {base[m]:.2f} at the start, at most {best[m]:.2f} after"
                        for m, label in PLATEAU_MEASURES.items()) + _training(start, newest)
    span = (f"from {start['samples']:,} to {newest['samples']:,} samples "
            f"({len(later)} policies judged after the start)")
    why = (f"judged policies gain more than {GAIN:.2f}: " + ", ".join(
        f"{PLATEAU_MEASURES[m]} {value:.2f} at {at:,}" for m, at, value in gains) if gains else
        f"no judged policy gains more than {GAIN:.2f} on the start in any measure")
    return {"run": name, "outcome": outcome, "start": start["samples"], "end": newest["samples"],
            "gains": gains, "statement": f"Plateau of `{name}` (step 2 may stop on one): "
            f"{'holds' if outcome == 'plateau' else 'no, still gaining'} {span}: {why} "
            f"({numbers})."}


def _training(start: dict, end: dict) -> str:
    """The training rollouts beside the span's ends (training_runs.training_window), if recorded."""
    a, b = start.get("training"), end.get("training")
    if not a or not b:
        return ""
    parts = [f"{label} {a[k]:.3g} -> {b[k]:.3g}" for k, label in (
        ("gap_success", "gaps crossed"), ("mean_return", "return")) if a[k] is not None
        and b[k] is not None]
    return (f"; in training, over the {b['window']:,} samples up to each end: "
            + ", ".join(parts)) if parts else ""


def _measures(judged: dict) -> dict:
    return {m: (pooled(judged) if m == "success_4_gaps" else judged.get(m)) or 0.0
            for m in PLATEAU_MEASURES}


def verdict(judged: list[dict]) -> dict:
    """The overall line ("Verdict: ...") from every judged policy, and what it rests on."""
    premises = {s: premise(judged, s) for s in SETTING_NAMES}
    # only where a forced run is judged (it has no "not judged" line of its own)
    forced = {s: premise(judged, s, forced=True) for s in SETTING_NAMES
              if any(j["setting"] == s and j["coupling"] == "trot"
                     and strength(j) > PAPER_STRENGTH for j in judged)}
    found = {s: [_ref(j) for j in judged if j["setting"] == s and transitions(j)]
             for s in SETTING_NAMES}
    uncoupled = [j for j in judged if j["coupling"] == "none"]
    if not judged:
        outcome, line = "no run judged", "Verdict: no run judged yet."
    elif found["a"]:
        outcome = "reproduced"
        line = ("Verdict: reproduced: the trot -> pronk / bound transition emerges on the paper's "
                f"geometry ({_refs(found['a'])})")
        line += f", and in the authors' setting ({_refs(found['b'])})." if found["b"] else "."
    elif found["b"]:
        outcome = "reproduced in the authors' setting only"
        line = (f"Verdict: reproduced in the authors' setting only ({_refs(found['b'])}); not on "
                "the paper's PyBullet geometry.")
    else:
        outcome = "not reproduced at this budget"
        budget = ", ".join(
            f"{max(j['samples'] for j in uncoupled if j['setting'] == s):,} in ({s})"
            for s in SETTING_NAMES if any(j["setting"] == s for j in uncoupled)) or "none"
        line = ("Verdict: not reproduced at this budget: no uncoupled policy transitions "
                f"(the most samples judged of an uncoupled run: {budget}).")
    plateaus = {name: plateau([j for j in uncoupled if j["run"] == name])
                for name in dict.fromkeys(j["run"] for j in uncoupled)}
    return {"outcome": outcome, "line": line, "transitioning": found, "premise": premises,
            "forced_premise": forced, "plateau": plateaus}


def premises(result: dict) -> list[dict]:
    """A verdict's premise statements in order: each setting's, then each forced one."""
    return [*result["premise"].values(), *result.get("forced_premise", {}).values()]


def _ref(judged: dict) -> dict:
    return {"run": judged["run"], "samples": judged["samples"],
            "success_4_gaps": pooled(judged), "transition_rate": judged.get("transition_rate")}


def _refs(refs: list[dict]) -> str:
    return ", ".join(f"`{r['run']}` at {r['samples']:,} samples" for r in refs)


def _share(value) -> str:
    return "–" if value is None else f"{value:.2f}"
