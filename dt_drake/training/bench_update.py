"""The PPO update's cost: `python -m dt_drake.training.bench_update [--threads 1,2] [--runs R]
[--busy N] [--json F]`.

Times SB3's `PPO.train()` with Table S.1's layout (`PpoConfig`'s defaults: a 4096-sample batch,
minibatches of 128, 10 epochs, [256, 256] tanh networks), 78 observations and 12 actions as
GapCrossing-v0 with observation case 1, on a rollout buffer filled with fixed pseudo-random
samples and the KL stop off, so every update runs all its epochs.  Each (torch threads, OpenMP
wait policy) case runs in a fresh process (the wait policy is read when torch loads), which times
two updates and reports the faster (the first pays torch's warm-up); the cases are interleaved R
times, and the medians over the R runs are printed, in seconds per update.  `--busy N` runs N
busy-looping processes beside it, as a second training or an evaluation would: what a setting
costs on a shared machine."""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import statistics
import subprocess
import sys

OBS, ACT = 78, 12


def time_updates(updates: int = 2) -> list[float]:
    """Seconds per `PPO.train()` call in this process (threads as torch was told)."""
    import time

    import gymnasium as gym
    import numpy as np
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv

    from dt_drake.training.config import PpoConfig
    from dt_drake.training.train import ACTIVATIONS

    threads = int(os.environ.get("DT_BENCH_THREADS", "1"))
    torch.set_num_threads(threads)
    p = PpoConfig()

    class Spaces(gym.Env):
        observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    n_envs = 4
    model = PPO("MlpPolicy", DummyVecEnv([Spaces] * n_envs), n_steps=p.batch_size // n_envs,
                batch_size=p.minibatch_size, n_epochs=p.n_epochs, learning_rate=p.learning_rate,
                target_kl=None, seed=0, device="cpu",
                policy_kwargs=dict(net_arch=dict(pi=p.hidden_layers, vf=p.hidden_layers),
                                   activation_fn=getattr(torch.nn, ACTIVATIONS[p.activation])))
    model.set_logger(configure(None, []))
    buffer = model.rollout_buffer
    rng = np.random.default_rng(0)
    times = []
    for _ in range(updates):
        buffer.reset()
        buffer.observations[:] = rng.standard_normal(buffer.observations.shape)
        buffer.actions[:] = rng.uniform(-1, 1, buffer.actions.shape)
        buffer.log_probs[:] = rng.normal(-10.0, 1.0, buffer.log_probs.shape)
        buffer.values[:] = rng.standard_normal(buffer.values.shape)
        buffer.returns[:] = buffer.values + rng.standard_normal(buffer.values.shape)
        buffer.advantages[:] = buffer.returns - buffer.values
        buffer.full, buffer.pos = True, buffer.buffer_size
        start = time.perf_counter()
        model.train()
        times.append(time.perf_counter() - start)
    return times


def _busy() -> None:
    while True:
        pass


def _case(threads: int, policy: str) -> float:
    env = dict(os.environ, DT_BENCH_THREADS=str(threads))
    env.pop("OMP_WAIT_POLICY", None)
    if policy != "default":
        env["OMP_WAIT_POLICY"] = policy
    code = "from dt_drake.training.bench_update import time_updates; print(min(time_updates()))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", default="1,2", help="torch thread counts, e.g. 1,2")
    parser.add_argument("--policies", default="default,passive",
                        help="OpenMP wait policies: default (unset), passive, active")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--busy", type=int, default=0, help="busy processes run beside it")
    parser.add_argument("--json")
    args = parser.parse_args(argv)
    try:
        threads = [int(t) for t in args.threads.split(",")]
    except ValueError:
        parser.error(f"--threads: expected comma-separated integers, got {args.threads!r}")
    policies = args.policies.split(",")
    for p in policies:
        if p not in ("default", "passive", "active"):
            parser.error(f"--policies: unknown wait policy {p!r} (default, passive, active)")
    if args.runs < 1 or args.busy < 0 or min(threads) < 1:
        parser.error("--runs and --threads must be >= 1, --busy >= 0")
    cases = [(t, p) for t in threads for p in policies]
    busy = [mp.Process(target=_busy, daemon=True) for _ in range(args.busy)]
    for b in busy:
        b.start()
    try:
        seconds = {c: [] for c in cases}
        for _ in range(args.runs):
            for c in cases:
                seconds[c].append(_case(*c))
    finally:
        for b in busy:
            b.terminate()
    base = statistics.median(seconds[cases[0]])
    print(f"PPO update (Table S.1's batch, minibatch and epochs), {args.busy} busy process(es) "
          f"beside, medians of {args.runs}:")
    result = []
    for (t, p), values in seconds.items():
        m = statistics.median(values)
        print(f"  threads {t}  OMP_WAIT_POLICY {p:8s} {m:6.2f} s  "
              f"({base / m:4.2f} x the first case)")
        result.append(dict(threads=t, wait_policy=p, seconds=values, median_s=m))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(busy=args.busy, cases=result), f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
