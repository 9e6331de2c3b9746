"""Env throughput: `python -m dt_drake.envs.bench [--id ID] [--steps N] [--resets K] [--json F]`.

Prints, for each env id:
  single      env steps/s of one env (random actions, auto-reset), and of the Diagram alone
              (Simulator.AdvanceTo per 10 ms, no port reads: the floor the env sits on)
  subproc x2  total env steps/s of 2 SubprocVecEnv workers (each builds its env from the
              registered id -- Simulators do not pickle) and the scaling ratio to `single`
  reset       median reset cost, ms: with the Diagram cached, and (gap terrains) with a fresh
              terrain seed, i.e. a Diagram rebuild
Run on an otherwise idle machine; the numbers vary with load.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import numpy as np

import dt_drake.envs  # noqa: F401  (registers the ids)
from dt_drake.envs import ENV_IDS


def _make(env_id: str):
    def thunk():
        import dt_drake.envs  # noqa: F401  (a fresh worker process needs the registration)

        return gym.make(env_id)

    return thunk


def single_env(env_id: str, steps: int) -> dict:
    env = gym.make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(20):  # warm up
        env.step(rng.uniform(-1, 1, env.action_space.shape))
    start = time.perf_counter()
    episodes = 0
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        if terminated or truncated:
            env.reset()
            episodes += 1
    env_rate = steps / (time.perf_counter() - start)
    # The Diagram alone, from a fresh episode, same number of 10 ms advances.
    inner = env.unwrapped
    inner.reset(seed=1)
    sim, t0 = inner.simulator, inner.context.get_time()
    n = min(steps, 300)
    start = time.perf_counter()
    try:
        for k in range(n):
            sim.AdvanceTo(t0 + (k + 1) * 0.01)
        diagram_rate = n / (time.perf_counter() - start)
    except RuntimeError:
        diagram_rate = float("nan")
    env.close()
    return {"env_steps_per_s": env_rate, "diagram_only_steps_per_s": diagram_rate,
            "resets_during_run": episodes}


def subproc_envs(env_id: str, steps: int, workers: int = 2) -> dict:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([_make(env_id) for _ in range(workers)])
    vec.seed(0)
    vec.reset()
    rng = np.random.default_rng(0)
    shape = (workers,) + vec.action_space.shape
    for _ in range(20):
        vec.step(rng.uniform(-1, 1, shape))
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(rng.uniform(-1, 1, shape))  # auto-resets finished workers
    rate = workers * steps / (time.perf_counter() - start)
    vec.close()
    return {"workers": workers, "env_steps_per_s": rate}


def reset_cost(env_id: str, resets: int) -> dict:
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    cached = []
    for _ in range(resets):
        start = time.perf_counter()
        env.reset(options={"terrain_seed": 0} if not env._flat else None)
        cached.append((time.perf_counter() - start) * 1e3)
    out = {"cached_median_ms": statistics.median(cached)}
    if not env._flat:
        fresh = []
        for k in range(resets):
            start = time.perf_counter()
            env.reset(options={"terrain_seed": 10_000 + k})
            fresh.append((time.perf_counter() - start) * 1e3)
        out["new_terrain_median_ms"] = statistics.median(fresh)
    env.close()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--id", action="append", choices=ENV_IDS,
                        help="env id (repeatable; default: both)")
    parser.add_argument("--steps", type=int, default=500, help="env steps per measurement")
    parser.add_argument("--resets", type=int, default=10, help="resets per reset measurement")
    parser.add_argument("--workers", type=int, default=2, help="SubprocVecEnv workers")
    parser.add_argument("--json", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    results = {}
    for env_id in args.id or ENV_IDS:
        one = single_env(env_id, args.steps)
        vec = subproc_envs(env_id, args.steps, args.workers)
        reset = reset_cost(env_id, args.resets)
        vec["scaling_ratio"] = vec["env_steps_per_s"] / one["env_steps_per_s"]
        results[env_id] = {"single": one, "subproc": vec, "reset": reset}
        print(f"{env_id}")
        print(f"  single      {one['env_steps_per_s']:8.1f} env steps/s "
              f"({one['env_steps_per_s'] / 100:.2f}x real time); Diagram alone "
              f"{one['diagram_only_steps_per_s']:.1f} steps/s")
        print(f"  subproc x{vec['workers']}  {vec['env_steps_per_s']:8.1f} env steps/s total, "
              f"scaling ratio {vec['scaling_ratio']:.2f}")
        line = f"  reset       {reset['cached_median_ms']:8.2f} ms median (cached Diagram)"
        if "new_terrain_median_ms" in reset:
            line += f", {reset['new_terrain_median_ms']:.1f} ms with a new terrain (rebuild)"
        print(line)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
