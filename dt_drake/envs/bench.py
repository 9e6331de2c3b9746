"""Env throughput: `python -m dt_drake.envs.bench [--id ID] [--time-step H ...] [--steps N]
[--resets K] [--runs R] [--json F]`.

Prints, for each env id and physics step H (default 0.001 and the training steps 0.0025, 0.005):
  overhead    us per 10 ms control step, medians of R interleaved runs of N steps on the same
              drive sequence: the env (step: drive in, observation, reward, info out), the Diagram
              alone (FixValue + AdvanceTo, no reads) and the plant alone replaying the Diagram's
              joint targets at the same physics step (a C++ trajectory source): env / plant and
              Diagram / plant are what our Python adds to the physics
and, at the first physics step,
  single      env steps/s of one env (random actions, auto-reset), and of the Diagram alone
              (Simulator.AdvanceTo per 10 ms, no port reads: the floor the env sits on)
  subproc x2  total env steps/s of 2 SubprocVecEnv workers (each builds its env from the
              registered id -- Simulators do not pickle) and the scaling ratio to `single`
  shm x2      the same 2 envs in a SharedMemoryVecEnv (one here, one in a worker process: the
              training default) and its scaling ratio
  reset       median reset cost, ms: with the Diagram cached, and (gap terrains) with a fresh
              terrain seed, i.e. a Diagram rebuild
and, with --ipc only,
  ipc         the round trip to a second process that is busy 0, 0.5 or 2.7 ms before it
              answers, over a blocking pipe (SubprocVecEnv's way) and over a shared-memory flag
              both sides spin on, yielding as SharedMemoryVecEnv does,
              medians of 3 x 300 round trips
Run on an otherwise idle machine; the numbers vary with load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import gymnasium as gym
import numpy as np

import dt_drake.envs  # noqa: F401  (registers the ids)
from dt_drake.core.rates import check_physics_step
from dt_drake.envs import ENV_IDS
from dt_drake.envs.shm_vec_env import SPINS_PER_YIELD


def _make(env_id: str, time_step: float = 0.001):
    def thunk():
        import dt_drake.envs  # noqa: F401  (a fresh worker process needs the registration)

        return gym.make(env_id, scenario__plant_config__time_step=time_step)

    return thunk


# No termination, so one episode covers every measured step (falls are physics all the same).
_ENDLESS = {"episode__fall_height": -10.0, "episode__trunk_contact_threshold": -1.0,
            "episode__duration": 1000.0}


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def overhead(env_id: str, time_step: float, steps: int, runs: int) -> dict:
    """us per control step of the env, its Diagram alone and the plant replaying the Diagram's
    joint targets, all at `time_step`, on one seeded random-action episode (interleaved runs)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.trajectories import PiecewisePolynomial

    from dt_drake.apps.bench import plant_alone
    from dt_drake.diagrams.locomotion import build_locomotion_diagram

    env = gym.make(env_id, scenario__plant_config__time_step=time_step, **_ENDLESS)
    inner = env.unwrapped
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    env.reset(seed=0)
    drives = [inner.actions.drive(a) for a in actions]
    scenario = inner.locomotion.scenario
    x0 = inner.locomotion.diagram.GetOutputPort("robot_state").Eval(inner.context).copy()
    cpg0 = inner.locomotion.diagram.GetOutputPort("cpg_state").Eval(inner.context).copy()

    logged = build_locomotion_diagram(scenario, drive="external", sensors=False,
                                      log_period=time_step, log_ports=["joint_targets"])

    def diagram_run(d, at_ticks=None):
        simulator = Simulator(d.diagram)
        context = simulator.get_mutable_context()
        d.set_robot_state(context, x0)
        d.set_cpg_state(context, cpg0)
        ports = [d.diagram.GetInputPort(n).FixValue(context, np.zeros(4))
                 for n in ("mu", "omega", "x_offset")]
        simulator.Initialize()

        def run():
            for k, drive in enumerate(drives):
                for port, value in zip(ports, drive):
                    port.GetMutableData().get_mutable_value().SetFromVector(value)
                if at_ticks is not None:
                    at_ticks.append(d.port("joint_targets").Eval(context).copy())
                simulator.AdvanceTo((k + 1) * 0.01)
        return simulator, run

    # The targets the plant stepped with: the log's samples, except at each drive tick, where
    # the log holds the value before the new drive was written (x_offset acts at once).
    ticks = []
    simulator, run = diagram_run(logged, ticks)
    run()
    final = logged.port("robot_state").Eval(simulator.get_context())
    log = logged.extra["loggers"]["joint_targets"].FindLog(simulator.get_context())
    data = log.data().copy()
    per_tick = check_physics_step(time_step)
    data[:, 0:per_tick * steps:per_tick] = np.array(ticks).T
    targets = PiecewisePolynomial.ZeroOrderHold(log.sample_times(), data)
    bare = build_locomotion_diagram(scenario, drive="external", sensors=False)

    def env_case():
        env.reset(seed=0)
        for a in actions:
            env.step(a)

    def diagram_case():
        diagram_run(bare)[1]()

    replayed = []

    def plant_case():
        diagram, context = plant_alone(scenario, targets)
        plant = [s for s in diagram.GetSystems() if s.get_name() == "plant"][0]
        plant_context = plant.GetMyMutableContextFromRoot(context)
        x = np.empty(len(x0))
        x[bare.state_permutation] = x0
        plant.SetPositionsAndVelocities(plant_context, x)
        sim = Simulator(diagram, context)
        sim.Initialize()
        spent = _timed(lambda: sim.AdvanceTo(steps * 0.01))
        replayed.append(plant.GetPositionsAndVelocities(plant_context)[bare.state_permutation])
        return spent

    samples = {"env": [], "diagram": [], "plant_replay": []}
    for _ in range(runs):
        samples["env"].append(_timed(env_case))
        samples["diagram"].append(_timed(diagram_case))
        samples["plant_replay"].append(plant_case())
    env.close()
    us = {k: statistics.median(v) / steps * 1e6 for k, v in samples.items()}
    plant = us["plant_replay"]
    return {"time_step": time_step, "physics_steps_per_control_step": check_physics_step(time_step),
            "us_per_control_step": us, "env_over_plant": us["env"] / plant,
            "diagram_over_plant": us["diagram"] / plant, "runs": runs, "steps": steps,
            # The replay is the same physics: its final state is the Diagram's (to rounding).
            "replay_state_error": float(np.abs(replayed[0] - final).max())}


def single_env(env_id: str, steps: int, time_step: float = 0.001) -> dict:
    env = gym.make(env_id, scenario__plant_config__time_step=time_step)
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


def subproc_envs(env_id: str, steps: int, workers: int = 2, time_step: float = 0.001,
                 shared_memory: bool = False) -> dict:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from dt_drake.envs.shm_vec_env import SharedMemoryVecEnv

    fns = [_make(env_id, time_step) for _ in range(workers)]
    vec = SharedMemoryVecEnv(fns) if shared_memory else SubprocVecEnv(fns)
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


def _spin_while(flag, value: int) -> None:
    """Spin until `flag` leaves `value`, yielding the core as SharedMemoryVecEnv does."""
    spins = 0
    while flag.value == value:
        spins += 1
        if spins % SPINS_PER_YIELD == 0:
            os.sched_yield()


def _echo(conn, flag, busy_s: float) -> None:
    """The ipc case's second process: answer each request after `busy_s` of work."""
    def busy():
        start = time.perf_counter()
        while time.perf_counter() - start < busy_s:
            pass

    while True:
        if conn is not None:
            if conn.recv() is None:
                return
            busy()
            conn.send(np.zeros(78))
        else:
            _spin_while(flag, 0)
            if flag.value < 0:
                return
            busy()
            flag.value = 0


def ipc_round_trips(round_trips: int = 300, runs: int = 3) -> dict:
    import multiprocessing as mp

    ctx = mp.get_context("forkserver")
    out = {}
    for busy_s in (0.0, 0.0005, 0.0027):
        for kind in ("pipe", "shared_memory"):
            here, there = ctx.Pipe() if kind == "pipe" else (None, None)
            flag = ctx.RawValue("i", 0)
            child = ctx.Process(target=_echo, args=(there, flag, busy_s), daemon=True)
            child.start()
            times = []
            for run in range(runs + 1):  # the first run warms up
                start = time.perf_counter()
                for _ in range(round_trips):
                    if here is not None:
                        here.send(np.zeros(12))
                        here.recv()
                    else:
                        flag.value = 1
                        _spin_while(flag, 1)
                if run:
                    times.append((time.perf_counter() - start) / round_trips * 1e6)
            if here is not None:
                here.send(None)
            else:
                flag.value = -1
            child.join()
            us = statistics.median(times)
            out[f"{kind}_{busy_s * 1e3:g}ms"] = {"round_trip_us": us,
                                                  "overhead_us": us - busy_s * 1e6}
    return out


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
    parser.add_argument("--time-step", dest="time_steps", action="append", type=float,
                        help="physics step, s (repeatable; default: 0.001, 0.0025 and 0.005)")
    parser.add_argument("--steps", type=int, default=500, help="env steps per measurement")
    parser.add_argument("--runs", type=int, default=3,
                        help="interleaved runs of the overhead measurement (median)")
    parser.add_argument("--resets", type=int, default=10, help="resets per reset measurement")
    parser.add_argument("--workers", type=int, default=2,
                        help="envs of the SubprocVecEnv and SharedMemoryVecEnv cases")
    parser.add_argument("--ipc", action="store_true",
                        help="only the inter-process round trips (no envs)")
    parser.add_argument("--json", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    for name in ("steps", "runs", "resets", "workers"):
        if getattr(args, name) < 1:
            parser.error(f"--{name}: must be >= 1, got {getattr(args, name)}")
    time_steps = args.time_steps or [0.001, 0.0025, 0.005]
    results = {}
    if args.ipc:
        results["ipc"] = ipc_round_trips()
        for name, r in results["ipc"].items():
            print(f"  ipc  {name:20s} round trip {r['round_trip_us']:7.0f} us, over the work "
                  f"{r['overhead_us']:6.0f} us")
        args.id = []
    for env_id in ENV_IDS if args.id is None else args.id:
        print(f"{env_id}")
        results[env_id] = {"overhead": []}
        for h in time_steps:
            o = overhead(env_id, h, args.steps, args.runs)
            results[env_id]["overhead"].append(o)
            us = o["us_per_control_step"]
            print(f"  overhead    {h * 1e3:g} ms physics ({o['physics_steps_per_control_step']} "
                  f"steps): env {us['env']:.0f}, Diagram {us['diagram']:.0f}, plant replay "
                  f"{us['plant_replay']:.0f} us per control step; env / plant "
                  f"{o['env_over_plant']:.2f}, Diagram / plant {o['diagram_over_plant']:.2f}")
        h = time_steps[0]
        one = single_env(env_id, args.steps, h)
        vec = subproc_envs(env_id, args.steps, args.workers, h)
        shm = subproc_envs(env_id, args.steps, args.workers, h, shared_memory=True)
        reset = reset_cost(env_id, args.resets)
        for v in (vec, shm):
            v["scaling_ratio"] = v["env_steps_per_s"] / one["env_steps_per_s"]
        results[env_id].update(single=one, subproc=vec, shared_memory=shm, reset=reset)
        print(f"  single      {one['env_steps_per_s']:8.1f} env steps/s "
              f"({one['env_steps_per_s'] / 100:.2f}x real time); Diagram alone "
              f"{one['diagram_only_steps_per_s']:.1f} steps/s")
        print(f"  subproc x{vec['workers']}  {vec['env_steps_per_s']:8.1f} env steps/s total, "
              f"scaling ratio {vec['scaling_ratio']:.2f}")
        print(f"  shm x{shm['workers']}      {shm['env_steps_per_s']:8.1f} env steps/s total, "
              f"scaling ratio {shm['scaling_ratio']:.2f}")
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
