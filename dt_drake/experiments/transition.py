"""Issue 34's report: does the trot -> pronk transition emerge, and is a trot not viable over the
gaps (the paper's premise)?  It judges training runs, whatever of them exists.

    dt-drake experiment transition [--runs NAME=FOLDER ...] [--checkpoints EVERY] [--episodes N]
        [--seed N] [--workers N] [--quick] [--out DIR] [--doc FILE]

Runs: `--runs NAME=FOLDER ...`, else those of DEFAULT_RUNS under training/runs/ that hold a policy.
A run folder holds policy.zip (+ vecnormalize.pkl) or checkpoints/, with env.yaml, train.yaml and
learning_curve.csv.  Its env.yaml says its setting (fixed gap widths: (b) the authors' Isaac
terrain, training/configs/gap_crossing_official.yaml; random widths: (a) the paper's PyBullet
geometry, gap_premise_*.yaml) and its coupling (scenario.cpg.gait, "none" when uncoupled).

Each run's newest policy (and with `--checkpoints EVERY` the checkpoint nearest every multiple of
EVERY samples) is judged by `dt-drake evaluate` at 1 ms on its own env (friction, run-up and
width as it trained), `--episodes` (50) seeded episodes from `--seed` (3000: no training or
checkpoint choice used those seeds), in `--workers` processes:
(a) the 4-gap and the 8-gap course of U[0.14, 0.20] m (paper Methods); (b) its own course (the
authors' tiles of gaps), whose success on 4 and 8 gaps is that over the first 4 and 8 of them.
Reported: success (mean ± std over episodes, gaps crossed / met), falls, the gait share of each
course segment (run-up, gaps, after), the share of episodes that trot on the run-up and pronk or
bound over the gaps, Table 1 beside the paper's (on the 8-gap course, resp. its own), samples, wall
time, physics step and seeds, the learning curve and one episode's figures (footfall = Fig. 3c).
The premise and the verdict follow transition_verdict's rules.

--quick judges two untrained stand-ins (gap_premise_none / _trot.yaml's env, 0 samples) with
common's quick settings; every figure and line says so.  `--doc FILE` also writes the document
(results.md with its links rebased; docs/results/transition.md).
"""

from __future__ import annotations

import dataclasses as dc
import json
import os
import sys
import tempfile
from pathlib import Path

from dt_drake.core import run_folder as rf
from dt_drake.core.config import ConfigError
from dt_drake.experiments import common as c
from dt_drake.experiments import data
from dt_drake.experiments import training_runs
from dt_drake.experiments import transition_verdict as v
from dt_drake.experiments.experiment import Experiment

NAME = "transition"
EPISODES = 50
SEED = 3000
# Repository paths (dt_drake.experiments.data finds them: training runs do not ship).
RUNS_ROOT = "training/runs"
CONFIGS = "training/configs"
# Issue 34's runs under RUNS_ROOT: (folder, setting, coupling).  Step 1 (a) and (b), each with the
# walk and bound couplings it adds where the premise holds.  Step 2 (the paper's recipe to 3.5e7
# samples on (b)) is gap_official_none, its kept/ checkpoints judged with --checkpoints.
DEFAULT_RUNS = tuple((f"gap_{kind}_{coupling}", setting, coupling)
                     for kind, setting in (("premise", "a"), ("official", "b"))
                     for coupling in ("none", "trot", "walk", "bound")) + (
    # the forced-gait test that forces (w_ij = 20, training/configs/gap_premise_trot_forced.yaml)
    ("gap_premise_trot_forced", "a", "trot"),)
# Courses (evaluate changes) per setting; the success rows: name -> (course, first n gaps).
FIGURE_COURSE = {"a": "8 gaps", "b": "its own course"}
ROWS = {"a": {"4 gaps": ("4 gaps", None), "8 gaps": ("8 gaps", None)},
        "b": {"4 gaps": ("its own course", 4), "8 gaps": ("its own course", 8),
              "all gaps": ("its own course", None)}}


def courses(setting: str, untrained: bool) -> dict[str, dict]:
    """Course name -> the typed env changes (evaluate's `changes`) of a setting's courses."""
    if setting == "b":
        return {"its own course": {}}
    return {f"{n} gaps": {"scenario.terrain.num_gaps": n, "scenario.terrain.num_series": 1,
                          **c.gap_changes(untrained)} for n in (4, 8)}


@dc.dataclass
class Run:
    name: str
    folder: Path
    setting: str
    coupling: str
    policies: list[tuple[int, Path]]  # (samples, policy zip) to judge, the newest last
    coupling_strength: float = 1.0  # w_ij (paper: 1; a forced-gait test's stronger)


# ------------------------------------------------------------------------------------- the runs


def parse_runs(values) -> list[tuple[str, Path]]:
    """`--runs NAME=FOLDER ...` as [(name, folder)]; ConfigError naming a malformed entry."""
    out = []
    for text in values:
        name, sep, folder = text.partition("=")
        if not sep or not name or not folder:
            raise ConfigError(f"--runs: {text!r}: expected NAME=FOLDER")
        if name in (n for n, _ in out):
            raise ConfigError(f"--runs: {name!r} is named twice")
        if not Path(folder).is_dir():
            raise ConfigError(f"--runs: {name}: no such folder: {folder}")
        out.append((name, Path(folder)))
    return out


def identify(name: str, folder: Path, every: int | None, expected=None) -> Run:
    """A Run from its folder: policies to judge, setting and coupling (from its env.yaml);
    ConfigError when it has no policy, is not a gap run, or is not the `expected` (setting,
    coupling) of DEFAULT_RUNS."""
    from dt_drake.builders.policy import load_policy

    found = training_runs.trained_policies(folder)
    if not found:
        raise ConfigError(f"--runs: {name}: {folder} has no {rf.POLICY} or "
                          f"{rf.CHECKPOINTS}/ppo_<n>_steps.zip (nothing trained yet)")
    policies = training_runs.choose(found, every)
    scenario = load_policy(policies[-1][1]).env_config.scenario  # a foreign zip: ConfigError
    if scenario.terrain.kind != "gaps":
        raise ConfigError(f"--runs: {name}: {folder}'s env.yaml has terrain kind "
                          f"{scenario.terrain.kind!r}, not a gap course")
    setting = "b" if scenario.terrain.widths else "a"
    gait = scenario.cpg.gait
    coupling = "none" if gait == "none" or scenario.cpg.coupling_strength == 0 else gait
    if expected is not None and expected != (setting, coupling):
        raise ConfigError(f"{name}: expected setting ({expected[0]}) and coupling "
                          f"{expected[1]!r}, but {folder}'s env.yaml has ({setting}), {coupling!r}")
    return Run(name, folder, setting, coupling, policies,
               0.0 if coupling == "none" else scenario.cpg.coupling_strength)


def default_runs(every: int | None) -> tuple[list[Run], list[dict]]:
    """DEFAULT_RUNS that hold a policy, and those that do not (with why)."""
    runs, absent = [], []
    for name, setting, coupling in DEFAULT_RUNS:
        folder = data.path(f"{RUNS_ROOT}/{name}")
        if not folder.is_dir() or not training_runs.trained_policies(folder):
            rows = training_runs.curve_rows(folder / rf.LEARNING_CURVE)
            why = "no such folder" if not folder.is_dir() else "no policy yet" + (
                f" (its learning curve is at {rows[-1]['timesteps']:,} samples, no checkpoint "
                "saved yet)" if rows else "")
            absent.append({"run": name, "folder": c.rel(folder), "setting": setting,
                           "coupling": coupling, "why": why})
            continue
        runs.append(identify(name, folder, every, (setting, coupling)))
    return runs, absent


def stand_ins(tmp: Path) -> list[Run]:
    """--quick: untrained PPOs of gap_premise_none / _trot.yaml's env at the quick step."""
    from dt_drake.training.config import load_train_config

    runs = []
    for coupling in ("none", "trot"):
        config = load_train_config(data.require(f"{CONFIGS}/gap_premise_{coupling}.yaml",
                                                "transition --quick"))
        config = dc.replace(config, engine="single")  # one untrained network: no batch to split
        folder = c.untrained_run(tmp / f"untrained_{coupling}", config,
                                 time_step=c.QUICK_TIME_STEP)
        runs.append(Run(f"untrained_{coupling}", folder, "a", coupling,
                        [(0, folder / rf.POLICY)]))
    return runs


# ------------------------------------------------------------------------------------- judging


def run(out_dir, settings: c.Settings, runs=None, every: int | None = None,
        doc=None, command: str = "dt-drake experiment transition") -> dict:
    """results.json, results.md and the figures in out_dir (and the document `doc`)."""
    if doc is not None and settings.quick:
        raise ConfigError("--doc: the document reports measurements, not a --quick check")
    with tempfile.TemporaryDirectory(prefix="dt_drake_transition_") as tmp:
        untrained = settings.quick and runs is None
        absent = []
        if runs is not None:
            runs = [identify(name, folder, every) for name, folder in parse_runs(runs)]
            source = "the runs named by --runs"
        elif untrained:
            if every:
                raise ConfigError("--checkpoints: the --quick stand-ins have no checkpoints")
            runs = stand_ins(Path(tmp))
            source = "untrained stand-ins of gap_premise_none.yaml and gap_premise_trot.yaml"
        else:
            runs, absent = default_runs(every)
            source = ("issue 34's runs under training/runs/ (" + ", ".join(
                f"`{n}` ({s}, {k})" for n, s, k in DEFAULT_RUNS) + ") that hold a policy")
        out = c.prepare_out(out_dir)
        label = c.stand_in_label(settings.quick, untrained)
        episodes = settings.n_episodes(EPISODES)
        entries = [judge(r, out, settings, episodes, untrained, label) for r in runs]
    judged = [{**j, "run": e["run"], "setting": e["setting"], "coupling": e["coupling"],
               "coupling_strength": e["coupling_strength"]}
              for e in entries for j in e["judged"]]
    result = {
        "experiment": NAME, "issue": 34, "quick": settings.quick, **c.stand_in_note(label),
        "physics_step_s": settings.physics_step(), "episodes": episodes,
        "seeds": [settings.seed, settings.seed + episodes - 1], "command": command,
        "source": source, "checkpoints_every": every,
        "runs": entries, "not_judged": absent, "rule": v.RULE_TEXT,
        "verdict": v.verdict(judged),
    }
    result["lines"] = summary_lines(result)
    from dt_drake.experiments import transition_report as report

    _write(out / "results.json", json.dumps(result, indent=2, allow_nan=False, default=float)
           + "\n")
    _write(out / "results.md", report.markdown(result, ""))
    if doc is not None:
        doc = Path(doc)
        base = os.path.relpath(out.resolve(), doc.resolve().parent)
        _write(doc, report.markdown(result, base + "/", document=True))
    return result


def judge(r: Run, out: Path, settings: c.Settings, episodes: int, untrained: bool,
          label: str | None) -> dict:
    """One run: each chosen policy on its setting's courses, the newest one's episode figures
    and the learning curve."""
    import numpy as np

    folder = out / "judged" / r.name
    folder.mkdir(parents=True, exist_ok=True)
    record = _yaml(r.folder / rf.TRAIN_CONFIG)
    judged = []
    for samples, policy in r.policies:
        is_newest = samples == r.policies[-1][0]
        by_course = {}
        for course, changes in courses(r.setting, untrained).items():
            log = folder / "episode.npz" if is_newest and course == FIGURE_COURSE[r.setting] \
                else None
            print(c.labelled(f"judging {r.name} at {samples:,} samples on {course} "
                             f"({episodes} episodes)", label), file=sys.stderr, flush=True)
            ev = c.evaluate(policy, settings, episodes, settings.physics_step(), changes, log)
            by_course[course] = course_entry(ev, [*settings.episode_overrides(),
                                                  *c.as_overrides(changes)])
        success = {row: success_row(by_course[course], first)
                   for row, (course, first) in ROWS[r.setting].items()}
        test_course = ROWS[r.setting]["4 gaps"][0]
        wall, idle = training_runs.wall_time(r.folder, samples)
        judged.append({"samples": samples, "policy": c.rel(policy), "wall_s": wall,
                       "idle_s": idle,
                       "training": training_runs.training_window(r.folder, samples),
                       "courses": by_course, "success": success,
                       "transition_rate": by_course[test_course]["trot_then_pronk_or_bound"],
                       "gaps_pronk_bound": pronk_or_bound(by_course[test_course]),
                       "table1": by_course[FIGURE_COURSE[r.setting]]["table1"]})
    newest = judged[-1]
    with np.load(folder / "episode.npz") as z:
        logs = {k: z[k] for k in z.files}
    gaps = [tuple(g) for g in np.asarray(logs["gaps"]).reshape(-1, 2)]
    first_seed = newest["courses"][FIGURE_COURSE[r.setting]]["seeds"][0]
    plots = c.episode_plots(logs, folder / "episode", gaps,
                            f"{r.name}, {newest['samples']:,} samples, "
                            f"{FIGURE_COURSE[r.setting]}, seed {first_seed}", label)
    here = f"judged/{r.name}"  # the figures' paths from the output folder
    figures = {"episode_seed": first_seed, "skipped": plots["skipped"],
               "episode": [f"{here}/episode/{n}" for n in plots["names"]],
               "learning_curve": None}
    curve = r.folder / rf.LEARNING_CURVE
    if curve.is_file():
        learning_curve_figure(curve, judged, folder / "learning_curve.png",
                              c.labelled(f"{r.name}: learning curve", label))
        figures["learning_curve"] = f"{here}/learning_curve.png"
    env = _yaml(r.folder / rf.ENV_CONFIG)
    return {"run": r.name, "folder": c.rel(r.folder), "setting": r.setting,
            "coupling": r.coupling, "coupling_strength": r.coupling_strength,
            "untrained": untrained,
            "figure_course": FIGURE_COURSE[r.setting],
            "planned_samples": None if untrained else record.get("total_timesteps"),
            "train_seed": record.get("seed"),
            "trained_physics_step_s": _dig(env, "scenario.plant_config.time_step"),
            "worker_time_steps": record.get("worker_time_steps") or [],
            "friction": _dig(env, "randomisation.friction")  # a range drawn per episode
            or _dig(env, "scenario.terrain.friction"),
            "run_up_m": _dig(env, "scenario.terrain.run_up"), "figures": figures,
            "judged": judged}


def course_entry(ev: dict, overrides: list[str]) -> dict:
    """What the report keeps of one `evaluate` result."""
    s = ev["summary"]
    return {
        "overrides": overrides, "course": ev["course"], "seeds": ev["seeds"],
        "episodes": s["episodes"], "gaps_crossed": s["gaps_crossed"],
        "gaps_total": s["gaps_total"], "success_rate": s["success_rate"], "falls": s["falls"],
        "mean_forward_speed_mps": s["mean_forward_speed_mps"],
        "trot_then_pronk_or_bound": s["trot_then_pronk_or_bound"],
        "stride_labels": s["stride_labels"], "gait_shares": gait_shares(s["stride_labels"]),
        "oscillator_shares": gait_shares(s.get("oscillator_gaits") or {}),
        "table1": s["table1"], "table1_at_gaps": s["table1_at_gaps"],
        "per_episode": [{k: e.get(k) for k in ("seed", "gaps_crossed", "gaps_total", "fell",
                                              "termination_reason", "run_up_gait",
                                              "gaps_gait")} for e in ev["episodes"]],
    }


def gait_shares(stride_labels: dict) -> dict:
    """segment -> {gait label: share of the segment's strides (or samples)}, most frequent
    first."""
    out = {}
    for segment, counts in stride_labels.items():
        total = sum(counts.values())
        out[segment] = {k: n / total for k, n in sorted(counts.items(), key=lambda kv: -kv[1])}
    return out


def pronk_or_bound(course: dict) -> float | None:
    """The share of a course's strides over the gaps that pronk or bound, None without one."""
    from dt_drake.training.evaluate import GAP_GAITS

    shares = course["gait_shares"].get("gaps")
    return sum(shares.get(g, 0.0) for g in GAP_GAITS) if shares else None


def success_row(course: dict, first: int | None) -> dict:
    """Success over a course's episodes (or over the first `first` gaps of each: a gap is crossed
    only after the ones before it): {"crossed", "met", "rate" (mean ± std over episodes)}."""
    crossed, met = [], []
    for e in course["per_episode"]:
        total = e["gaps_total"] or 0
        n = total if first is None else min(first, total)
        crossed.append(min(e["gaps_crossed"] or 0, n))
        met.append(n)
    return {"first": first, "crossed": sum(crossed), "met": sum(met),
            "rate": c.stat([a / b for a, b in zip(crossed, met) if b])}


def learning_curve_figure(path: Path, judged: list[dict], png: Path, title: str) -> None:
    """Mean episode return and the training rollouts' share of gaps crossed against samples,
    with the judged policies' 4-gap success (1 ms, unseen seeds) marked."""
    rows = training_runs.curve_rows(path)
    fig = c.figure(7.0, 5.0)
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot([r["timesteps"] for r in rows], [r["mean_return"] for r in rows], lw=1)
    top.set_ylabel("mean episode return")
    top.set_title(title, fontsize=9)
    gaps = [r for r in rows if r["gap_success"] is not None]
    bottom.plot([r["timesteps"] for r in gaps], [r["gap_success"] for r in gaps], lw=1,
                color="tab:green", label="training rollouts: gaps crossed")
    marks = [(j["samples"], v.pooled(j)) for j in judged if v.pooled(j) is not None]
    if marks:
        bottom.plot(*zip(*marks), "o", color="tab:red",
                    label="judged: share of the 4-gap course's gaps crossed")
    bottom.set_ylim(0, 1.05)
    bottom.set_ylabel("share of gaps crossed")
    bottom.set_xlabel("samples")
    bottom.legend(fontsize=7, loc="best")
    fig.savefig(png, dpi=c.DPI)


def summary_lines(result: dict) -> list[str]:
    """The terminal's report: one line per judged policy, the premises and the verdict."""
    lines = []
    for e in result["runs"]:
        for j in e["judged"]:
            rows = ", ".join(f"{row} {s['crossed']}/{s['met']}" for row, s in j["success"].items())
            falls = ", ".join(f"{k['falls']}/{k['episodes']} ({name})"
                              for name, k in j["courses"].items())
            rate = j["transition_rate"]
            lines.append(f"{e['run']} ({e['setting']}, coupling {v.coupling_label(e)}, "
                         f"{j['samples']:,} samples): gaps crossed {rows}; falls {falls}; "
                         f"trot -> pronk/bound {'–' if rate is None else f'{rate:.0%}'}")
    for absent in result["not_judged"]:
        lines.append(f"{absent['run']}: not judged ({absent['why']})")
    lines += [p["statement"] for p in v.premises(result["verdict"])]
    lines += [p["statement"] for p in result["verdict"]["plateau"].values()]
    return lines + [result["verdict"]["line"]]


EXPERIMENT = Experiment(
    NAME, "issue 34: does the trot -> pronk transition emerge, and does the trot fail over the "
    "gaps where no coupling crosses (the premise), judged from training runs (--runs "
    "NAME=FOLDER ..., default issue 34's under training/runs/)",
    lambda q: run(q.out, q.settings, q.runs, q.checkpoints, q.doc, q.command),
    lambda result, request: result["lines"],
    takes=frozenset({"runs", "checkpoints", "doc", "episodes", "time_step", "workers"}),
    refuses={"policy": "it reads run folders: --runs"}, seed=SEED)


# ----------------------------------------------------------------------------------- plain files


def _write(path: Path, text: str) -> None:
    """Write to a temporary name, then rename: never a half-written file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _yaml(path: Path) -> dict:
    """A run's train.yaml / env.yaml as plain YAML, {} when absent (the report says "–")."""
    import yaml

    try:
        return yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError):
        return {}


def _dig(node, dotted: str):
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node
