"""Evaluate a trained policy over seeded episodes of its own env, and replay one rollout."""

import json
import math

import gymnasium as gym
import numpy as np

from dt_drake.policy import LoadedPolicy, load_policy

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
                   truncated_reason=info.get("truncated_reason"), seed=seed)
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


def evaluate(path, episodes: int = 5, seed: int = 1000) -> dict:
    """Metrics of `episodes` seeded rollouts (seeds seed, seed + 1, ...) of the deterministic policy."""
    import dt_drake.envs  # noqa: F401

    policy = load_policy(path)
    env = gym.make(policy.env_id, config=policy.env_config)
    try:
        results = [run_episode(env, policy, seed + k) for k in range(episodes)]
    finally:
        env.close()
    return {"policy": policy.source, "env_id": policy.env_id, "summary": summarize(results),
            "episodes": results}


def write_json(path, data) -> None:
    with open(path, "w") as f:
        json.dump(data, f, indent=2, allow_nan=False, default=float)
