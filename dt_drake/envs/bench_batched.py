"""Batched engine throughput: `python -m dt_drake.envs.bench_batched [--robots 1,4,8,16,32]
[--time-step H] [--steps N] [--runs R] [--train] [--json F]`.

For each number of robots N, medians of R interleaved runs of N control steps:
  env     us per robot per 10 ms control step of the batched GapCrossing-v0 env (BatchedVecEnv:
          random actions, episodes that never end, so every step is a step)
  plant   us per robot per 10 ms of the bare batched plant: the same plant (N A1s, the same lane
          pool, the same physics step) alone, its in-plant PD replaying the joint targets the
          env's systems sent (logged by a copy of the env's Diagram fed the same drive), from the
          same start: the same motion and contacts, Simulator.AdvanceTo only
  ratio   env / plant: what the batched engine's Python adds per robot (issue 37 asks <= 1.25 at
          N = 16, 2.5 ms)
With --train, end to end: `dt-drake train training/configs/gap_crossing.yaml --total-timesteps
131072` in a temporary run root (start-up included, the config's engine), samples per second,
beside the ceiling that the bare plant and the PPO update allow on 2 cores, measured in the
same run: 4096 / (4096 x plant(robots_per_worker) / 2 + one Table S.1 update).
Run on an otherwise idle machine; the numbers vary with load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dt_drake.core.rates import check_physics_step
from dt_drake.task.config import CONTROL_DT

# No termination: one episode covers every measured step.
_ENDLESS = {"episode.fall_height": -10.0, "episode.trunk_contact_threshold": -1.0,
            "episode.duration": 1000.0}


def _env(robots: int, time_step: float):
    from dt_drake.core.config import replace_paths
    from dt_drake.envs.batched_vec_env import BatchedVecEnv
    from dt_drake.task.config import EnvConfig

    config = replace_paths(EnvConfig(), {"scenario.plant_config.time_step": time_step,
                                         **_ENDLESS})
    config.validate()
    venv = BatchedVecEnv(config, robots)
    venv.seed(0)
    venv.reset()
    return venv


def _drive(venv, actions: np.ndarray) -> np.ndarray:
    """(steps, 3, 4 N): the mu, omega and x_offset inputs the env writes for `actions`."""
    u = venv._low + (np.clip(actions, -1.0, 1.0) + 1.0) * venv._half  # (steps, N, n_act)
    x_off = u[..., 8:12] if u.shape[-1] == 12 else np.zeros(u.shape[:-1] + (4,))
    return np.stack([u[..., 0:4].reshape(len(u), -1), u[..., 4:8].reshape(len(u), -1),
                     x_off.reshape(len(u), -1)], axis=1)


def _logged_targets(venv, start, drive: np.ndarray):
    """The joint targets the env's systems send at every physics step for `drive`, from the
    env's start state: a copy of its Diagram with a logger, fed the same inputs."""
    from pydrake.systems.analysis import Simulator

    from dt_drake.builders.fleet import build_fleet

    f = venv.fleet
    h = f.scenario.plant_config.time_step
    logged = build_fleet(f.scenario, f.num_robots, None if venv._flat else f.lanes,
                         log_period=h)
    sim = Simulator(logged.diagram)
    ctx = sim.get_mutable_context()
    plant_x = f.plant.GetPositionsAndVelocities(f.plant.GetMyContextFromRoot(start))
    logged.plant.SetPositionsAndVelocities(logged.plant.GetMyMutableContextFromRoot(ctx), plant_x)
    osc_state = f.oscillators.GetMyContextFromRoot(start).get_discrete_state_vector().value()
    logged.oscillators.GetMyMutableContextFromRoot(ctx).SetDiscreteState(osc_state)
    inputs = [logged.diagram.GetInputPort(p).FixValue(ctx, np.zeros(4 * f.num_robots))
              for p in ("mu", "omega", "x_offset")]
    at_ticks = []
    for i, step in enumerate(drive):
        for port, value in zip(inputs, step):
            port.GetMutableData().get_mutable_value().SetFromVector(value)
        # A tick's targets with this period's drive (the plant steps on them at the tick; the
        # logger published the tick at the end of the last AdvanceTo, with the old drive).
        at_ticks.append(logged.port("joint_targets").Eval(ctx).copy())
        sim.AdvanceTo((i + 1) * CONTROL_DT)
    log = logged.loggers["joint_targets"].FindLog(ctx)
    times, targets = log.sample_times(), log.data().copy()
    per_period = check_physics_step(h)
    for i, value in enumerate(at_ticks):
        targets[:, i * per_period] = value
    states = logged.loggers["robot_state"].FindLog(ctx)
    return plant_x, times, targets, states.data()[:, -1]


def _replay_plant(venv, plant_x, times, targets):
    """The env's plant (N A1s, its lanes, its physics step) alone, its in-plant PD replaying the
    logged joint targets from a C++ source: the physics of the env's own motion."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import Demultiplexer, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from dt_drake.builders.fleet import add_fleet_plant

    f = venv.fleet
    builder = DiagramBuilder()
    plant, _, models, _ = add_fleet_plant(builder, f.scenario, f.num_robots, f.lanes)
    # Breaks half a step early: the plant samples at k h give or take rounding, and a break a
    # rounding after it would hand that step the previous target.
    h = f.scenario.plant_config.time_step
    breaks = np.append(times - h / 2, times[-1] + 1.0)
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        breaks, np.hstack([targets, targets[:, -1:]]))))
    split = builder.AddSystem(Demultiplexer(targets.shape[0], 24))
    builder.Connect(source.get_output_port(), split.get_input_port(0))
    for k, model in enumerate(models):
        builder.Connect(split.get_output_port(k), plant.get_desired_state_input_port(model))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(context), plant_x)
    return simulator, plant, context.Clone()


def _time_plant(simulator, steps: int) -> float:
    t0 = simulator.get_context().get_time()
    start = time.perf_counter()
    for i in range(steps):
        simulator.AdvanceTo(t0 + (i + 1) * CONTROL_DT)
    return time.perf_counter() - start


def per_robot(robots: int, time_step: float, steps: int, runs: int) -> dict:
    """Medians (us per robot per control step) of the env and of its plant replaying the env's
    own joint targets (the same motion, the same contacts), interleaved; `replay_error_m` is the
    largest base-position difference between the two at the end (the replay is that motion)."""
    venv = _env(robots, time_step)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, robots, venv.action_space.shape[0])).astype(np.float32)
    start = venv.context.Clone()
    plant_x, times, targets, end_states = _logged_targets(venv, start, _drive(venv, actions))
    replay, plant, replay_start = _replay_plant(venv, plant_x, times, targets)
    env_t, plant_t = [], []
    for _ in range(runs):
        venv.context.SetTimeStateAndParametersFrom(start)
        venv._tick = 0
        t0 = time.perf_counter()
        for a in actions:
            venv.step_async(a)
            venv.step_wait()
        env_t.append(time.perf_counter() - t0)
        replay.get_mutable_context().SetTimeStateAndParametersFrom(replay_start)
        replay.Initialize()
        plant_t.append(_time_plant(replay, steps))
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(replay.get_context()))
    base = np.stack([x[venv.fleet.state_index[k]][4:7] for k in range(robots)])
    error = float(np.abs(base - end_states.reshape(robots, -1)[:, 4:7]).max())
    scale = 1e6 / (steps * robots)
    env_us, plant_us = statistics.median(env_t) * scale, statistics.median(plant_t) * scale
    return {"robots": robots, "time_step": time_step, "env_us": round(env_us, 1),
            "plant_us": round(plant_us, 1), "ratio": round(env_us / plant_us, 3),
            "replay_error_m": error}


def train_end_to_end(config: str, samples: int, time_step: float, sets=()) -> dict:
    """`dt-drake train config --total-timesteps samples` wall clock (start-up included) and the
    ceiling of the same machine: the bare batched plant at the config's robots per worker and
    one PPO update of Table S.1's layout."""
    from dt_drake.training.bench_update import time_updates
    from dt_drake.training.config import load_train_config
    from dt_drake.training.train import batched_block_sizes

    train = load_train_config(config, list(sets))
    with tempfile.TemporaryDirectory() as root:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "dt_drake.cli", "train", config,
                        "--total-timesteps", str(samples), "--run-root", root, "--no-progress",
                        *[a for s in sets for a in ("--set", s)]],
                       check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
    robots = max(batched_block_sizes(train)) if train.engine == "batched" else 1
    plant_us = per_robot(robots, time_step, 100, 3)["plant_us"]
    update_s = statistics.median(time_updates(3))
    batch = train.ppo.batch_size
    ceiling = batch / (batch * plant_us * 1e-6 / (os.cpu_count() or 1) + update_s)
    rate = samples / wall
    return {"config": config, "sets": list(sets), "engine": train.engine, "samples": samples, "wall_s": round(wall, 1),
            "samples_per_s": round(rate, 1), "plant_us_per_robot_step": plant_us,
            "update_s": round(update_s, 3), "ceiling_samples_per_s": round(ceiling, 1),
            "fraction_of_ceiling": round(rate / ceiling, 3)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m dt_drake.envs.bench_batched",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--robots", default="1,4,8,16,32", help="numbers of robots, comma-separated")
    p.add_argument("--time-step", type=float, default=0.0025, help="physics step, s")
    p.add_argument("--steps", type=int, default=200, help="control steps per run")
    p.add_argument("--runs", type=int, default=3, help="interleaved runs (medians)")
    p.add_argument("--train", action="store_true", help="also the end-to-end training rate")
    p.add_argument("--config", default=str(Path("training/configs/gap_crossing.yaml")),
                   help="the training config of --train")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="a training config override for --train (repeatable), e.g. engine=batched")
    p.add_argument("--json", help="write the results here")
    args = p.parse_args(argv)
    try:
        counts = [int(v) for v in args.robots.split(",")]
    except ValueError:
        p.error(f"--robots: expected integers separated by commas, got {args.robots!r}")
    if min(counts) < 1 or args.steps < 1 or args.runs < 1:
        p.error("--robots, --steps and --runs must be >= 1")
    results = {"per_robot": []}
    print(f"{'robots':>6} {'env us':>9} {'plant us':>9} {'ratio':>6}   per robot per 10 ms, "
          f"{args.time_step * 1e3:g} ms physics")
    for n in counts:
        row = per_robot(n, args.time_step, args.steps, args.runs)
        results["per_robot"].append(row)
        print(f"{n:>6} {row['env_us']:>9.1f} {row['plant_us']:>9.1f} {row['ratio']:>6.3f}",
              flush=True)
    if args.train:
        t = results["train"] = train_end_to_end(args.config, 131072, args.time_step, args.sets)
        print(f"train ({t['engine']}): {t['samples_per_s']:.0f} samples/s end to end, ceiling "
              f"{t['ceiling_samples_per_s']:.0f} (plant {t['plant_us_per_robot_step']:.0f} us per "
              f"robot-step, update {t['update_s']:.2f} s): {t['fraction_of_ceiling']:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
