"""A trained policy as plain numpy: load an SB3 PPO run once, then act without torch at 100 Hz.

`load_policy(path)` accepts a run folder (uses policy.zip, or its newest checkpoint) or a policy
.zip (a run's policy.zip or checkpoints/ppo_<n>_steps.zip); the observation normalisation and the
env config are found beside it.  The same object drives the env-free `PolicySystem` in simulation
and on the robot.
"""

import dataclasses as dc
import pickle
import zipfile

import numpy as np

from dt_drake.core import run_folder
from dt_drake.core.config import ConfigError

_ACTIVATIONS = {"Tanh": np.tanh, "ReLU": lambda x: np.maximum(x, 0.0),
                "ELU": lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0)))}


@dc.dataclass
class LoadedPolicy:
    env_id: str
    env_config: object  # the run's resolved EnvConfig (typed)
    layers: list  # [(W, b)] of the policy MLP
    activation: object
    head: tuple  # (W, b) of the action mean
    obs_mean: np.ndarray | None = None
    obs_var: np.ndarray | None = None
    clip_obs: float = 10.0
    epsilon: float = 1e-8
    source: str = ""
    log_std: np.ndarray | None = None  # the training Gaussian's, for `sample`
    # The physics step(s) it was trained at: env.yaml's, or the steps its workers cycled over.
    trained_time_steps: tuple = ()

    @property
    def trained_step_record(self):
        """The training step for a report: one number, or the list a mixed-step run cycled."""
        steps = self.trained_time_steps
        return steps[0] if len(steps) == 1 else list(steps)

    @property
    def observation_size(self) -> int:
        return self.layers[0][0].shape[1]

    @property
    def action_size(self) -> int:
        return self.head[0].shape[0]

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_mean is None:
            return obs
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def mean(self, obs: np.ndarray) -> np.ndarray:
        """The Gaussian's mean for one observation, unclipped."""
        obs = np.asarray(obs, dtype=np.float64)
        if obs.shape != (self.observation_size,):
            raise ValueError(f"observation: expected {self.observation_size} values, got "
                             f"shape {obs.shape}")
        h = self.normalize(obs)
        for W, b in self.layers:
            h = self.activation(W @ h + b)
        W, b = self.head
        return W @ h + b

    @property
    def action_bound(self) -> float:
        """Its env's action space is [-b, b]: b = 1 / action.scale (1 unless the env scales)."""
        return 1.0 / self.env_config.action.scale

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic action (the Gaussian's mean) clipped to the action space, as SB3's
        predict."""
        b = self.action_bound
        return np.clip(self.mean(obs), -b, b)

    def sample(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """An action drawn as in training (mean + std * N(0, 1), std = exp(log_std)) and
        clipped to the action space, as SB3's predict(deterministic=False) feeds a Box env."""
        if self.log_std is None:
            raise ConfigError(f"policy: {self.source} has no exploration std to sample with")
        noise = rng.standard_normal(self.action_size)
        b = self.action_bound
        return np.clip(self.mean(obs) + np.exp(self.log_std) * noise, -b, b)


def load_env_config(env_id: str, path):
    """A run's resolved env.yaml, typed with the schema of its env id."""
    from dt_drake.core.scenario import load_scenario
    from dt_drake.task.config import env_config_schema

    return load_scenario(path, (), env_config_schema(env_id))


def load_policy(path) -> LoadedPolicy:
    """The policy of a run folder or policy .zip, checked against the env it was trained on:
    a file that is not an SB3 zip, a missing or unreadable normaliser of a run that trained
    with one, or a network whose observation or action size is not its env's is a ConfigError
    naming the file (numbers from such a policy would mean nothing)."""
    from stable_baselines3 import PPO

    policy_zip, stats_path, run = run_folder.policy_files(path)
    if not zipfile.is_zipfile(policy_zip):
        raise ConfigError(f"policy: {policy_zip} is not a zip file (an SB3 policy .zip)")
    if not (run / run_folder.ENV_CONFIG).is_file() or not (run / run_folder.TRAIN_CONFIG).is_file():
        raise ConfigError(f"policy: {run} lacks {run_folder.ENV_CONFIG} / "
                          f"{run_folder.TRAIN_CONFIG} (not a dt-drake run)")
    if stats_path is None and run_folder.read_normalize_observations(run):
        raise ConfigError(
            f"policy: {run_folder.expected_stats(policy_zip, run)} is missing: the policy was "
            f"trained on normalised observations ({run / run_folder.TRAIN_CONFIG}: "
            "normalize_observations) and acts meaninglessly without their statistics")
    env_id = run_folder.read_env_id(run)
    env_config = load_env_config(env_id, run / run_folder.ENV_CONFIG)
    try:
        model = PPO.load(str(policy_zip), device="cpu")
    except Exception as e:  # a truncated or foreign zip: say which file
        raise ConfigError(f"policy: cannot load {policy_zip} as an SB3 policy: {e}") from None
    net = model.policy
    layers, activation = [], None
    for module in net.mlp_extractor.policy_net:
        name = type(module).__name__
        if name == "Linear":
            layers.append((module.weight.detach().numpy().astype(np.float64),
                           module.bias.detach().numpy().astype(np.float64)))
        elif name in _ACTIVATIONS:
            activation = _ACTIVATIONS[name]
        else:
            raise ConfigError(f"policy: unsupported layer {name} in {policy_zip}")
    head = (net.action_net.weight.detach().numpy().astype(np.float64),
            net.action_net.bias.detach().numpy().astype(np.float64))
    log_std = getattr(net, "log_std", None)
    steps = (run_folder.read_worker_time_steps(run)
             or [env_config.scenario.plant_config.time_step])
    loaded = LoadedPolicy(env_id, env_config, layers, activation or (lambda x: x), head,
                          source=str(policy_zip), trained_time_steps=tuple(steps),
                          log_std=None if log_std is None
                          else log_std.detach().numpy().astype(np.float64).copy())
    _check_sizes(loaded, run / run_folder.ENV_CONFIG)
    if stats_path is not None:
        _load_stats(loaded, stats_path)
    return loaded


def _check_sizes(loaded: LoadedPolicy, env_yaml) -> None:
    """The network's input and output against the observation and action of its env config."""
    from dt_drake.task import observations

    cfg = loaded.env_config
    n_obs = observations.observation_size(observations.resolve_groups(cfg.observation.groups),
                                          cfg.action.size)
    for what, net_size, env_size in (("action", loaded.action_size, cfg.action.size),
                                     ("observation", loaded.observation_size, n_obs)):
        if net_size != env_size:
            raise ConfigError(f"policy: {loaded.source} has {net_size} {what} values, but the env "
                              f"of {env_yaml} has {env_size} (a checkpoint of another config?)")


def _load_stats(loaded: LoadedPolicy, stats_path) -> None:
    """The observation normalisation of SB3's VecNormalize file, checked for the policy's size."""
    try:
        with open(stats_path, "rb") as f:
            stats = pickle.load(f)
        mean = np.asarray(stats.obs_rms.mean, dtype=np.float64)
        var = np.asarray(stats.obs_rms.var, dtype=np.float64)
        clip_obs, epsilon = float(stats.clip_obs), float(stats.epsilon)
    except Exception as e:  # truncated, not a pickle, not VecNormalize's: say which file
        raise ConfigError(f"policy: cannot read the observation statistics {stats_path}: "
                          f"{type(e).__name__}: {e}") from None
    if mean.shape != (loaded.observation_size,) or var.shape != mean.shape:
        raise ConfigError(f"policy: {stats_path} normalises {mean.size} observations, the "
                          f"policy takes {loaded.observation_size}")
    loaded.obs_mean, loaded.obs_var = mean, var
    loaded.clip_obs, loaded.epsilon = clip_obs, epsilon
