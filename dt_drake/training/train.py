"""PPO training over parallel envs (SharedMemoryVecEnv by default), resumable, with the run
folder as the record (its layout: `dt_drake.core.run_folder`)."""

import collections
import csv
import io
import os
import pickle
import signal
import threading
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from dt_drake.core import atomic_file
from dt_drake.core import run_folder as rf
from dt_drake.core.config import ConfigError, replace_paths
from dt_drake.core.run_folder import latest_checkpoint
from dt_drake.training.config import TrainConfig, relative_to, with_env
from dt_drake.training.warm_start import NORM_CLIP, warm_start

ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU"}
COLUMNS = ["timesteps", "episodes", "mean_return", "mean_forward_speed_mps",
           "mean_episode_length", "samples_per_s", "wall_s", "gap_success", "curriculum_level",
           "action_std", "ppo_epochs", "coupling_assist"]
# The PPO settings a resumed run takes from its config (they replace the checkpoint's); the
# network and the batch layout are the checkpoint's and must match.
RESUMABLE_PPO = ("learning_rate", "clip_range", "ent_coef", "gamma", "gae_lambda", "target_kl",
                 "n_epochs")


def make_env(env_id: str, env_config, overrides=(), seed: int | None = None, aids=()):
    """A factory that builds the env in whichever process calls it (Simulators do not pickle),
    running the training aids `aids` (dt_drake.envs.aids; TrainConfig.aids()).  `env_config` is
    the typed EnvConfig (it pickles, so the factory reaches a worker process; training passes
    `worker_env`'s) or a YAML path, with a user's `overrides` strings on top."""

    def build():
        import torch

        import dt_drake.envs  # noqa: F401  (registers the ids in a fresh worker)
        # A worker runs one env on one core: no intra-op threads to spin against the others.
        torch.set_num_threads(1)
        from stable_baselines3.common.monitor import Monitor

        env = gym.make(env_id, config=env_config or None, overrides=list(overrides))
        env.unwrapped.use_aids(aids)
        env = Monitor(env)
        if seed is not None:
            env.reset(seed=seed)
        return env

    return build


def batched_block_sizes(config: TrainConfig) -> list[int]:
    """Robots per process of the batched engine: robots_per_worker each, or (0) the n_envs
    robots split as evenly as they go over `processes` (0: one per core)."""
    if config.robots_per_worker:
        return [config.robots_per_worker] * (config.n_envs // config.robots_per_worker)
    workers = min(config.processes or os.cpu_count() or 1, config.n_envs)
    return [len(part) for part in np.array_split(np.arange(config.n_envs), workers)]


def make_batched_block(config: TrainConfig, worker: int, robots: int):
    """A factory of one process's BatchedVecEnv (`robots` robots on `worker_env`'s env config;
    worker `worker`'s own lanes; the config's training aids), built in whichever process calls
    it (the typed env config pickles; BatchedVecEnv works on its own copy)."""
    env, lanes = worker_env(config, worker, batched=True), config.lanes_per_level
    aids = config.aids()

    def build():
        import torch

        from dt_drake.envs.batched_vec_env import BatchedVecEnv

        torch.set_num_threads(1)
        return BatchedVecEnv(env, robots, lanes, aids=aids, seed=worker)

    return build


def batched_venv(config: TrainConfig):
    """The batched engine: one BatchedVecEnv per process (`batched_block_sizes`), in lockstep
    through shared memory, with SB3's episode records (VecMonitor)."""
    from stable_baselines3.common.vec_env import VecMonitor

    from dt_drake.envs.shm_vec_env import SharedMemoryVecEnv

    sizes = batched_block_sizes(config)
    blocks = [make_batched_block(config, w, robots) for w, robots in enumerate(sizes)]
    if len(sizes) > 1:
        pin_worker_threads()
    venv = SharedMemoryVecEnv(blocks, block_sizes=sizes)
    return VecMonitor(venv), (f"batched: {len(sizes)} process(es) of "
                              f"{'/'.join(str(n) for n in sorted(set(sizes)))} robots in one plant")


def typed_env(config: TrainConfig):
    """`config.env`, or (a TrainConfig built in code without it) its env_config and
    env_overrides resolved as `load_train_config` resolves them."""
    return config.env if config.env is not None else with_env(config).env


def resolved_env_config(config: TrainConfig):
    """The env config the run trains on: `typed_env(config)`.  Training aids that do not fit its
    terrain are refused here, on one env built from it, before any worker starts."""
    resolved = typed_env(config)
    env = make_env(config.env_id, resolved)()
    try:
        env.unwrapped.use_aids(config.aids())
        if config.engine == "batched":
            from dt_drake.envs.batched_vec_env import check_batched

            check_batched(resolved)
        return resolved
    finally:
        env.close()


def worker_env(config: TrainConfig, worker: int, batched: bool = False):
    """Worker `worker`'s env config, typed: `config.env` with its own terrain pool (seeds
    terrain.seed + worker * pool + k, k < pool, so n workers train on n * pool distinct terrains
    instead of the same pool each; nothing for flat terrain or a fresh terrain per episode; the
    batched engine offsets its lanes itself) and, with `worker_time_steps`, its physics step."""
    env = typed_env(config)
    changes = {}
    pool = env.episode.terrain_pool
    if not batched and worker and pool and env.scenario.terrain.kind != "flat":
        changes["scenario.terrain.seed"] = env.scenario.terrain.seed + worker * pool
    if config.worker_time_steps:
        steps = config.worker_time_steps
        changes["scenario.plant_config.time_step"] = steps[worker % len(steps)]
    if not changes:
        return env
    out = replace_paths(env, changes)
    out.validate()
    return out


def pin_worker_threads() -> None:
    """One BLAS / OpenMP thread in every process started from here on (the env workers): each
    worker owns one core; their numpy and torch must not spin extra threads against each other."""
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[var] = "1"


class LearningCurve:
    """SB3 callback writing one row per rollout: steps, mean episode return and forward speed,
    the samples per second of that rollout plus the update before it, the training wall time so
    far (summed over resumed sittings), the mean fraction of gaps crossed over the same episodes
    (gap terrains), the gap-width curriculum's level, the policy's mean action std (its
    exploration noise, on the [-1, 1] action scale) and the epochs the PPO update before the
    rollout ran (SB3 stops an update once a minibatch's KL passes 1.5 x ppo.target_kl; blank at
    a sitting's first row).  A run resumed from a checkpoint at
    `resume_at` samples drops the rows logged after it (a sitting stopped between checkpoints),
    so the curve stays one curve; an older file (fewer columns) gets today's header.  The file
    is rewritten whole at every row (`atomic_file`): a kill leaves the previous rows or the new
    ones, never a torn line.

    It also sets the learner's torch threads for each phase: one while the workers step (a
    batch of a few observations gains nothing from more, and more threads spin on the workers'
    cores), `update_threads` for the PPO update (TrainConfig.update_threads: why one by
    default)."""

    def __new__(cls, path: Path, update_threads: int = 1, curriculum=None,
                resume_at: int | None = None, assist=None):
        import torch
        from stable_baselines3.common.callbacks import BaseCallback

        class _Curve(BaseCallback):
            def __init__(self):
                super().__init__()
                self.path, self.speeds, self.successes = path, [], []
                self.curriculum = curriculum
                self.wall = 0.0
                self.rows = []  # dicts of COLUMNS, the file's rows
                if path.exists():
                    with path.open() as f:
                        self.rows = [r for r in csv.DictReader(f)
                                     if resume_at is None or int(r["timesteps"]) <= resume_at]
                    if self.rows and self.rows[-1].get("wall_s"):
                        self.wall = float(self.rows[-1]["wall_s"])
                    if self.rows and curriculum is not None and \
                            self.rows[-1].get("curriculum_level"):
                        curriculum.level = int(self.rows[-1]["curriculum_level"])
                self._write()  # rows past the checkpoint dropped, today's header
                self.clock = self.steps_at_clock = None
                self.epochs_seen = None  # the model's epoch count at the last rollout's end

            def _on_rollout_start(self) -> None:
                torch.set_num_threads(1)
                if self.clock is None:
                    self.clock, self.steps_at_clock = time.perf_counter(), self.num_timesteps

            def _on_step(self) -> bool:
                for info in self.locals.get("infos", []):
                    metrics = info.get("episode_metrics")
                    if not metrics:
                        continue
                    if metrics.get("mean_forward_speed_mps") is not None:
                        self.speeds.append(metrics["mean_forward_speed_mps"])
                    if metrics.get("gaps_total"):
                        success = metrics["gaps_crossed"] / metrics["gaps_total"]
                        self.successes.append(success)
                        if self.curriculum is not None:
                            self.curriculum.record(success, self.training_env)
                return True

            def _on_rollout_end(self) -> None:
                torch.set_num_threads(update_threads)
                now = time.perf_counter()
                rate = (self.num_timesteps - self.steps_at_clock) / (now - self.clock)
                self.wall += now - self.clock
                self.clock, self.steps_at_clock = now, self.num_timesteps
                self.logger.record("dt_drake/samples_per_s", rate)
                epochs = self.model._n_updates - self.epochs_seen \
                    if self.epochs_seen is not None else ""
                self.epochs_seen = self.model._n_updates
                episodes = list(self.model.ep_info_buffer)
                row = [self.num_timesteps, len(self.speeds),
                       float(np.mean([e["r"] for e in episodes])) if episodes else "",
                       float(np.mean(self.speeds[-len(episodes):])) if self.speeds and episodes
                       else "",
                       float(np.mean([e["l"] for e in episodes])) if episodes else "",
                       round(rate, 1), round(self.wall, 1),
                       float(np.mean(self.successes[-len(episodes):]))
                       if self.successes and episodes else "",
                       self.curriculum.level if self.curriculum is not None else "",
                       round(mean_action_std(self.model), 4), epochs,
                       assist.applied if assist is not None else ""]
                self.rows.append(dict(zip(COLUMNS, row)))
                self._write()
                for column in ("mean_forward_speed_mps", "gap_success", "curriculum_level",
                               "ppo_epochs"):
                    value = row[COLUMNS.index(column)]
                    if value != "":
                        self.logger.record(f"dt_drake/{column}", value)

            def _write(self) -> None:
                text = io.StringIO(newline="")
                writer = csv.DictWriter(text, COLUMNS, extrasaction="ignore")
                writer.writeheader()
                writer.writerows(self.rows)
                atomic_file.write_text(self.path, text.getvalue())

        return _Curve()


def save_policy(model, policy: Path, statistics: Path) -> None:
    """`model` to `policy` and its observation statistics (its VecNormalize, if it has one) to
    `statistics`, each file replaced whole; the statistics first, so that a policy on disk has
    its statistics beside it (`latest_checkpoint` takes the newest checkpoint zip)."""
    normalize = model.get_vec_normalize_env()
    if normalize is not None:
        with atomic_file.replacing(statistics, "wb") as f:
            pickle.dump(normalize, f)  # what VecNormalize.save writes
    with atomic_file.replacing(policy, "wb") as f:
        model.save(f)


def save_checkpoint(model, run_dir: Path, folder: str = rf.CHECKPOINTS) -> None:
    """A checkpoint of `model` at its step count (`save_policy`) in `folder` of the run."""
    steps = model.num_timesteps
    (run_dir / folder).mkdir(exist_ok=True)
    save_policy(model, rf.checkpoint_zip(run_dir, steps, folder),
                rf.checkpoint_stats(run_dir, steps, folder))


class Checkpoints:
    """SB3 callback: a checkpoint at the end of the first rollout at or past every
    `every` samples, and at the end of the first rollout `minutes` (0: never) of wall time
    after the sitting's start or its last checkpoint, so a killed run loses at most that much
    time.  At a rollout's end, after its learning-curve row (place it after LearningCurve), so
    that the rows up to a checkpoint are on disk before it and a resume continues the curve
    without a gap.  With `keep` > 0, the first rollout end past every `keep` samples also saves
    one to kept/."""

    def __new__(cls, run_dir: Path, every: int, minutes: float, keep: int = 0):
        from stable_baselines3.common.callbacks import BaseCallback

        class _Checkpoints(BaseCallback):
            def _on_training_start(self) -> None:
                self.last_steps, self.last_time = self.num_timesteps, time.monotonic()

            def _on_step(self) -> bool:
                return True

            def _on_rollout_end(self) -> None:
                due_steps = self.num_timesteps // every > self.last_steps // every
                due_time = minutes > 0 and time.monotonic() - self.last_time >= 60 * minutes
                due_keep = keep > 0 and self.num_timesteps // keep > self.last_steps // keep
                if due_keep:
                    save_checkpoint(self.model, run_dir, rf.KEPT)
                if due_steps or due_time or due_keep:
                    save_checkpoint(self.model, run_dir)
                    self.last_steps, self.last_time = self.num_timesteps, time.monotonic()

        return _Checkpoints()


class CouplingAssistSchedule:
    """TrainConfig.coupling_assist over the run: at each rollout's start, the strength for the
    samples trained so far goes to every worker (its aid's update; a worker's next episode
    takes it).  `applied` is the strength last sent, the learning curve's coupling_assist."""

    def __init__(self, config):
        self.config, self.applied = config, None

    def apply(self, venv, samples: int) -> None:
        w = round(self.config.strength_at(samples), 4)
        if w != self.applied:
            venv.env_method("update_aid", "coupling_assist", strength=w)
            self.applied = w

    def callback(self):
        from stable_baselines3.common.callbacks import BaseCallback

        schedule = self

        class _Assist(BaseCallback):
            def _on_rollout_start(self) -> None:
                schedule.apply(self.training_env, self.num_timesteps)

            def _on_step(self) -> bool:
                return True

        return _Assist()


def mean_action_std(model) -> float:
    """Mean std of the PPO policy's diagonal Gaussian over its actions."""
    return float(model.policy.log_std.detach().exp().mean())


def set_action_std(model, std) -> None:
    """Set the policy's exploration std (SB3 keeps log std as a state-independent parameter): one
    value for every action, one per block of four (mu, omega[, x_off], legs FR, FL, RR, RL), or
    one per action."""
    import torch

    stds = np.atleast_1d(np.asarray(std, dtype=float))
    n = model.policy.log_std.numel()
    if stds.size == n // 4 and n % 4 == 0:
        stds = np.repeat(stds, 4)
    if stds.size not in (1, n) or not np.all(stds > 0):
        raise ConfigError(f"--action-std: expected 1, {n // 4} (one per block of four) or {n} "
                          f"values > 0 for this policy's {n} actions, got {stds.tolist()}")
    with torch.no_grad():
        model.policy.log_std.copy_(torch.as_tensor(np.log(np.broadcast_to(stds, (n,))),
                                                   dtype=model.policy.log_std.dtype))


def check_resumable(path, config: TrainConfig) -> None:
    """ConfigError when the config's network, batch or minibatch is not checkpoint `path`'s (a
    resumed run keeps its layout).  Read from the saved model alone, before any worker starts."""
    from stable_baselines3 import PPO

    p = config.ppo
    try:
        model = PPO.load(str(path), device="cpu")
    except Exception as e:  # a truncated or foreign zip: say which file
        raise ConfigError(f"--resume: cannot load the checkpoint {path}: {e}") from None
    arch = model.policy.net_arch
    layout = {"ppo.batch_size": (model.n_steps * model.n_envs, p.batch_size),
              "ppo.hidden_layers": (list(arch["pi"] if isinstance(arch, dict) else arch),
                                    list(p.hidden_layers)),
              "ppo.activation": (model.policy.activation_fn.__name__, ACTIVATIONS[p.activation]),
              "ppo.minibatch_size": (model.batch_size, p.minibatch_size)}
    for key, (saved, configured) in layout.items():
        if saved != configured:
            raise ConfigError(f"{key}: the checkpoint {path} has {saved}, the config {configured}; "
                              "a resumed run keeps its network and batch layout")


def resume_ppo(path, venv, config: TrainConfig, tensorboard_log: str):
    """The checkpoint's PPO (checked by `check_resumable`) with the config's RESUMABLE_PPO
    settings and its worker count (the batch stays ppo.batch_size: steps per worker = batch /
    n_envs)."""
    from stable_baselines3 import PPO

    settings = {name: getattr(config.ppo, name) for name in RESUMABLE_PPO}
    settings["n_steps"] = config.ppo.batch_size // config.n_envs
    return PPO.load(str(path), env=venv, device="cpu", tensorboard_log=tensorboard_log,
                    custom_objects=settings)


class GapCurriculum:
    """The level of `CurriculumConfig`: records each finished episode's fraction of gaps crossed
    and, when the window's mean reaches `promote_at`, moves every worker to the next width range
    (each worker's curriculum aid, dt_drake.envs.aids.GapCurriculum, takes the level)."""

    def __init__(self, config, level: int = 0):
        self.config, self.level = config, level
        self.recent = collections.deque(maxlen=config.window)

    @property
    def widths(self) -> list[float]:
        return self.config.gap_widths[self.level]

    def apply(self, venv) -> None:
        venv.env_method("update_aid", "curriculum", level=self.level)

    def record(self, success: float, venv) -> None:
        self.recent.append(success)
        full = len(self.recent) == self.recent.maxlen
        if full and self.level + 1 < len(self.config.gap_widths) and \
                float(np.mean(self.recent)) >= self.config.promote_at:
            self.level += 1
            self.recent.clear()
            self.apply(venv)
            print(f"curriculum: level {self.level}, gap widths U{self.widths} m", flush=True)


def check_curriculum_level(curve: Path, config: TrainConfig, resume_at: int) -> None:
    """A resumed run restarts its curriculum at the level of the learning curve's last row up to
    its checkpoint at `resume_at` samples (LearningCurve keeps those rows); refuse a level that
    the config's `curriculum.gap_widths` has no entry for (a run branched with a longer
    curriculum and resumed without it), before any worker starts."""
    levels = len(config.curriculum.gap_widths)
    if not levels or not curve.exists():
        return
    with curve.open() as f:
        logged = [r["curriculum_level"] for r in csv.DictReader(f)
                  if r.get("curriculum_level") and int(r["timesteps"]) <= resume_at]
    if logged and int(logged[-1]) >= levels:
        raise ConfigError(
            f"--resume: {curve} ends at curriculum level {logged[-1]}, but curriculum.gap_widths "
            f"has {levels} levels (0-{levels - 1}); resume with the run's own curriculum "
            f"(its {rf.TRAIN_CONFIG} lists it)")


def _ppo(config: TrainConfig, venv, checkpoint, tensorboard_log: str):
    """A new PPO with the config's Table S.1 settings, or the checkpoint's (resume_ppo)."""
    import torch
    from stable_baselines3 import PPO

    if checkpoint:
        return resume_ppo(checkpoint[0], venv, config, tensorboard_log)
    p = config.ppo
    activation = getattr(torch.nn, ACTIVATIONS[p.activation])
    return PPO(
        "MlpPolicy", venv, n_steps=p.batch_size // config.n_envs, batch_size=p.minibatch_size,
        n_epochs=p.n_epochs, learning_rate=p.learning_rate, clip_range=p.clip_range,
        ent_coef=p.ent_coef, gamma=p.gamma, gae_lambda=p.gae_lambda, target_kl=p.target_kl,
        policy_kwargs=dict(net_arch=dict(pi=list(p.hidden_layers), vf=list(p.hidden_layers)),
                           activation_fn=activation),
        tensorboard_log=tensorboard_log, seed=config.seed, device="cpu", verbose=0)


def train(config: TrainConfig, *, resume: bool = False, progress_bar: bool = True,
          action_std=None) -> Path:
    """Train PPO as configured; returns the run folder.  `resume` continues from its newest
    checkpoint (same network and batch layout; the config's RESUMABLE_PPO settings replace the
    saved ones), or starts afresh, saying so, when there is none (a sitting killed before its
    first); without it an existing run folder with checkpoints, a policy or a learning curve is
    refused.  Every file of the run folder is replaced whole (`dt_drake.core.atomic_file`), and
    checkpoints come at rollout ends (`Checkpoints`), so a run killed at any instant resumes
    from its newest complete checkpoint with its learning curve whole.  `action_std` (a number
    or a list, `set_action_std`) sets the policy's exploration std before training (a one-off:
    the learning curve's action_std column records it).  The end of a run is saved as a
    checkpoint too, so every run can be resumed (e.g. to a larger total_timesteps); a resumed run
    reseeds its workers from its step count, so it meets new terrains rather than replaying the
    first sitting's."""
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize
    from pydrake.common.yaml import yaml_dump_typed

    from dt_drake.envs.shm_vec_env import SharedMemoryVecEnv

    run_dir = Path(config.run_root) / config.run_name
    checkpoint = latest_checkpoint(run_dir) if run_dir.exists() else None
    used = [name for name in (rf.CHECKPOINTS, rf.POLICY, rf.LEARNING_CURVE)
            if (run_dir / name).exists()]
    if used and not resume:
        raise ConfigError(f"run folder {run_dir} is not new ({', '.join(used)}); pass --resume "
                          "to continue it or choose another run_name")
    if resume and checkpoint is None:
        # A sitting killed before its first checkpoint: nothing trained survives; its learning
        # curve rows go (LearningCurve keeps the rows up to resume_at = 0).
        print(f"{run_dir}: --resume: no checkpoint in {run_dir / rf.CHECKPOINTS}; starting "
              "the run afresh", flush=True)
    for folder in (run_dir, run_dir / rf.CHECKPOINTS):
        if folder.is_dir():
            for path in atomic_file.remove_partials(folder):
                print(f"{run_dir}: removed {path.name}, a write a killed sitting left unfinished",
                      flush=True)
    if checkpoint:
        check_resumable(checkpoint[0], config)
        check_curriculum_level(run_dir / rf.LEARNING_CURVE, config, checkpoint[2])
    elif config.warm_start:
        rf.policy_files(config.warm_start)  # a missing folder fails before the run starts
    run_dir.mkdir(parents=True, exist_ok=True)
    if config.env is None:  # a config built in code: its env resolved as a loaded one's is
        config = with_env(config)
    env_config = resolved_env_config(config)  # what env.yaml records

    factories = [make_env(config.env_id, worker_env(config, i), (), config.seed + i,
                          config.aids())
                 for i in range(config.n_envs)] if config.engine == "single" else []
    if config.n_envs > 1 and config.engine == "single":
        pin_worker_threads()
    if config.engine == "batched":
        venv, stepped_in = batched_venv(config)
    elif config.n_envs == 1:
        venv, stepped_in = DummyVecEnv(factories), "in-process"
    elif config.vec_env == "shared_memory":
        venv = SharedMemoryVecEnv(factories, processes=config.processes or None)
        stepped_in = f"{venv.processes} processes, shared memory"
    else:
        venv, stepped_in = SubprocVecEnv(factories), f"{config.n_envs} subprocesses"
    done = checkpoint[2] if checkpoint else 0
    try:
        venv.seed(config.seed + done)
        if config.normalize_observations:
            if checkpoint and checkpoint[1]:
                venv = VecNormalize.load(str(checkpoint[1]), venv)
            else:
                venv = VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=NORM_CLIP)
        model = _ppo(config, venv, checkpoint, str(run_dir / rf.TENSORBOARD))
        if config.warm_start and not checkpoint:
            print(warm_start(model, venv, config.warm_start, env_config), flush=True)
        if action_std is not None:
            before = mean_action_std(model)
            set_action_std(model, action_std)
            print(f"action std {before:.3f} -> "
                  f"{','.join(f'{v:g}' for v in np.atleast_1d(action_std))}", flush=True)
        # Written once the config and the std are known to fit the checkpoint.
        atomic_file.write_text(run_dir / rf.TRAIN_CONFIG,
                               yaml_dump_typed(relative_to(config, run_dir)))
        atomic_file.write_text(run_dir / rf.ENV_CONFIG, yaml_dump_typed(env_config))
        curriculum = GapCurriculum(config.curriculum) if config.curriculum.gap_widths else None
        stop = StopOnSignal()
        assist = CouplingAssistSchedule(config.coupling_assist) \
            if config.coupling_assist.gait else None
        callbacks = CallbackList([
            stop.callback(),
            *([assist.callback()] if assist is not None else []),
            LearningCurve(run_dir / rf.LEARNING_CURVE, update_threads=config.update_threads,
                          curriculum=curriculum, resume_at=checkpoint[2] if checkpoint else 0,
                          assist=assist),
            Checkpoints(run_dir, config.checkpoint_every, config.checkpoint_minutes,
                        config.keep_every),
        ])
        if curriculum is not None:  # its level is the learning curve's last (a resumed run)
            curriculum.apply(venv)
        if assist is not None:  # a resumed run's first episodes take its strength at `done`
            assist.apply(venv, done)
        remaining = config.total_timesteps - done
        steps = config.worker_time_steps or [env_config.scenario.plant_config.time_step]
        print(f"{run_dir}: {config.env_id} to {config.total_timesteps:,} samples "
              f"({max(remaining, 0):,} to go; PPO collects {config.ppo.batch_size} per update, so "
              f"the count rounds up to a whole update), {config.n_envs} envs "
              f"({stepped_in}), physics step "
              f"{', '.join(f'{h * 1e3:g}' for h in steps)} ms"
              + (" (cycled over the envs)" if config.worker_time_steps else ""), flush=True)
        if remaining > 0:
            with stop:
                model.learn(total_timesteps=remaining, callback=callbacks, tb_log_name="ppo",
                            reset_num_timesteps=checkpoint is None, progress_bar=progress_bar)
        if stop.requested:
            print(f"{run_dir}: stopped by {stop.requested} at {model.num_timesteps:,} samples; "
                  "saving a checkpoint", flush=True)
        save_checkpoint(model, run_dir)
        # Then the run's own pair (a kill between the two files leaves the checkpoint complete,
        # and the resume writes both again).
        save_policy(model, run_dir / rf.POLICY, run_dir / rf.VECNORMALIZE)
    finally:
        venv.close()
    print(f"{run_dir}: {model.num_timesteps:,} samples trained", flush=True)
    if stop.requested:
        raise KeyboardInterrupt  # the CLI's exit status 130, once everything is saved
    return run_dir


class StopOnSignal:
    """`with StopOnSignal() as stop:` Ctrl-C (SIGINT) and TERM only set `stop.requested` (the
    signal's name); `stop.callback()`, an SB3 callback, then ends `learn` at the next env step
    (after the PPO update, if one is running), so the run saves a checkpoint at the samples it
    reached.  Raising from the signal handler instead could land inside a lock (a torch or
    multiprocessing one) and hang the exit.  A second signal of the same kind acts at once.
    Only in the main thread; elsewhere the signals keep their handlers."""

    def __init__(self):
        self.requested = None
        self._before = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._before = {s: signal.signal(s, self._handle)
                            for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc):
        for s, handler in self._before.items():
            signal.signal(s, handler)
        self._before = {}

    def _handle(self, signum, frame):
        self.requested = signal.Signals(signum).name
        signal.signal(signum, self._before.get(signum, signal.SIG_DFL))

    def callback(self):
        from stable_baselines3.common.callbacks import BaseCallback

        stop = self

        class _Stop(BaseCallback):
            def _on_step(self) -> bool:
                return stop.requested is None

        return _Stop()

