"""Typed training configuration: PPO with the paper's PyBullet hyper-parameters (Table S.1)."""

import dataclasses as dc
import os
import typing
from pathlib import Path

from dt_drake.core import rates
from dt_drake.core.config import ConfigError, require, require_finite
from dt_drake.core.scenario import NOT_YAML
from dt_drake.task.config import EnvConfig
# The training aids' settings: their YAML keys below (curriculum, start_x_range,
# run_up_restarts, random_phase_share, coupling_assist) each name one registered aid.
from dt_drake.envs.aids import (CouplingAssistConfig, CurriculumConfig,  # noqa: F401
                                RunUpRestartsConfig)


@dc.dataclass
class PpoConfig:
    """Supplementary Table S.1 (the PyBullet experiments, Stable-Baselines3-style PPO)."""

    # Samples per policy update ("batch size" 4096) = n_steps per worker x n_envs.
    batch_size: int = 4096
    # SGD minibatch ("mini-batch size" 128) and epochs per update (10).
    minibatch_size: int = 128
    n_epochs: int = 10
    learning_rate: float = 1e-4
    clip_range: float = 0.2
    ent_coef: float = 0.01
    gamma: float = 0.99
    gae_lambda: float = 0.95
    # Desired KL divergence kl* = 0.01: SB3 stops an update's epochs early past it.
    target_kl: float = 0.01
    # MLP [256, 256] with tanh, for both the policy and the value function.
    hidden_layers: list[int] = dc.field(default_factory=lambda: [256, 256])
    activation: str = "tanh"

    def validate(self, prefix: str = "ppo") -> None:
        for name in ("batch_size", "minibatch_size", "n_epochs"):
            require(getattr(self, name) > 0, f"{prefix}.{name}", "must be > 0")
        require(self.activation in ("tanh", "relu", "elu"), f"{prefix}.activation",
                f"expected tanh, relu or elu, got {self.activation!r}")
        require(all(h > 0 for h in self.hidden_layers), f"{prefix}.hidden_layers", "must be > 0")
        require(0 < self.learning_rate < 1, f"{prefix}.learning_rate", "must lie in (0, 1)")


VEC_ENVS = ("shared_memory", "subprocess")
ENGINES = ("single", "batched")


@dc.dataclass
class TrainConfig:
    # Registered env id (dt_drake/GapCrossing-v0 or dt_drake/FlatTerrain-v0).
    env_id: str = "dt_drake/GapCrossing-v0"
    # Env config YAML, relative to this training config's folder; empty = the id's defaults.
    env_config: str = ""
    # Overrides applied to the env config (key.path=value), e.g. a reward case's weights.
    env_overrides: list[str] = dc.field(default_factory=list)
    # The paper trains 3.5e7 samples in PyBullet (Supplementary S.1).
    total_timesteps: int = 35_000_000
    # Envs stepped in parallel; each rollout takes ppo.batch_size / n_envs steps of each.
    n_envs: int = 2
    # How the envs are stepped: "shared_memory" (SharedMemoryVecEnv: the envs split over
    # `processes` processes, the learner's included, in lockstep through shared memory) or
    # "subprocess" (SB3's SubprocVecEnv: one process per env, pipes).  On this project's 2-vCPU
    # machines a pipe round trip costs about as much as a 2.5 ms env step (docs/performance.md).
    vec_env: str = "shared_memory"
    # shared_memory only: processes the envs are split over; 0 = one per core.
    processes: int = 0
    # "single": one Diagram per env (dt_drake.envs.locomotion_env), stepped as vec_env says;
    # "batched": `robots_per_worker` robots in one plant per process
    # (dt_drake.envs.batched_vec_env; n_envs / robots_per_worker processes, shared memory).
    # Every n_envs index is one robot either way, so the PPO batch layout is the same.
    engine: str = "single"
    # 0: the n_envs robots split as evenly as they go over `processes` (0: one per core).
    robots_per_worker: int = 0
    # batched, gap terrain: lanes of each gap-width level per process; 0 = twice the robots,
    # or episode.terrain_pool if that is more.
    lanes_per_level: int = 0
    # Torch threads of the learner's PPO update (its rollouts always use one).  One by default:
    # on an idle 2-core machine two made the update 1.37 x faster, but with one busy process
    # beside it (an evaluation, a second run) 3.4 x slower, as OpenMP's threads spin on a shared
    # core (`python -m dt_drake.training.bench_update`; docs/journal/performance-sessions.md,
    # session 14).
    update_threads: int = 1
    seed: int = 0
    # Checkpoint (policy + normalisation) at the first rollout end past every this many
    # environment steps ...
    checkpoint_every: int = 100_000
    # ... and at the first rollout end this many minutes of wall time after the last one (or
    # the sitting's start), so a killed run loses at most about that much (not in the paper: a
    # slow run's 100k samples take an hour here).  0 = by samples only.
    checkpoint_minutes: float = 10.0
    # A copy of the checkpoint at the first rollout end past every this many samples goes to
    # the run's kept/ folder, which git does not ignore: the policies a study judges along a
    # long run (issue 34: every 5e6) outlive the machine that trained them.  0 = none.
    keep_every: int = 0
    # Observation normalisation (running mean / std), saved beside the policy.
    normalize_observations: bool = True
    # Where runs go; a run's folder is run_root / run_name.
    run_root: str = "runs"
    run_name: str = ""
    ppo: PpoConfig = dc.field(default_factory=PpoConfig)
    # The training aids, none in the paper: each of the five keys from here to coupling_assist
    # names one registered strategy of dt_drake.envs.aids (`aids()` lists those turned on); the
    # workers' envs run them, evaluation does not.  The batched engine runs the curriculum,
    # start_x_range and random_phase_share, and refuses the others by key.
    curriculum: CurriculumConfig = dc.field(default_factory=CurriculumConfig)
    # Gap terrains, a training aid (not in the paper): each training episode starts the robot at
    # base x ~ U[min, max] m on the run-up instead of x = 0 (a run-up of run_up - x), so fewer
    # samples go to the run-up.  Evaluation always starts at x = 0.  Empty = off.
    start_x_range: list[float] = dc.field(default_factory=list)
    run_up_restarts: RunUpRestartsConfig = dc.field(default_factory=RunUpRestartsConfig)
    # A training aid (not in the paper, whose episodes start at the trot's phases, as evaluation
    # does): this share of the training episodes starts the oscillators at phases ~ U[0, 2 pi)
    # each, so a drive with no coupling meets phase relations far from the trot (e.g. the pronk's)
    # and what they are worth.  0 = off.
    random_phase_share: float = 0.0
    coupling_assist: CouplingAssistConfig = dc.field(default_factory=CouplingAssistConfig)
    # A training aid (not in the paper): physics steps cycled over the workers, worker i at
    # worker_time_steps[i % len], so one batch mixes steps (e.g. [0.001, 0.0025]) and the policy
    # meets the 1 ms contact it is judged at.  Empty = every worker at the env config's step.
    worker_time_steps: list[float] = dc.field(default_factory=list)
    # A training aid (the "warm start from a flat policy"; not in the paper): a run or
    # policy folder (relative to this config's folder, as env_config; e.g.
    # ../../models/policies/flat_trot) whose network the new run starts from, its
    # observations and actions mapped onto this task's (dt_drake.training.warm_start).  Only a
    # new run reads it; a resumed one continues its checkpoint.  Empty = a fresh network.
    warm_start: str = ""
    # The env config the run trains on, typed: env_config with env_overrides, resolved once where
    # the config is loaded (load_train_config, with_env) and passed on as this value; the code
    # changes it typed (dt_drake.core.config.replace_path).  Not a YAML key: train.yaml records
    # the file and the overrides, the run's env.yaml this value.
    env: typing.Optional[EnvConfig] = dc.field(default=None, compare=False, repr=False,
                                               metadata=NOT_YAML)

    def aids(self) -> list:
        """The training aids this config turns on (dt_drake.envs.aids), in the order they run."""
        from dt_drake.envs.aids import from_config

        return from_config(self)

    def validate(self) -> None:
        import dt_drake.envs as envs

        require(self.env_id in envs.ENV_IDS, "env_id",
                f"unknown env id {self.env_id!r}; expected one of {', '.join(envs.ENV_IDS)}")
        require(self.total_timesteps > 0, "total_timesteps", "must be > 0")
        require(self.n_envs >= 1, "n_envs", f"must be >= 1, got {self.n_envs}")
        require(self.vec_env in VEC_ENVS, "vec_env",
                f"unknown {self.vec_env!r}; expected one of {', '.join(VEC_ENVS)}")
        require(self.processes >= 0, "processes", f"must be >= 0 (0 = one per core), "
                f"got {self.processes}")
        require(self.engine in ENGINES, "engine",
                f"unknown {self.engine!r}; expected one of {', '.join(ENGINES)}")
        if self.engine == "batched":
            require(self.robots_per_worker == 0 or (self.robots_per_worker >= 1 and
                                                    self.n_envs % self.robots_per_worker == 0),
                    "robots_per_worker", f"must be 0 (split n_envs over the processes) or divide "
                    f"n_envs ({self.n_envs}), got {self.robots_per_worker}")
            require(self.lanes_per_level >= 0, "lanes_per_level", "must be >= 0")
        require(isinstance(self.update_threads, int) and self.update_threads >= 1,
                "update_threads", f"must be an integer >= 1, got {self.update_threads!r}")
        require(self.checkpoint_every > 0, "checkpoint_every", "must be > 0")
        require(self.keep_every >= 0, "keep_every",
                f"must be >= 0 (0: none), got {self.keep_every}")
        require_finite([self.checkpoint_minutes], "checkpoint_minutes")
        require(self.checkpoint_minutes >= 0, "checkpoint_minutes",
                f"must be >= 0 (0 = by samples only), got {self.checkpoint_minutes}")
        require(self.ppo.batch_size % self.n_envs == 0, "ppo.batch_size",
                f"must be a multiple of n_envs ({self.ppo.batch_size} % {self.n_envs} != 0)")
        require(self.ppo.batch_size >= self.ppo.minibatch_size, "ppo.minibatch_size",
                "must be <= ppo.batch_size")
        self.ppo.validate("ppo")
        self.curriculum.validate("curriculum")
        require(not self.curriculum.gap_widths or self.env_id == envs.GAP_CROSSING_ID,
                "curriculum.gap_widths", f"needs a gap terrain ({envs.GAP_CROSSING_ID})")
        require(not self.start_x_range or len(self.start_x_range) == 2, "start_x_range",
                f"needs [min, max], got {self.start_x_range!r}")
        require(not self.start_x_range or self.env_id == envs.GAP_CROSSING_ID,
                "start_x_range", f"needs a gap terrain ({envs.GAP_CROSSING_ID})")
        self.run_up_restarts.validate("run_up_restarts")
        require(0 <= self.random_phase_share <= 1, "random_phase_share",
                f"must be in [0, 1], got {self.random_phase_share}")
        self.coupling_assist.validate("coupling_assist")
        for i, h in enumerate(self.worker_time_steps):
            rates.check_physics_step(h, f"worker_time_steps[{i}]")
        require(not self.run_up_restarts.probability or self.env_id == envs.GAP_CROSSING_ID,
                "run_up_restarts", f"needs a gap terrain ({envs.GAP_CROSSING_ID})")
        if self.engine == "batched":  # once each aid's own settings are known to be sound
            from dt_drake.envs.aids import refused_on_batched

            for key, why in refused_on_batched(self.aids()):
                require(False, key, f"not on the batched engine: {why} (engine: single runs it)")


def load_train_config(path, overrides=()) -> TrainConfig:
    from dt_drake.core.scenario import load_scenario

    if path is not None and not Path(path).is_file():
        raise ConfigError(f"training config not found: {path}")
    config = load_scenario(path, overrides, schema=TrainConfig)
    if config.env_config:
        config.env_config = env_config_path(config.env_config, path)
    if config.warm_start and path is not None and not Path(config.warm_start).is_absolute():
        config.warm_start = str((Path(path).parent / config.warm_start).resolve())
    if not config.run_name:
        config.run_name = Path(path).stem if path else "run"
    return with_env(config)


def env_config_path(value: str, config_path=None) -> str:
    """An env_config value as an absolute path: relative ones are read from the folder of the
    training config at `config_path` (None: the working directory); ConfigError when no file."""
    env_path = Path(value)
    if not env_path.is_absolute() and config_path is not None:
        env_path = Path(config_path).parent / env_path
    if not env_path.is_file():
        raise ConfigError(f"env_config: env config file not found: {env_path}")
    return str(env_path.resolve())


def with_env(config: TrainConfig) -> TrainConfig:
    """`config` with `env` resolved from its env_config file (or the env id's defaults) and its
    env_overrides: where those strings become the typed EnvConfig (ConfigError naming the key)."""
    from dt_drake.core.scenario import load_scenario
    from dt_drake.task.config import env_config_schema

    env = load_scenario(config.env_config or None, config.env_overrides,
                        schema=env_config_schema(config.env_id))
    return dc.replace(config, env=env)


# TrainConfig's fields that name files, read relative to the config file's folder.
PATH_FIELDS = ("env_config", "warm_start")


def relative_to(config: TrainConfig, folder) -> TrainConfig:
    """`config` with its PATH_FIELDS relative to `folder`, as load_train_config reads them from a
    config file there: a run folder's train.yaml then names no machine's checkout, and resumes
    wherever the repository is cloned (training/snapshot_run.py rebases it when it moves).
    Without `env`, the code's value: what the file holds."""
    folder = Path(folder).resolve()
    relative = {name: os.path.relpath(Path(getattr(config, name)).resolve(), folder)
                for name in PATH_FIELDS if getattr(config, name)}
    return dc.replace(config, env=None, **relative)
