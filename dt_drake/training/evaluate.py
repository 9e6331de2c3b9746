"""Evaluate a trained policy over seeded episodes of its own env, and replay one rollout.

Besides the env's episode metrics (dt_drake.analysis.metrics.episode_metrics, with the DCM offset
turned on), every episode reports where its gait changed (paper Results, "Emergence of Gait
Transitions in Gap Crossing Scenarios"):

* `strides`: each whole stride of FR with its start time, base x, gait label and segment of the
  course: "run_up" (before any foot reaches the first gap), "gaps" (some foot over the gap series),
  "after" (every foot past the last gap), or "flat" on a terrain without gaps;
* `transitions`: the gait transitions (metrics.gait_transitions) with the base x and segment;
* `run_up_gait`, `gaps_gait`: the most frequent gait label of each segment;
* `drive`: for mu, omega and x_offset, the share of control steps each leg's input sits within
  BOUND_MARGIN of an end of its range, and its mean change per control step as a share of the
  range (`drive_statistics`): how far the policy drives the oscillators as a rhythm generator, how
  far it switches them between their bounds within a stride;
* `touchdown_phases`: per segment, each foot's mean touchdown phase within FR's strides with its
  concentration (metrics.mean_touchdown_phases; trot [0, 0.5, 0.5, 0], pronk [0, 0, 0, 0]): the
  gait as numbers, also where no library label fits;
* `table1`: CV of stride duration, CV of stride length and CoT before and after the transition
  (paper Table 1), split at the first transition into pronk or bound (else the first transition,
  else where the feet reach the gaps); "before" from SETTLE_S, "after" up to the next transition;
* `footholds`: where the feet land on the gap series, their margins to the gap edges and how
  close each hind foot lands to the front foot's footprint (dt_drake.analysis.footholds; the
  paper's "direct registering"); None on a terrain without gaps.

The summary adds the success rate over episodes (mean and std), the fraction of episodes that trot
on the run-up and pronk or bound over the gaps, each segment's touchdown phases (circular means
over the episodes), the drive statistics and the foothold figures (means over the episodes), and
Table 1's means beside the paper's values over the episodes with a transition (those split where
the gaps begin apart, `table1_at_gaps`).  The result names the course it used (`course`).
A fall ends the measurement: strides, transitions and Table 1 stop there, as the env's metrics.
`evaluate(..., log=path)` writes the first episode's signals at 100 Hz with the keys of
`dt-drake simulate --log` (t, robot_state, applied_torques, contact_forces, cpg_state, dcm_offset)
plus the drive (mu, omega, x_offset: row k is the drive the policy chose at t[k], which acts until
t[k + 1]; the last row repeats), the terrain's gaps and a fall's time and cause.
"""

import json
import math
from collections import Counter

import gymnasium as gym
import numpy as np

from dt_drake.core import a1, cpg, robot_state
from dt_drake.analysis import footholds, metrics
# Table 1's quantities, and where its "before" window and the run-up's dominant gait start (the
# strides from a standstill are the start-up, not the run-up's gait).
from dt_drake.analysis.report import SETTLE_S, TABLE1_KEYS, window_metrics
from dt_drake.builders.policy import LoadedPolicy, load_policy
from dt_drake.core.config import replace_paths
from dt_drake.core.rates import PHYSICS_DT

# Metrics averaged over episodes (mean and std); the gap counts are summed instead.
AVERAGED = ("distance_m", "mean_forward_speed_mps", "cot", "cv_stride_duration", "cv_stride_length",
            "mean_angular_velocity", "peak_force_n", "mean_force_excess_n", "mean_abs_dcm_offset_y",
            "min_base_height_m", "duration_s")

# Table 1 of the paper: the trot -> pronk transition of the gap-crossing policy (PyBullet).
PAPER_TABLE1 = {
    "before": {"cv_stride_duration": 0.38, "cv_stride_length": 0.44, "cot": 0.84},
    "after": {"cv_stride_duration": 0.31, "cv_stride_length": 0.35, "cot": 0.93},
}
GAP_GAITS = ("pronk", "bound")
# Per-episode foothold figures averaged over episodes (footholds.foothold_report).
FOOTHOLD_KEYS = ("over_gap", "near_edge", "edge_margin_median_m", "hind_registration_median_m",
                 "hind_registered")
# Ports recorded every control step (those the env's own metrics read, plus the CPG).
LOG_PORTS = ("robot_state", "applied_torques", "contact_forces", "cpg_state", "dcm_offset")
DRIVE_KEYS = ("mu", "omega", "x_offset")
# A drive input this close to an end of its range (share of the range) counts as at its bound.
BOUND_MARGIN = 0.05


# ---------------------------------------------------------------------------------- per episode


def segment_of(base_x: float, gaps) -> str:
    """Where on the course the base is: "flat" without gaps; "run_up" while the front feet (a hip
    offset ahead of the base) have not reached the first gap's near edge; "after" once the rear
    feet (a hip offset behind) are past the last gap's far edge; "gaps" in between."""
    if not len(gaps):
        return "flat"
    if base_x < gaps[0][0] - a1.HIP_OFFSET_X:
        return "run_up"
    if base_x > gaps[-1][1] + a1.HIP_OFFSET_X:
        return "after"
    return "gaps"


def gait_text(gait) -> str:
    """A segment's dominant gait for text: "no clear gait" where no stride had a library label
    (or there was no stride)."""
    return gait if gait else "no clear gait"


def _dominant(labels) -> str | None:
    gaits_only = [lab for lab in labels if lab not in metrics.NOT_A_GAIT]
    return Counter(gaits_only).most_common(1)[0][0] if gaits_only else None


def _starting_up(stride: dict) -> bool:
    """A stride from the standstill, before SETTLE_S on the run-up (or flat ground)."""
    return stride["segment"] in ("run_up", "flat") and stride["start_s"] < SETTLE_S


def oscillator_gaits_by_segment(logs: dict, gaps=(), fall_time: float | None = None) -> dict:
    """segment -> {gait: 10 ms samples} of the oscillators' phases (metrics.oscillator_gaits)
    over an episode's logs, up to its fall."""
    t = np.asarray(logs["t"], dtype=float)
    keep = t < fall_time if fall_time is not None else np.ones(len(t), dtype=bool)
    labels = metrics.oscillator_gaits(np.asarray(logs["cpg_state"])[keep][:, cpg.THETA])
    gaps = sorted((float(a), float(b)) for a, b in gaps)
    xs = np.asarray(logs["robot_state"])[keep][:, robot_state.POS][:, 0]
    counts = {}
    for x, label in zip(xs.tolist(), labels):
        seg = counts.setdefault(segment_of(x, gaps), {})
        seg[label] = seg.get(label, 0) + 1
    return counts


def gait_report(signals: metrics.EpisodeSignals, gaps=(), *,
                contact_threshold: float = a1.CONTACT_THRESHOLD) -> dict:
    """Strides, transitions, segment gaits and Table 1 of one episode (see the module docstring).

    `gaps` [(x_start, x_end)] in travel order.  Strides use this project's debounce
    (metrics.MIN_SWING_S, MIN_STANCE_S), the same as the env's `gait_per_stride`.
    """
    t = np.asarray(signals.t, dtype=float)
    gaps = sorted((float(a), float(b)) for a, b in gaps)
    bx = np.asarray(signals.base_pos, dtype=float)[:, 0] if len(t) else np.zeros(0)
    contact = np.asarray(signals.contact_force, dtype=float) > contact_threshold
    labels = metrics.classify_strides(t, contact, min_swing=metrics.MIN_SWING_S,
                                      min_stance=metrics.MIN_STANCE_S) if len(t) else []

    def at(time):
        x = float(np.interp(time, t, bx))
        return x, segment_of(x, gaps)

    strides = []
    for start, label in labels:
        x, seg = at(start)
        strides.append({"start_s": float(start), "base_x": x, "gait": label, "segment": seg})
    transitions = []
    for tr in metrics.gait_transitions(labels):
        x, seg = at(tr["time"])
        transitions.append({"time": float(tr["time"]), "from": tr["from"], "to": tr["to"],
                            "base_x": x, "segment": seg})

    run_up = [s["gait"] for s in strides
              if s["segment"] in ("run_up", "flat") and not _starting_up(s)]
    # The same whole FR strides as the labels' (both from metrics.touchdowns): the same segments.
    by_segment = {}
    for s, (_, _, phases) in zip(strides, metrics.relative_touchdown_phases(
            t, contact, min_swing=metrics.MIN_SWING_S, min_stance=metrics.MIN_STANCE_S)
            if len(t) else ()):
        if not _starting_up(s):
            by_segment.setdefault(s["segment"], []).append(phases)
    over = [s["gait"] for s in strides if s["segment"] == "gaps"]
    report = {
        "gaps": [list(g) for g in gaps],
        "strides": strides,
        "transitions": transitions,
        "run_up_gait": _dominant(run_up),
        "gaps_gait": _dominant(over) if gaps else None,
        "touchdown_phases": {seg: metrics.mean_touchdown_phases(p)
                             for seg, p in by_segment.items()},
        "table1": None,
        "footholds": None,
    }
    if gaps and len(t):
        tds = metrics.touchdown_indices(t, contact, metrics.MIN_SWING_S, metrics.MIN_STANCE_S)
        foot_x = np.asarray(signals.foot_pos, dtype=float)[:, :, 0]
        report["footholds"] = footholds.foothold_report(
            [t[k] for k in tds], [foot_x[k, leg] for leg, k in enumerate(tds)], gaps)

    # Table 1: before / after the transition.
    split, split_by, end = None, None, float(t[-1]) + 1e-9 if len(t) else 0.0
    into_gap_gait = [k for k, tr in enumerate(transitions) if tr["to"] in GAP_GAITS]
    chosen = into_gap_gait[0] if into_gap_gait else (0 if transitions else None)
    if chosen is not None:
        split, split_by = transitions[chosen]["time"], "transition"
        if chosen + 1 < len(transitions):
            end = transitions[chosen + 1]["time"]
    elif gaps:
        first_over = next((s["start_s"] for s in strides if s["segment"] == "gaps"), None)
        if first_over is not None:
            split, split_by = first_over, "gaps"
    if split is not None:
        report["table1"] = {
            "split_by": split_by, "split_s": float(split),
            "before": window_metrics(signals, min(SETTLE_S, split), split, TABLE1_KEYS),
            "after": window_metrics(signals, split, end, TABLE1_KEYS),
        }
    return report


def drive_statistics(drive: dict, ranges: dict) -> dict:
    """Per drive input k of `ranges` {k: (lo, hi)} present in `drive` {k: (N, 4) array, one row
    per control step}: {"at_bounds": share of the steps each leg is within BOUND_MARGIN of lo or
    hi (4 values), "mean_step_change": each leg's mean |change| per step / (hi - lo) (4)}."""
    out = {}
    for k, (lo, hi) in ranges.items():
        v = np.asarray(drive.get(k, ()), dtype=float).reshape(-1, 4)
        span = float(hi) - float(lo)
        if not len(v) or span <= 0:
            continue
        near = (v <= lo + BOUND_MARGIN * span) | (v >= hi - BOUND_MARGIN * span)
        change = np.abs(np.diff(v, axis=0)).mean(axis=0) / span if len(v) > 1 else np.zeros(4)
        out[k] = {"at_bounds": near.mean(axis=0).tolist(), "mean_step_change": change.tolist()}
    return out


# ------------------------------------------------------------------------------------ recording


class EpisodeRecorder:
    """The ports of LOG_PORTS and the drive, sampled at reset and after every env step (100 Hz)."""

    def __init__(self, env):
        self.env = env.unwrapped
        diagram = self.env.locomotion.diagram
        self.ports = {name: diagram.GetOutputPort(name) for name in LOG_PORTS
                      if diagram.HasOutputPort(name)}
        self.rows = {name: [] for name in ("t", *self.ports, *DRIVE_KEYS)}

    def sample(self, t: float, info: dict | None = None) -> None:
        ctx = self.env.context
        self.rows["t"].append(float(t))
        for name, port in self.ports.items():
            self.rows[name].append(np.array(port.Eval(ctx), dtype=float))
        if info is not None:  # the drive that acted over the step that just ended
            for k in DRIVE_KEYS:
                if k in info:
                    self.rows[k].append(np.asarray(info[k], dtype=float))

    def logs(self) -> dict:
        out = {k: np.asarray(v, dtype=float) for k, v in self.rows.items()
               if k not in DRIVE_KEYS and len(v)}
        n = len(self.rows["t"])
        for k in DRIVE_KEYS:
            v = self.rows[k]
            if v:  # drive[k] acts from t[k] to t[k + 1]; the final sample repeats the last one
                out[k] = np.asarray(v + [v[-1]] * (n - len(v)), dtype=float)[:n]
        return out


def run_episode(env, policy: LoadedPolicy, seed: int, *, keep_logs: bool = False,
                stochastic: bool = False):
    """One rollout, deterministic (the mean action) unless `stochastic` (actions sampled with the
    training std from a generator seeded with `seed`): (metrics dict, logs dict or None)."""
    obs, reset_info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    act = (lambda o: policy.sample(o, rng)) if stochastic else policy.act
    recorder = EpisodeRecorder(env)
    recorder.sample(0.0)
    total, steps, info = 0.0, 0, {}
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs).astype(np.float32))
        recorder.sample(info.get("t", (steps + 1) * 0.01), info)
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    result = dict(info.get("episode_metrics") or {})
    result.update(episode_return=total, steps=steps, terminated=bool(terminated),
                  termination_reason=info.get("termination_reason"), seed=seed,
                  v_des=reset_info.get("v_des"))
    if "initial_phases" in reset_info["randomisation"]:
        result["initial_phases"] = reset_info["randomisation"]["initial_phases"]
    logs = recorder.logs()
    u = env.unwrapped
    # Each row is the drive chosen at that step; the log's last row repeats, so leave it out.
    result["drive"] = drive_statistics(
        {k: logs[k][:-1] for k in DRIVE_KEYS if k in logs},
        {"mu": u.actions.mu_range, "omega": (u.actions.omega_min, u.actions.omega_max)}
        | ({"x_offset": u.actions.x_offset_range} if u.actions.size == 12 else {}))
    gaps = reset_info.get("gaps") or []
    fall_time = result.get("fall_time_s")
    if "cpg_state" in logs and "robot_state" in logs:
        result["oscillator_gaits"] = oscillator_gaits_by_segment(logs, gaps, fall_time)
    if "robot_state" in logs and "contact_forces" in logs and "applied_torques" in logs:
        from dt_drake.analysis.report import signals_from_logs

        mass = u.locomotion.plant.CalcTotalMass(u.locomotion.plant.GetMyContextFromRoot(u.context))
        signals = signals_from_logs(logs, mass)
        if fall_time is not None:  # strides, transitions and Table 1 stop at the fall
            signals = signals.window(-math.inf, fall_time)
        result.update(gait_report(signals, gaps))
    else:
        result["gaps"] = [list(g) for g in gaps]
    if keep_logs:
        logs["gaps"] = np.asarray(gaps, dtype=float).reshape(-1, 2)
        if fall_time is not None:  # the figures mark it (dt_drake.analysis.plots)
            logs["fall_time_s"] = np.array([fall_time])
            logs["fall_cause"] = np.array([str(result.get("fall_cause"))])
        return result, logs
    return result, None


# --------------------------------------------------------------------------------------- summary


def _mean_std(values) -> dict | None:
    values = [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)
              and math.isfinite(v)]
    return {"mean": float(np.mean(values)), "std": float(np.std(values)), "n": len(values)} \
        if values else None


def summarize(episodes: list[dict]) -> dict:
    summary = {"episodes": len(episodes)}
    for key in AVERAGED + ("episode_return",):
        stats = _mean_std(e.get(key) for e in episodes)
        summary[key] = None if stats is None else {"mean": stats["mean"], "std": stats["std"]}
    total = sum(e.get("gaps_total") or 0 for e in episodes)
    crossed = sum(e.get("gaps_crossed") or 0 for e in episodes)
    with_gaps = [e for e in episodes if e.get("gaps_total")]
    summary.update(gaps_total=total, gaps_crossed=crossed,
                   success_rate=_mean_std(e.get("success_rate") for e in with_gaps),
                   success_rate_pooled=crossed / total if total else None,
                   falls=sum(bool(e.get("fell")) for e in episodes))
    summary["trot_then_pronk_or_bound"] = (
        sum(e.get("run_up_gait") == "trot" and e.get("gaps_gait") in GAP_GAITS
            for e in with_gaps) / len(with_gaps) if with_gaps else None)
    labels = {}
    for e in episodes:
        for s in e.get("strides") or []:
            labels.setdefault(s["segment"], Counter())[s["gait"]] += 1
    summary["stride_labels"] = {seg: dict(c) for seg, c in labels.items()}
    oscillators = {}
    for e in episodes:
        for seg, counts in (e.get("oscillator_gaits") or {}).items():
            oscillators.setdefault(seg, Counter()).update(counts)
    summary["oscillator_gaits"] = {seg: dict(c) for seg, c in oscillators.items()}
    phases = {}
    for e in episodes:
        for seg, ph in (e.get("touchdown_phases") or {}).items():
            if ph is not None:
                phases.setdefault(seg, []).append([np.nan if v is None else v
                                                   for v in ph["phases"]])
    summary["touchdown_phases"] = {seg: metrics.circular_means(rows) | {"episodes": len(rows)}
                                   for seg, rows in phases.items()}
    drives = [e["drive"] for e in episodes if e.get("drive")]
    summary["drive"] = {k: {stat: np.mean([d[k][stat] for d in drives if k in d], axis=0).tolist()
                            for stat in ("at_bounds", "mean_step_change")}
                        for k in DRIVE_KEYS if any(k in d for d in drives)}
    holds = [e["footholds"] for e in episodes if e.get("footholds")]
    summary["footholds"] = {
        "episodes": len(holds), "touchdowns": sum(h["touchdowns"] for h in holds),
        **{k: _mean_std(h[k] for h in holds) for k in FOOTHOLD_KEYS}} if holds else None
    tables = [e["table1"] for e in episodes if e.get("table1")]
    # The paper's Table 1 is before / after a transition: only episodes with one go into it; the
    # others' split where the feet reach the gaps is kept apart.
    summary["table1"] = table1_means([tb for tb in tables if tb["split_by"] == "transition"]) \
        | {"paper": PAPER_TABLE1}
    summary["table1_at_gaps"] = table1_means([tb for tb in tables if tb["split_by"] == "gaps"])
    return summary


def table1_means(tables: list[dict]) -> dict:
    """{"episodes": n, "before" / "after": {key: mean and std over the episodes' Table 1s}}."""
    return {"episodes": len(tables),
            **{side: {k: _mean_std(tb[side][k] for tb in tables) for k in TABLE1_KEYS}
               for side in ("before", "after")}}


def course_of(terrain) -> dict:
    """What course a TerrainConfig lays: the kind, and on gaps their number, widths (a range or
    the fixed list), platforms (the explicit lengths where the terrain has them), run-up,
    lateral width and series."""
    if terrain.kind == "flat":
        return {"kind": "flat"}
    widths = list(terrain.widths) or [terrain.gap_width_min, terrain.gap_width_max]
    return {"kind": terrain.kind, "num_gaps": len(terrain.widths) or terrain.num_gaps,
            "gap_widths_m": widths, "fixed_widths": bool(terrain.widths),
            "platform_length_m": terrain.platform_length,
            "platform_lengths_m": list(terrain.platform_lengths), "run_up_m": terrain.run_up,
            "lateral_width_m": terrain.lateral_width, "num_series": terrain.num_series}


def evaluate(path, episodes: int = 5, seed: int = 1000, *, time_step: float = PHYSICS_DT,
             changes=None, overrides=(), progress=None, log=None, stochastic: bool = False,
             random_phases: bool = False, workers: int = 1) -> dict:
    """Metrics of `episodes` seeded rollouts (seeds seed, seed + 1, ...) of the deterministic
    policy (or, `stochastic`, of the training policy: actions sampled with its std) in its own
    env, at physics step `time_step` (the paper's 1 ms unless told otherwise,
    whatever step it was trained at), with the DCM metric on, then the code's typed `changes`
    ({"episode.duration": 3.0, ...}; `replace_paths`) and a user's env `overrides`
    ("key.path=value", from a sweep file or the command line) on top.  Each episode draws a
    fresh terrain from its own seed (episode.terrain_pool = 0), never one of a training run's
    pooled terrains (seeds terrain.seed + k, k < pool per worker), unless an override says
    otherwise.
    `random_phases` starts every episode at random oscillator phases (recorded per episode as
    `initial_phases`) instead of the gait's.  `progress(k, episode)` is called after each
    episode; `log`, a path, receives the first episode's signals (numpy .npz, see the module
    docstring).  `workers` > 1 splits the seeds into that many runs of consecutive seeds, each
    evaluated by a Ray task (`parallel_evaluate`): the same result, episode for episode."""
    if workers > 1 and episodes > 1:
        return parallel_evaluate(path, episodes, seed, workers, progress=progress, log=log,
                                 time_step=time_step, changes=changes, overrides=overrides,
                                 stochastic=stochastic, random_phases=random_phases)
    import dt_drake.envs  # noqa: F401

    policy = load_policy(path)
    env_config = replace_paths(policy.env_config, {
        "scenario.plant_config.time_step": time_step, "episode.metrics": True,
        "episode.metrics_dcm": True, "episode.terrain_pool": 0, **(changes or {})})
    env = gym.make(policy.env_id, config=env_config, overrides=list(overrides))
    if random_phases:
        from dt_drake.envs.aids import RandomPhases

        env.unwrapped.use_aids([RandomPhases(1.0)])
    course = course_of(env.unwrapped.config.scenario.terrain)
    results = []
    try:
        for k in range(episodes):
            result, logs = run_episode(env, policy, seed + k, keep_logs=log is not None and k == 0,
                                       stochastic=stochastic)
            results.append(result)
            if logs is not None:
                save_logs(log, logs)
            if progress is not None:
                progress(k, results[-1])
    finally:
        env.close()
    return {"policy": policy.source, "env_id": policy.env_id, "physics_step_s": time_step,
            "course": course, "trained_physics_step_s": policy.trained_step_record,
            "seeds": [seed, seed + episodes - 1],
            "actions": "sampled" if stochastic else "deterministic",
            "initial_phases": "random" if random_phases else "the gait's",
            **({"changes": dict(changes)} if changes else {}),
            "overrides": list(overrides), "summary": summarize(results), "episodes": results}


def seed_blocks(seed: int, episodes: int, workers: int) -> list[tuple[int, int]]:
    """(first seed, episodes) of each worker's block: consecutive seeds, sizes within one."""
    n = min(workers, episodes)
    sizes = [episodes // n + (k < episodes % n) for k in range(n)]
    starts = np.cumsum([seed, *sizes[:-1]]).tolist()
    return [(int(s), size) for s, size in zip(starts, sizes)]


def parallel_evaluate(path, episodes: int, seed: int, workers: int, *, progress=None, log=None,
                      **options) -> dict:
    """`evaluate` with its seeds split over `workers` Ray tasks (local_ray.session: the caller's
    Ray, else a local one for this call), merged in seed order: the episodes are the serial
    ones (each depends only on its seed), the summary is summarize's over all of them.  The
    first block writes the `log`; `progress` hears each block's episodes in seed order once
    the blocks before it are in.  A bad policy or override is the serial call's ConfigError."""
    from pathlib import Path

    from dt_drake.core.config import ConfigError
    from dt_drake.training import local_ray

    source = load_policy(path).source  # checked here, before any worker starts
    path = Path(path).resolve()  # a Ray worker need not share this process's directory
    log = None if log is None else Path(log).resolve()
    blocks = seed_blocks(seed, episodes, workers)
    with local_ray.session(len(blocks)) as ray:
        task = ray.remote(max_retries=0)(evaluate)
        refs = [task.remote(path, episodes=n, seed=s, log=log if k == 0 else None, **options)
                for k, (s, n) in enumerate(blocks)]
        parts, pending, merged, told = {}, list(refs), [], 0
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            try:
                parts[refs.index(ready[0])] = ray.get(ready[0])
            except ray.exceptions.RayTaskError as e:
                if isinstance(e.cause, ConfigError):
                    raise ConfigError(str(e.cause)) from None
                raise
            while told in parts:  # the blocks in, in seed order
                for episode in parts[told]["episodes"]:
                    if progress is not None:
                        progress(len(merged), episode)
                    merged.append(episode)
                told += 1
    return {**parts[0], "policy": source, "seeds": [seed, seed + episodes - 1],
            "summary": summarize(merged), "episodes": merged}


def save_logs(path, logs: dict) -> None:
    np.savez_compressed(path, **logs)


def write_json(path, data) -> None:
    """`data` as JSON at `path`, replaced whole (a kill leaves the old file or the new one)."""
    from dt_drake.core import atomic_file

    with atomic_file.replacing(path) as f:
        json.dump(data, f, indent=2, allow_nan=False, default=float)
