"""Sweeps: train + evaluate jobs (variants x seeds) as Ray tasks, resumable, a run folder each.

A sweep file (typed YAML, `SweepConfig`; shipped ones in training/sweeps/) names a base training
config, the variants (training-config overrides), the seeds, the training budget and the
evaluation.  Every job trains with `dt_drake.training.train.train` into

    runs_root/<sweep name>/<variant>_seed<k>/      the usual run folder (dt_drake.training.train)
                                    eval.json     `dt_drake.training.evaluate.evaluate` output: the
                                                  marker of a finished job
                                    error.log     the traceback of the last failed attempt

and the sweep folder gets `sweep_summary.json` / `sweep_summary.md` (rewritten as jobs finish) and,
when the sweep file names a `table`, that experiment's results (`results/`: results.json,
results.md, a PNG; dt_drake.experiments).

A rerun skips finished jobs (eval.json present), evaluates trained ones (policy.zip for the same
budget), resumes the others from their newest checkpoint and starts the rest afresh.  A failed
job is reported with its error and does not stop the others.

Jobs run as Ray tasks: on a local Ray started for the sweep (one task per core by default: a job
asks for n_envs CPUs, and n_envs is 1, the in-process DummyVecEnv, unless the sweep says
otherwise) or on an existing cluster (`address`), whose nodes must see the same paths (configs,
runs_root) and have dt_drake installed.
"""

# (No `from __future__ import annotations`: pydrake's yaml_load_typed needs real types.)
import dataclasses as dc
import json
import os
import re
import time
import traceback
from pathlib import Path

from dt_drake.core import run_folder as rf
from dt_drake.core.config import ConfigError, require
from dt_drake.core.rates import PHYSICS_DT, check_physics_step

# Experiment tables a sweep can end with (dt_drake.experiments.<name>.run(runs_dir, out_dir)).
TABLES = ("observation_cases", "couplings", "reward_cases")
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
EVAL_FILE = rf.EVALUATION
ERROR_FILE = "error.log"
SUMMARY_JSON = "sweep_summary.json"
SUMMARY_MD = "sweep_summary.md"
RESULTS_DIR = "results"


@dc.dataclass
class EvaluationSettings:
    """How every job's policy is judged (dt_drake.training.evaluate.evaluate)."""

    # Seeded episodes (seeds seed, seed + 1, ...); Fig. 5 judges 14 attempts of four gaps.
    episodes: int = 14
    seed: int = 1000
    # Physics step of the evaluation, s: the paper's 1 ms, whatever the training step.
    time_step: float = PHYSICS_DT
    # Env overrides for the evaluation only, e.g. episode.metrics_dcm=true (lateral DCM offset).
    overrides: list[str] = dc.field(default_factory=list)

    def validate(self, prefix: str = "evaluation") -> None:
        require(self.episodes >= 1, f"{prefix}.episodes", f"must be >= 1, got {self.episodes}")
        check_physics_step(self.time_step, f"{prefix}.time_step")


@dc.dataclass
class Variant:
    """One line of the sweep: the base training config with these changes."""

    # Names the run folders <name>_seed<k>; letters, digits, _ . - (an experiment table reads it).
    name: str = ""
    # Env config, relative to the base training config's folder (as in a training config), e.g.
    # observation_cases/03_lidar.yaml; empty keeps the base's.
    env_config: str = ""
    # Training-config overrides (key.path=value), after the sweep's own.
    overrides: list[str] = dc.field(default_factory=list)
    # Env overrides appended to the base's env_overrides and the sweep's.
    env_overrides: list[str] = dc.field(default_factory=list)


@dc.dataclass
class SweepConfig:
    # Sweep name: the folder under runs_root; empty = the sweep file's stem.
    name: str = ""
    # Base training config (dt_drake.training.config.TrainConfig YAML), relative to this file.
    base: str = ""
    # Experiment table written at the end from the sweep folder: one of TABLES, or empty.
    table: str = ""
    variants: list[Variant] = dc.field(default_factory=list)
    seeds: list[int] = dc.field(default_factory=lambda: [0])
    # Environment steps per job; 0 keeps the base config's total_timesteps.
    total_timesteps: int = 0
    # Env workers per job (1 = DummyVecEnv in the task's process); a job asks Ray for n_envs CPUs.
    n_envs: int = 1
    # Training-config and env overrides for every job (before each variant's).
    overrides: list[str] = dc.field(default_factory=list)
    env_overrides: list[str] = dc.field(default_factory=list)
    evaluation: EvaluationSettings = dc.field(default_factory=EvaluationSettings)
    # Where sweep folders go (relative to the working directory); --runs-root overrides it.
    runs_root: str = "runs"

    def validate(self) -> None:
        require(self.name == "" or bool(NAME.match(self.name)), "name",
                f"letters, digits, _ . - only, got {self.name!r}")
        require(bool(self.base), "base", "the base training config is required")
        require(self.table == "" or self.table in TABLES, "table",
                f"expected one of {', '.join(TABLES)} or empty, got {self.table!r}")
        require(bool(self.variants), "variants", "needs at least one variant")
        seen = set()
        for i, v in enumerate(self.variants):
            key = f"variants[{i}].name"
            require(bool(NAME.match(v.name)), key,
                    f"letters, digits, _ . - (not starting with _ . -), got {v.name!r}")
            require(v.name not in seen, key, f"duplicate variant name {v.name!r}")
            seen.add(v.name)
        require(bool(self.seeds), "seeds", "needs at least one seed")
        require(len(set(self.seeds)) == len(self.seeds), "seeds", f"duplicate seeds {self.seeds}")
        require(min(self.seeds) >= 0, "seeds", f"must be >= 0, got {self.seeds}")
        require(self.total_timesteps >= 0, "total_timesteps", "must be >= 0 (0 = the base's)")
        require(self.n_envs >= 1, "n_envs", f"must be >= 1, got {self.n_envs}")
        require(bool(self.runs_root), "runs_root", "must not be empty")
        self.evaluation.validate("evaluation")


@dc.dataclass
class Job:
    name: str  # <variant>_seed<k>
    variant: str
    seed: int
    config: object  # TrainConfig, resolved (absolute env_config, run_root, run_name)
    evaluation: EvaluationSettings

    @property
    def run_dir(self) -> Path:
        return Path(self.config.run_root) / self.config.run_name

    @property
    def cpus(self) -> int:
        return int(self.config.n_envs)


@dc.dataclass
class Sweep:
    config: SweepConfig
    path: Path | None
    folder: Path  # runs_root / name, absolute
    jobs: list[Job]


# ----------------------------------------------------------------------------------- loading

def load_sweep(path, overrides=(), *, runs_root=None) -> Sweep:
    """The sweep file with `overrides` ("key.path=value"), validated, and its jobs planned: every
    job's training config and env config are loaded and validated here, so a bad key stops the
    sweep before anything trains (ConfigError naming the variant and the key)."""
    from dt_drake.core.scenario import load_scenario

    path = Path(path)
    config = load_scenario(path, overrides, schema=SweepConfig)
    base = Path(config.base)
    if not base.is_absolute():
        base = path.parent / base
    if not base.is_file():
        raise ConfigError(f"base: training config not found: {base}")
    base = base.resolve()
    config.base = str(base)
    if not config.name:
        config.name = path.stem
        require(bool(NAME.match(config.name)), "name",
                f"the file stem {config.name!r} is not a valid sweep name; set name:")
    folder = Path(runs_root or config.runs_root).expanduser().resolve() / config.name
    config.runs_root = str(folder.parent)
    jobs = []
    for i, variant in enumerate(config.variants):
        for seed in config.seeds:
            try:
                jobs.append(_plan_job(config, variant, seed, base, folder))
            except ConfigError as e:
                raise ConfigError(f"variants[{i}] ({variant.name}, seed {seed}): {e}") from None
    return Sweep(config=config, path=path.resolve(), folder=folder, jobs=jobs)


# The training-config keys a sweep sets itself (its own fields and the job's name and seed).
SWEEP_KEYS = ("n_envs", "total_timesteps", "env_config", "seed", "run_root", "run_name")


def _plan_job(config: SweepConfig, variant: Variant, seed: int, base: Path, folder: Path) -> Job:
    """The job's training config: the base with the sweep's and the variant's overrides (the
    user's strings), then the sweep's own settings as typed values, then its env resolved with
    the sweep's and the variant's env overrides; the evaluation's env is checked too."""
    from dt_drake.training.config import env_config_path, load_train_config, with_env

    name = f"{variant.name}_seed{seed}"
    user = [*config.overrides, *variant.overrides]
    for assignment in user:
        key = assignment.partition("=")[0].strip()
        require(key not in SWEEP_KEYS, "overrides",
                f"{key} is the sweep's to set (its own field, the variant's or the job's), "
                f"got {assignment!r}")
    train_config = load_train_config(base, user)
    own = {"n_envs": config.n_envs, "seed": seed, "run_root": str(folder), "run_name": name,
           "env_overrides": [*train_config.env_overrides, *config.env_overrides,
                             *variant.env_overrides]}
    if config.total_timesteps:
        own["total_timesteps"] = config.total_timesteps
    if variant.env_config:
        own["env_config"] = env_config_path(variant.env_config, base)
    train_config = dc.replace(train_config, **own)
    train_config.validate()
    try:
        train_config = with_env(train_config)
    except ConfigError as e:
        raise ConfigError(f"env config: {e}") from None
    ev = config.evaluation
    try:  # the evaluation's env: the trained one at the evaluation's step, its overrides on top
        from dt_drake.core.config import replace_path
        from dt_drake.core.scenario import with_overrides

        with_overrides(replace_path(train_config.env, "scenario.plant_config.time_step",
                                    ev.time_step), ev.overrides)
    except ConfigError as e:
        raise ConfigError(f"evaluation.overrides: {e}") from None
    return Job(name=name, variant=variant.name, seed=seed, config=train_config, evaluation=ev)


# ------------------------------------------------------------------------------------ jobs

def job_state(job: Job) -> dict:
    """What a run would do now: {"state": done | evaluate | resume | new, "steps": ...}."""
    run_dir = job.run_dir
    if (run_dir / EVAL_FILE).is_file():
        return {"state": "done"}
    if _trained(run_dir, job.config.total_timesteps):
        return {"state": "evaluate"}
    checkpoint = rf.latest_checkpoint(run_dir) if run_dir.is_dir() else None
    if checkpoint:
        return {"state": "resume", "steps": checkpoint[2]}
    return {"state": "new"}


def _trained(run_dir: Path, total_timesteps: int) -> bool:
    """policy.zip written by a training of this budget (train() saves it only at the end)."""
    import yaml

    if not ((run_dir / rf.POLICY).is_file() and (run_dir / rf.TRAIN_CONFIG).is_file()):
        return False
    try:
        recorded = yaml.safe_load((run_dir / rf.TRAIN_CONFIG).read_text()) or {}
    except yaml.YAMLError:
        return False
    return recorded.get("total_timesteps") == total_timesteps


# What a training sitting leaves in its run folder: train() refuses a folder holding any of them
# unless it resumes, and a job with no checkpoint is started as "new", so they are cleared first.
TRAINING_LEFTOVERS = (rf.CHECKPOINTS, rf.POLICY, rf.VECNORMALIZE, rf.LEARNING_CURVE, rf.TENSORBOARD)


def clear_stale(run_dir: Path) -> list[str]:
    """Remove what a sitting that left no checkpoint wrote (a partial learning curve, TensorBoard
    logs, an empty checkpoints folder): nothing there can be resumed, and train() would refuse
    the folder.  Returns the names removed."""
    import shutil

    removed = []
    for name in TRAINING_LEFTOVERS:
        path = run_dir / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()
        else:
            continue
        removed.append(name)
    return removed


def run_job(job: Job) -> dict:
    """Train (fresh or resumed) and evaluate one job in this process; never raises: a failure is
    returned as {"status": "failed", "error": ..., "traceback": ...} and kept in error.log."""
    from dt_drake.training.evaluate import evaluate, write_json
    from dt_drake.training.train import train

    start = time.perf_counter()
    run_dir = job.run_dir
    state = job_state(job)
    out = {"job": job.name, "action": state["state"], "resumed_from": state.get("steps")}
    phase = "train"
    try:
        if state["state"] == "done":
            return {**out, "status": "skipped", "wall_s": 0.0}
        if state["state"] == "new":
            out["cleared"] = clear_stale(run_dir)
        if state["state"] in ("new", "resume"):
            train(job.config, resume=state["state"] == "resume", progress_bar=False)
        phase = "evaluate"
        ev = job.evaluation
        result = evaluate(run_dir, episodes=ev.episodes, seed=ev.seed, time_step=ev.time_step,
                          overrides=ev.overrides)
        result["job"] = {"sweep_variant": job.variant, "seed": job.seed,
                         "total_timesteps": job.config.total_timesteps}
        partial = run_dir / (EVAL_FILE + ".partial")
        write_json(partial, result)
        os.replace(partial, run_dir / EVAL_FILE)  # eval.json appears whole or not at all
        (run_dir / ERROR_FILE).unlink(missing_ok=True)
        return {**out, "status": "done", "wall_s": time.perf_counter() - start}
    except Exception as e:  # noqa: BLE001  (any failure is the job's, reported, not the sweep's)
        trace = traceback.format_exc()
        try:
            run_dir.mkdir(parents=True, exist_ok=True)
            (run_dir / ERROR_FILE).write_text(f"{phase} failed\n{trace}")
        except OSError:
            pass
        return {**out, "status": "failed", "phase": phase, "error": f"{type(e).__name__}: {e}",
                "traceback": trace, "wall_s": time.perf_counter() - start}


# ----------------------------------------------------------------------------------- running

def run_sweep(sweep: Sweep, *, address: str | None = None, max_parallel: int | None = None,
              log=print) -> dict:
    """Run every unfinished job of `sweep` as a Ray task; write the sweep summary and the table.

    Ray: an already initialised Ray in this process is used as it is; otherwise `address`
    ("auto", "ray://host:10001", "host:6379") joins a running cluster, and without it a local
    Ray is started for the sweep with one CPU per core (max_parallel x the largest job's CPUs
    when max_parallel is given) and shut down at the end.  `max_parallel` also caps the jobs
    in flight.  Returns the summary (see write_summary)."""
    require(max_parallel is None or max_parallel >= 1, "--max-parallel", "must be >= 1")
    sweep.folder.mkdir(parents=True, exist_ok=True)
    states = {job.name: job_state(job) for job in sweep.jobs}
    results = {job.name: {"job": job.name, "status": "skipped", "action": "done", "wall_s": 0.0}
               for job in sweep.jobs if states[job.name]["state"] == "done"}
    todo = [job for job in sweep.jobs if job.name not in results]
    log(f"sweep {sweep.config.name}: {len(sweep.jobs)} jobs, {len(results)} finished, "
        f"{len(todo)} to run -> {sweep.folder}")
    start = time.perf_counter()
    if todo:
        _run_on_ray(todo, results, states, address, max_parallel, log,
                    on_result=lambda: write_summary(sweep, results, time.perf_counter() - start))
    summary = write_summary(sweep, results, time.perf_counter() - start)
    if sweep.config.table:
        summary["table"] = build_table(sweep, log)
        write_summary(sweep, results, time.perf_counter() - start, table=summary["table"])
    counts = summary["counts"]
    log(f"sweep {sweep.config.name}: {counts['done']} done, {counts['skipped']} skipped, "
        f"{counts['failed']} failed -> {sweep.folder / SUMMARY_MD}")
    return summary


def _run_on_ray(todo, results, states, address, max_parallel, log, on_result) -> None:
    from dt_drake.training import local_ray

    cpus = (max_parallel * max(job.cpus for job in todo) if max_parallel
            else max(os.cpu_count() or 1, max(job.cpus for job in todo)))
    with local_ray.session(cpus, address) as ray:
        available = ray.cluster_resources().get("CPU", 0)
        for job in todo:
            require(job.cpus <= available, f"{job.name}: n_envs",
                    f"needs {job.cpus} CPUs, the Ray cluster has {available:g}")
        task = ray.remote(max_retries=0)(run_job)
        pending, inflight = list(todo), {}
        total, finished = len(todo), 0
        while pending or inflight:
            while pending and (max_parallel is None or len(inflight) < max_parallel):
                job = pending.pop(0)
                state = states[job.name]
                log(f"  start {job.name}: {state['state']}"
                    + (f" from {state['steps']} steps" if state.get("steps") else ""))
                inflight[task.options(num_cpus=job.cpus).remote(job)] = job
            ready, _ = ray.wait(list(inflight), num_returns=1)
            for ref in ready:
                job = inflight.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as e:  # noqa: BLE001  (worker died, task cancelled, ...)
                    result = {"job": job.name, "action": states[job.name]["state"],
                              "status": "failed", "phase": "ray",
                              "error": f"{type(e).__name__}: {e}", "wall_s": None}
                results[job.name] = result
                finished += 1
                wall = result.get("wall_s")
                log(f"  [{finished}/{total}] {job.name}: {result['status']}"
                    + (f" in {wall:.0f} s" if wall else "")
                    + (f": {result['error']}" if result["status"] == "failed" else ""))
                on_result()


# ---------------------------------------------------------------------------------- summary

SUMMARY_METRICS = ("success_rate", "cot", "peak_force_n", "mean_abs_dcm_offset_y",
                   "mean_forward_speed_mps", "episode_return")


def _metric(summary: dict, key: str):
    value = summary.get(key)
    if isinstance(value, dict):
        value = value.get("mean")
    return value


def write_summary(sweep: Sweep, results: dict, wall_s: float, table: dict | None = None) -> dict:
    """sweep_summary.json and .md in the sweep folder: every job's status (done, skipped,
    failed, or not run yet), error and evaluation numbers (from its eval.json)."""
    rows = []
    for job in sweep.jobs:
        r = results.get(job.name, {"status": "not run"})
        row = {"job": job.name, "variant": job.variant, "seed": job.seed,
               "run_dir": str(job.run_dir), "status": r["status"], "action": r.get("action"),
               "resumed_from": r.get("resumed_from"), "wall_s": r.get("wall_s")}
        if r.get("cleared"):
            row["cleared"] = r["cleared"]
        if r["status"] == "failed":
            row.update(phase=r.get("phase"), error=r.get("error"),
                       traceback=r.get("traceback"))
        eval_path = job.run_dir / EVAL_FILE
        if eval_path.is_file():
            s = json.loads(eval_path.read_text())["summary"]
            row["eval"] = {k: _metric(s, k) for k in SUMMARY_METRICS}
            row["eval"].update(episodes=s.get("episodes"), falls=s.get("falls"),
                               gaps_crossed=s.get("gaps_crossed"), gaps_total=s.get("gaps_total"))
        rows.append(row)
    counts = {k: sum(row["status"] == k for row in rows)
              for k in ("done", "skipped", "failed", "not run")}
    summary = {"sweep": sweep.config.name, "sweep_file": str(sweep.path),
               "folder": str(sweep.folder), "base": sweep.config.base,
               "total_timesteps": sweep.jobs[0].config.total_timesteps if sweep.jobs else None,
               "wall_s": wall_s, "counts": counts, "jobs": rows}
    if table is not None:
        summary["table"] = table
    (sweep.folder / SUMMARY_JSON).write_text(json.dumps(summary, indent=2, default=str) + "\n")
    (sweep.folder / SUMMARY_MD).write_text(_summary_markdown(summary))
    return summary


def _fmt(value, spec: str = ".3g") -> str:
    return "" if value is None else format(value, spec)


def _summary_markdown(summary: dict) -> str:
    c = summary["counts"]
    lines = [f"# Sweep {summary['sweep']}", "",
             f"`{summary['sweep_file']}` on `{summary['base']}`, "
             f"{summary['total_timesteps']} steps per job. "
             f"{c['done']} done, {c['skipped']} skipped (finished before), {c['failed']} failed, "
             f"{c['not run']} not run; {summary['wall_s']:.0f} s.", "",
             "| job | status | action | wall (s) | success | CoT | peak force (N) | "
             "DCM offset y (m) | error |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in summary["jobs"]:
        ev = row.get("eval") or {}
        action = row["action"] or ""
        if row.get("resumed_from"):
            action += f" from {row['resumed_from']}"
        error = (row.get("error") or "").replace("|", "\\|").replace("\n", " ")
        lines.append(f"| {row['job']} | {row['status']} | {action} | {_fmt(row['wall_s'], '.0f')} "
                     f"| {_fmt(ev.get('success_rate'), '.2f')} | {_fmt(ev.get('cot'))} "
                     f"| {_fmt(ev.get('peak_force_n'), '.0f')} "
                     f"| {_fmt(ev.get('mean_abs_dcm_offset_y'))} | {error[:300]} |")
    table = summary.get("table")
    if table:
        lines += ["", f"Table {table['name']}: " + (f"`{table['results_md']}`"
                                                   if "results_md" in table
                                                   else f"failed: {table['error']}")]
    return "\n".join(lines) + "\n"


def build_table(sweep: Sweep, log=print) -> dict:
    """Run the sweep's experiment table on its folder into folder/results; a failure of the
    table is reported, not raised (the jobs' results stand)."""
    import importlib

    out_dir = sweep.folder / RESULTS_DIR
    try:
        module = importlib.import_module(f"dt_drake.experiments.{sweep.config.table}")
        module.run(sweep.folder, out_dir)
    except Exception as e:  # noqa: BLE001
        log(f"table {sweep.config.table} failed: {type(e).__name__}: {e}")
        return {"name": sweep.config.table, "error": f"{type(e).__name__}: {e}"}
    log(f"table {sweep.config.table} -> {out_dir / 'results.md'}")
    return {"name": sweep.config.table, "results_json": str(out_dir / "results.json"),
            "results_md": str(out_dir / "results.md")}
