"""Evaluate a trained policy over seeded episodes of its own env, and replay one rollout."""

import json
import math

import gymnasium as gym
import numpy as np

from dt_drake.policy import LoadedPolicy, load_policy
from dt_drake.rates import PHYSICS_DT

# Metrics averaged over episodes (mean and std); the gap counts are summed instead.
AVERAGED = ("distance_m", "mean_forward_speed_mps", "cot", "cv_stride_duration", "cv_stride_length",
            "mean_angular_velocity", "peak_force_n", "peak_force_excess_n", "mean_abs_dcm_offset_y",
            "min_base_height_m", "duration_s")


def run_episode(env, policy: LoadedPolicy, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    total, steps, info = 0.0, 0, {}
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs).astype(np.float32))
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    metrics = dict(info.get("episode_metrics") or {})
    metrics.update(episode_return=total, steps=steps, terminated=bool(terminated),
                   termination_reason=info.get("termination_reason"), seed=seed)
    return metrics


def summarize(episodes: list[dict]) -> dict:
    summary = {"episodes": len(episodes)}
    for key in AVERAGED + ("episode_return",):
        values = [e[key] for e in episodes if isinstance(e.get(key), (int, float))
                  and math.isfinite(e[key])]
        summary[key] = ({"mean": float(np.mean(values)), "std": float(np.std(values))}
                        if values else None)
    total = sum(e.get("gaps_total") or 0 for e in episodes)
    crossed = sum(e.get("gaps_crossed") or 0 for e in episodes)
    summary.update(gaps_total=total, gaps_crossed=crossed,
                   success_rate=crossed / total if total else None,
                   falls=sum(bool(e.get("fell")) for e in episodes))
    return summary


def evaluate(path, episodes: int = 5, seed: int = 1000, *, time_step: float = PHYSICS_DT,
             overrides=(), progress=None) -> dict:
    """Metrics of `episodes` seeded rollouts (seeds seed, seed + 1, ...) of the deterministic
    policy in its own env, at physics step `time_step` (the paper's 1 ms unless told otherwise,
    whatever step it was trained at), with env `overrides` ("key.path=value") on top.
    `progress(k, episode)` is called after each episode."""
    import dt_drake.envs  # noqa: F401

    policy = load_policy(path)
    trained_step = policy.env_config.scenario.plant_config.time_step
    env = gym.make(policy.env_id, config=policy.env_config,
                   overrides=[f"scenario.plant_config.time_step={time_step}", *overrides])
    results = []
    try:
        for k in range(episodes):
            results.append(run_episode(env, policy, seed + k))
            if progress is not None:
                progress(k, results[-1])
    finally:
        env.close()
    return {"policy": policy.source, "env_id": policy.env_id, "physics_step_s": time_step,
            "trained_physics_step_s": trained_step, "seeds": [seed, seed + episodes - 1],
            "overrides": list(overrides), "summary": summarize(results), "episodes": results}


def write_json(path, data) -> None:
    with open(path, "w") as f:
        json.dump(data, f, indent=2, allow_nan=False, default=float)
