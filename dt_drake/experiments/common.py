"""What the `dt-drake experiment` pipelines share: which shipped policies and configs they read, the
settings of a full and a --quick run, a stand-in untrained policy, evaluation calls, statistics,
the course figure (paper Fig. 3b) and JSON / markdown writing.

Nothing here trains.  A pipeline judges a policy with `dt_drake.training.evaluate.evaluate` (its
own env, seeded episodes) or `dt_drake.diagrams.simulate.run_simulation` (a scenario with the
policy in the Diagram) and writes `results.json`, `results.md` and PNG figures (matplotlib Agg)
into one folder.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
from pathlib import Path

import numpy as np

from dt_drake.core.config import ConfigError
from dt_drake.experiments import data

# The files the pipelines read, as repository paths: dt_drake.experiments.data finds them (in the
# checkout, the installed package's data or --data-root).
GAP_POLICY = "models/policies/gap_crossing"
FLAT_POLICIES = {"walk": "models/policies/flat_walk", "trot": "models/policies/flat_trot"}
GAP_TRAIN_CONFIG = "training/configs/gap_crossing.yaml"
SWEEPS = "training/sweeps"
HARDWARE_SCENARIO = "diagrams/gaps_hardware.yaml"

# --quick: the physics step and the episode length of every evaluated episode (the gap env at 5 ms
# steps about 1000 control steps a second on one core), and the run-up, short enough for a slow
# (untrained) policy to meet the gaps within the episode.
QUICK_TIME_STEP = 0.005
QUICK_EPISODE_S = 3.0
QUICK_EPISODES = 2
# --quick with the untrained stand-in: a 0.8 m run-up and gaps of U[0.02, 0.04] m, which its
# initial network (a constant mid-range drive) steps over, so that strides over the gap series,
# Table 1's before / after windows and the success counts hold numbers (at the paper's
# U[0.14, 0.20] m it falls into the first gap, measured: 0 of 24 gaps, no stride over a gap).
QUICK_UNTRAINED_TERRAIN = {"scenario.terrain.run_up": 0.8,
                           "scenario.terrain.gap_width_min": 0.02,
                           "scenario.terrain.gap_width_max": 0.04}
# The paper's gap widths at test (Methods "Training ... Gap Crossing": U[0.14, 0.20] m).
TEST_GAP_WIDTHS = {"scenario.terrain.gap_width_min": 0.14, "scenario.terrain.gap_width_max": 0.2}
DPI = 110


# The words every output of a --quick run carries (results.json's stand_in_label, each terminal
# line reporting a figure, each figure's title): with the untrained stand-in policy, or with a
# trained one judged on few short episodes at a coarse step.
STAND_IN_UNTRAINED = "STAND-IN (untrained)"
STAND_IN_QUICK = "STAND-IN (quick check)"


def stand_in_label(quick: bool, untrained: bool) -> str | None:
    """STAND_IN_UNTRAINED for the untrained stand-in, STAND_IN_QUICK for another --quick run,
    None for a measurement."""
    return STAND_IN_UNTRAINED if untrained else STAND_IN_QUICK if quick else None


def stand_in_note(label: str | None) -> dict:
    """results.json's keys saying whether the numbers are a stand-in's."""
    return {"stand_in": label is not None, "stand_in_label": label}


def labelled(text: str, label: str | None) -> str:
    """`text` with the stand-in label in front, when there is one."""
    return f"{label}: {text}" if label else text


def rel(path) -> str:
    """`path` relative to the data root holding it (the checkout, the package's data,
    --data-root) for reports, else as given."""
    return data.rel(path)


# ------------------------------------------------------------------------------------ settings


# First episode seed of the experiments' reported results.  Checkpoints are chosen on seeds
# 1000-1019 (`dt-drake evaluate`'s default start, docs/training.md), so a result reported from
# those seeds would be judged on the episodes it was picked on.
REPORT_SEED = 2000


@dc.dataclass
class Settings:
    """How a pipeline judges its policy.  `episodes`, `seed`, `time_step` None = the pipeline's
    default (full) or the --quick one."""

    quick: bool = False
    episodes: int | None = None
    seed: int = REPORT_SEED
    time_step: float | None = None
    workers: int = 1  # processes evaluating a policy's episodes (evaluate's `workers`)

    def n_episodes(self, full: int, quick: int = QUICK_EPISODES) -> int:
        return self.episodes if self.episodes is not None else (quick if self.quick else full)

    def physics_step(self, full: float = 0.001, quick: float = QUICK_TIME_STEP) -> float:
        return self.time_step if self.time_step is not None else (quick if self.quick else full)

    def episode_changes(self) -> dict:
        """The typed env changes that make a --quick episode short (evaluate's `changes`)."""
        return {"episode.duration": QUICK_EPISODE_S} if self.quick else {}

    def episode_overrides(self) -> list[str]:
        """`episode_changes` as a user writes them (`as_overrides`)."""
        return as_overrides(self.episode_changes())


def as_overrides(changes: dict) -> list[str]:
    """Typed `changes` ({"scenario.terrain.num_gaps": 8, ...}) as a user writes them
    ("key.path=value"): results.json's record of a run, which `dt-drake evaluate --set`
    replays.  Only a record: the code passes the typed changes."""
    return [f"{path}={value}" for path, value in changes.items()]


def require_policy(path, what: str, default: str) -> Path:
    """The policy folder / zip to judge: `path`, or the shipped `default` (a repository path)
    when None; ConfigError when it does not exist (with what to do about it)."""
    if path is not None:
        path = Path(path)
        if not path.exists():
            raise ConfigError(f"--policy: not found: {path}")
        return path
    found = data.path(default)
    if found.exists():
        return found
    if default == GAP_POLICY:
        raise ConfigError(f"{what}: the gap-crossing policy {default} is not shipped yet "
                          "(live runs: training/runs/INDEX.md); pass --policy RUN_DIR (a trained "
                          "run folder) or --quick (an untrained stand-in, to try the pipeline)")
    raise ConfigError(f"{what}: policy {default} not found under "
                      f"{' or '.join(map(str, data.roots()))}; pass --policy RUN_DIR")


# ------------------------------------------------------------------------ an untrained policy


def untrained_run(run_dir, config=None, env_overrides=(), time_step: float | None = None) -> Path:
    """A run folder (train.yaml, env.yaml, policy.zip) holding a freshly initialised SB3 PPO of a
    training config's env and network, trained on nothing: a stand-in policy for --quick.

    `config`: a TrainConfig (e.g. a sweep job's) or None for training/configs/gap_crossing.yaml;
    a user's `env_overrides` are appended to its env overrides; `time_step` (s) steps its env's
    physics (env.yaml records it).  The policy acts with the initial network (action means near
    0: the middle of the action box)."""
    import torch
    from pydrake.common.yaml import yaml_dump_typed
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    from dt_drake.core.scenario import with_time_step
    from dt_drake.training.config import load_train_config, with_env
    from dt_drake.training.train import ACTIVATIONS, make_env

    run_dir = Path(run_dir)
    if config is None:
        config = load_train_config(data.require(GAP_TRAIN_CONFIG, "untrained stand-in"))
    # It saw no observation, so it has no statistics to normalise them with: it acts on the raw
    # ones, and its train.yaml says so (a policy that trained with them is refused without them).
    config = dc.replace(config, run_root=str(run_dir.parent), run_name=run_dir.name, n_envs=1,
                        normalize_observations=False)
    if env_overrides:
        config = with_env(dc.replace(config, env_overrides=[*config.env_overrides,
                                                            *env_overrides]))
    if time_step is not None:
        config = dc.replace(config, env=dc.replace(
            config.env, scenario=with_time_step(config.env.scenario, time_step)))
    config.validate()
    threads = torch.get_num_threads()
    env = make_env(config.env_id, config.env, (), config.seed)()
    try:
        p = config.ppo
        model = PPO("MlpPolicy", DummyVecEnv([lambda: env]), n_steps=p.batch_size,
                    batch_size=p.minibatch_size, n_epochs=p.n_epochs,
                    learning_rate=p.learning_rate, clip_range=p.clip_range, ent_coef=p.ent_coef,
                    gamma=p.gamma, gae_lambda=p.gae_lambda, target_kl=p.target_kl,
                    policy_kwargs=dict(net_arch=dict(pi=list(p.hidden_layers),
                                                     vf=list(p.hidden_layers)),
                                       activation_fn=getattr(torch.nn, ACTIVATIONS[p.activation])),
                    seed=config.seed, device="cpu", verbose=0)
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "train.yaml").write_text(yaml_dump_typed(dc.replace(config, env=None)))
        (run_dir / "env.yaml").write_text(yaml_dump_typed(env.unwrapped.config))
        model.save(str(run_dir / "policy.zip"))
        (run_dir / "UNTRAINED").write_text(
            "A freshly initialised PPO (dt-drake experiment --quick): trained on 0 samples.\n")
    finally:
        env.close()
        torch.set_num_threads(threads)  # make_env pins its process to one thread
    return run_dir


def quick_sweep(sweep_name: str, variants, runs_root, settings: "Settings") -> Path:
    """A sweep folder for a --quick table: for each of `variants` of training/sweeps/
    <sweep_name>.yaml (seed 0), an untrained run folder (untrained_run of the job's own training
    config, at QUICK_TIME_STEP) and its eval.json (the sweep's evaluation with QUICK_EPISODES
    short episodes on the QUICK_UNTRAINED_TERRAIN), as `dt-drake sweep` leaves them.  Returns
    runs_root/<sweep_name>."""
    from dt_drake.apps.sweep import EVAL_FILE, load_sweep

    sweep = load_sweep(data.require(f"{SWEEPS}/{sweep_name}.yaml", f"{sweep_name} --quick"),
                       ["seeds=[0]"], runs_root=runs_root)
    jobs = [j for j in sweep.jobs if j.variant in variants]
    for job in jobs:
        run = untrained_run(job.run_dir, job.config, time_step=QUICK_TIME_STEP)
        ev = evaluate(run, settings, settings.n_episodes(job.evaluation.episodes),
                      settings.physics_step(), QUICK_UNTRAINED_TERRAIN,
                      overrides=job.evaluation.overrides)
        ev["job"] = {"sweep_variant": job.variant, "seed": job.seed, "total_timesteps": 0,
                     "untrained": True}
        write_json(run / EVAL_FILE, ev)
    return sweep.folder


def policy_note(path, untrained: bool) -> dict:
    return {"path": rel(path) if not untrained else "untrained stand-in (temporary run folder)",
            "untrained": untrained}


def gap_policy(policy, settings: Settings, tmp_dir, what: str) -> tuple[Path, bool]:
    """(policy to judge, whether it is the untrained stand-in): `policy`; else with --quick an
    untrained GapCrossing-v0 PPO (training/configs/gap_crossing.yaml at 5 ms) saved under
    tmp_dir; else the shipped models/policies/gap_crossing (ConfigError while not shipped)."""
    if policy is None and settings.quick:
        run = untrained_run(Path(tmp_dir) / "untrained_gap_policy", time_step=QUICK_TIME_STEP)
        return run, True
    path = require_policy(policy, what, GAP_POLICY)
    from dt_drake.builders.policy import load_policy

    load_policy(path)  # not a dt-drake run, a truncated zip: ConfigError before anything runs
    return path, False


def gap_changes(untrained: bool) -> dict:
    """The terrain of the gap tests, typed: the paper's widths, or QUICK_UNTRAINED_TERRAIN for
    the untrained stand-in."""
    return dict(QUICK_UNTRAINED_TERRAIN if untrained else TEST_GAP_WIDTHS)


# ---------------------------------------------------------------------------------- evaluation


def evaluate(policy, settings: Settings, episodes: int, time_step: float, changes=None,
             log=None, overrides=()) -> dict:
    """dt_drake.training.evaluate.evaluate with the settings' seed and --quick changes, then the
    pipeline's typed `changes` (which win), then a user's `overrides` strings (a sweep file's)."""
    from dt_drake.training.evaluate import evaluate as run_evaluate

    return run_evaluate(policy, episodes=episodes, seed=settings.seed, time_step=time_step,
                        changes={**settings.episode_changes(), **(changes or {})},
                        overrides=list(overrides), log=log, workers=settings.workers)


def stat(values) -> dict | None:
    """{"mean", "std", "n"} over the finite numbers among values, or None."""
    xs = [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)
          and math.isfinite(v)]
    if not xs:
        return None
    return {"mean": float(np.mean(xs)), "std": float(np.std(xs)), "n": len(xs)}


def fmt(s, spec: str = ".2f", scale: float = 1.0) -> str:
    """A number or a stat dict for a table: "0.42", "0.42 ± 0.05", "–" when missing."""
    if s is None:
        return "–"
    if isinstance(s, dict):
        text = format(s["mean"] * scale, spec)
        if s.get("n", 1) > 1:
            text += " ± " + format(s["std"] * scale, spec)
        return text
    return format(s * scale, spec)


def finite_or_none(value):
    """JSON-safe number: None for NaN / inf."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def write_json(path, data) -> None:
    Path(path).write_text(json.dumps(data, indent=2, allow_nan=False, default=float) + "\n")


def prepare_out(out_dir) -> Path:
    from dt_drake.apps.plot_cli import prepare_out_dir

    return prepare_out_dir(out_dir)


def figure(width: float, height: float):
    """A matplotlib Figure on the Agg canvas (no pyplot state, no display)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def episode_plots(logs: dict, out_dir, gaps, title: str, label: str | None = None) -> dict:
    """plots.plot_run into out_dir (the per-episode figures: footfall, cpg, drive, base,
    contact_forces, dcm_offset) plus course.png (Fig. 3b), titles behind the stand-in `label`;
    {"files": [...], "skipped": {...}}."""
    from dt_drake.analysis.plots import plot_run

    title = labelled(title, label)
    result = plot_run(logs, out_dir, gaps=gaps, title=title)
    files = [Path(p) for p in result.files]
    path = Path(out_dir) / "course.png"
    plot_course(logs, gaps, path, title)
    files.append(path)
    return {"files": [rel(p) if p.is_absolute() else str(p) for p in files],
            "names": [p.name for p in files], "skipped": dict(result.skipped),
            "gap_time_intervals": [list(map(float, iv)) for iv in result.gap_intervals]}


def plot_course(logs: dict, gaps, path, title: str = "") -> None:
    """Paper Fig. 3b: base and foot positions in the XZ plane over the terrain (platform tops at
    z = 0, the gaps drawn as open intervals)."""
    from dt_drake.core import a1, kinematics, robot_state

    x = np.asarray(logs["robot_state"], dtype=float)
    base = x[:, robot_state.POS]
    feet = np.stack([kinematics.feet_in_world(r[robot_state.POS], r[robot_state.QUAT],
                                              r[robot_state.JOINT_Q]) for r in x])
    ends = [v for g in gaps for v in g]  # the whole gap series, reached or not
    lo = float(min(base[:, 0].min(), feet[:, :, 0].min(), *ends[:1])) - 0.1
    hi = float(max(base[:, 0].max(), feet[:, :, 0].max(), *ends[-1:])) + 0.2
    fig = figure(float(np.clip(3.0 * (hi - lo) + 3.0, 8.0, 32.0)), 3.6)
    ax = fig.add_subplot()
    edges = [lo, *ends, hi]
    for k in range(0, len(edges) - 1, 2):  # platform tops between the gaps
        a, b = edges[k], edges[k + 1]
        if b > a:
            ax.fill_between([a, b], -0.08, 0.0, color="0.75", lw=0,
                            label="platform" if k == 0 else None)
    for k, (a, b) in enumerate(gaps):
        ax.axvspan(a, b, ymax=0.15, color="#9ecae1", alpha=0.6, lw=0,
                   label="gap" if k == 0 else None)
    ax.plot(base[:, 0], base[:, 2], color="k", lw=1.5, label="base")
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    for i, leg in enumerate(a1.LEG_NAMES):
        ax.plot(feet[:, i, 0], feet[:, i, 2], color=colors[i], lw=0.8, label=f"{leg} foot")
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.1, max(0.45, float(base[:, 2].max()) + 0.05))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{title + ': ' if title else ''}base and feet in the XZ plane "
                 f"({len(gaps)} gaps)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.savefig(path, dpi=DPI)


def md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(r) + " |" for r in rows])


def quick_note(policy: dict, settings: Settings) -> list[str]:
    """The markdown lines saying what kind of run this was."""
    lines = []
    if policy.get("untrained"):
        lines.append("**--quick with an untrained policy** (a freshly initialised PPO, 0 samples): "
                     "these numbers test the pipeline end to end, they say nothing about the "
                     "paper's results.")
    elif settings.quick:
        lines.append("**--quick**: few, short episodes at a coarse physics step; a check of the "
                     "pipeline, not a measurement.")
    return lines + [""] if lines else lines
