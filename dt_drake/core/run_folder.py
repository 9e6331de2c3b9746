"""The layout of a training run's folder, one place for training, policy loading and sweeps.

    train.yaml          the resolved training config (its `env_id` says which env schema)
    env.yaml            the resolved env config (what evaluate / play / PolicySystem rebuild)
    policy.zip          the final policy (SB3 PPO)           vecnormalize.pkl  observation stats
    checkpoints/        ppo_<steps>_steps.zip + ppo_vecnormalize_<steps>_steps.pkl
    tb/                 TensorBoard logs                     learning_curve.csv  per-rollout means
    eval.json           a sweep's evaluation of the run
                        (dt_drake.apps.sweep, read by the experiment tables)

A shipped policy (models/policies/<name>/) is a run folder without checkpoints/ and tb/.
Plain file-system code: no torch, no SB3, no env.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

from dt_drake.core.config import ConfigError

TRAIN_CONFIG = "train.yaml"
ENV_CONFIG = "env.yaml"
POLICY = "policy.zip"
VECNORMALIZE = "vecnormalize.pkl"
CHECKPOINTS = "checkpoints"
# Checkpoints at every `keep_every` samples, copied out of checkpoints/ (which git ignores) so
# that the ones a study judges travel with the run's committed state.
KEPT = "kept"
LEARNING_CURVE = "learning_curve.csv"
TENSORBOARD = "tb"
EVALUATION = "eval.json"
CHECKPOINT_PREFIX = "ppo"  # SB3 CheckpointCallback's name_prefix

_CHECKPOINT = re.compile(r"ppo_(\d+)_steps\.zip")


def checkpoint_zip(run_dir: Path, steps: int, folder: str = CHECKPOINTS) -> Path:
    return Path(run_dir) / folder / f"{CHECKPOINT_PREFIX}_{steps}_steps.zip"


def checkpoint_stats(run_dir: Path, steps: int, folder: str = CHECKPOINTS) -> Path:
    """The VecNormalize file SB3's CheckpointCallback saves beside checkpoint `steps`."""
    return Path(run_dir) / folder / f"{CHECKPOINT_PREFIX}_vecnormalize_{steps}_steps.pkl"


def checkpoint_steps(path: Path) -> int | None:
    """The step count of a checkpoint zip's name (ppo_<n>_steps.zip), else None."""
    match = _CHECKPOINT.fullmatch(Path(path).name)
    return int(match.group(1)) if match else None


def latest_checkpoint(run_dir: Path):
    """(policy zip, vecnormalize pkl or None, steps) of the newest checkpoint, or None.  A run
    folder without checkpoints but with its policy.zip (as shipped under models/policies/, or a
    training/snapshot_run.py snapshot) resumes from that, at the step count saved in the zip."""
    run_dir = Path(run_dir)
    final = run_dir / POLICY
    if not (run_dir / CHECKPOINTS).is_dir() and final.is_file():
        with zipfile.ZipFile(final) as z:  # SB3's "data" entry is JSON with num_timesteps
            steps = int(json.loads(z.read("data"))["num_timesteps"])
        stats = run_dir / VECNORMALIZE
        return final, stats if stats.exists() else None, steps
    found = []
    for path in (run_dir / CHECKPOINTS).glob(f"{CHECKPOINT_PREFIX}_*_steps.zip"):
        steps = checkpoint_steps(path)
        if steps is not None:
            found.append((steps, path))
    if not found:
        return None
    steps, policy = max(found)
    stats = checkpoint_stats(run_dir, steps)
    return policy, stats if stats.exists() else None, steps


def policy_files(path) -> tuple[Path, Path | None, Path]:
    """(policy zip, vecnormalize pkl or None, run folder) for a run folder (its policy.zip, else
    its newest checkpoint) or a policy zip (a run's policy.zip, or checkpoints/ or
    kept/ppo_<n>_steps.zip)."""
    path = Path(path)
    if path.is_dir():
        run = path
        policy = run / POLICY
        if not policy.exists():
            found = latest_checkpoint(run)
            if found is None:
                raise ConfigError(f"policy: no {POLICY} or checkpoint in {run}")
            return found[0], found[1], run
        stats = run / VECNORMALIZE
        return policy, stats if stats.exists() else None, run
    if path.suffix != ".zip" or not path.is_file():
        raise ConfigError(f"policy: expected a run folder or a policy .zip, got {path}")
    steps = checkpoint_steps(path)
    if steps is not None:
        run = path.parent.parent
        stats = checkpoint_stats(run, steps, path.parent.name)
    else:
        stats, run = path.parent / VECNORMALIZE, path.parent
    return path, stats if stats.exists() else None, run


def expected_stats(policy_zip: Path, run_dir: Path) -> Path:
    """Where the observation statistics of `policy_zip` belong: beside a checkpoint (or a kept
    one) its ppo_vecnormalize_<n>_steps.pkl, beside a run's policy.zip its vecnormalize.pkl."""
    steps = checkpoint_steps(policy_zip)
    folder = Path(policy_zip).parent.name
    if steps is not None and folder in (CHECKPOINTS, KEPT):
        return checkpoint_stats(run_dir, steps, folder)
    return Path(run_dir) / VECNORMALIZE


def _train_record(run_dir: Path) -> dict:
    """A run's train.yaml read as plain YAML (no training schema: this module stays plain)."""
    import yaml

    path = Path(run_dir) / TRAIN_CONFIG
    try:
        recorded = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError(f"policy: cannot read {path}: {e}") from None
    if not isinstance(recorded, dict):
        raise ConfigError(f"policy: {path} is not a mapping")
    return recorded


def read_env_id(run_dir: Path) -> str:
    """The env id a run trained on (train.yaml's `env_id`: the training schema's default when the
    file does not name one)."""
    from dt_drake.task.config import GAP_CROSSING_ID

    env_id = _train_record(run_dir).get("env_id", GAP_CROSSING_ID)
    if not isinstance(env_id, str):
        raise ConfigError(f"policy: {Path(run_dir) / TRAIN_CONFIG}: env_id must be a string, "
                          f"got {env_id!r}")
    return env_id


def read_normalize_observations(run_dir: Path) -> bool:
    """Whether a run trained with observation normalisation (train.yaml's
    `normalize_observations`, the training schema's default true when the file does not say)."""
    value = _train_record(run_dir).get("normalize_observations", True)
    if not isinstance(value, bool):
        raise ConfigError(f"policy: {Path(run_dir) / TRAIN_CONFIG}: normalize_observations must "
                          f"be true or false, got {value!r}")
    return value


def read_worker_time_steps(run_dir: Path) -> list[float]:
    """The physics steps a run's workers cycled over (train.yaml's `worker_time_steps`), [] when
    every worker ran env.yaml's step."""
    steps = _train_record(run_dir).get("worker_time_steps") or []
    if not isinstance(steps, list) or not all(isinstance(h, (int, float)) for h in steps):
        raise ConfigError(f"policy: {Path(run_dir) / TRAIN_CONFIG}: worker_time_steps must be "
                          f"a list of seconds, got {steps!r}")
    return [float(h) for h in steps]
