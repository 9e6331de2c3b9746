"""What a gap policy does with a coupling assist on part of the course: a few episodes of the
deterministic policy with a library gait's coupling engaged near the first gap (or released
there), one row per strength and episode: gaps crossed, how it ended, the stride labels per
segment of the course, and the share of control steps past the line in which the drive holds
all four oscillators still (every omega below FROZEN_OMEGA rad/s).  A bang-bang drive places its
phases by holding legs at omega = 0; if it holds all four while coupled, only the coupling moves
the phases, and a coupling whose pattern the phases already fit (or can settle into at rest)
locks them: the base stalls (docs/journal/training-sessions.md, session 22).

    python training/assist_probe.py POLICY --strengths 0,1.5,3 [--gait pronk] [--engage 0.6 |
        --release 0.5] [--seeds 1000,1001] [--time-step 0.0025] [--set key=value ...]

Quick checks at the training step, not a judgement: a result is `dt-drake evaluate` at 1 ms.
"""

from __future__ import annotations

import argparse
import collections
import sys

import gymnasium as gym
import numpy as np

from dt_drake.core import robot_state
from dt_drake.core.config import ConfigError

FROZEN_OMEGA = 1.0  # rad/s; the drive's omega range is [0, 40] (paper Methods, gap crossing)


def frozen_share(base_x, omega, line: float) -> tuple[int, float]:
    """(control steps with the base at or past `line`, the share of them with all four omegas
    below FROZEN_OMEGA); rows of `base_x` (n,) and `omega` (n, 4) are the same steps."""
    past = np.asarray(base_x, float) >= line
    n = int(past.sum())
    if not n:
        return 0, 0.0
    held = np.all(np.asarray(omega, float)[past] < FROZEN_OMEGA, axis=1)
    return n, float(held.mean())


def probe_episode(env, policy, seed: int, line_before_gap: float) -> dict:
    """One episode of `policy` in `env` (its assist already set): the row described above."""
    from dt_drake.training.evaluate import run_episode

    result, logs = run_episode(env, policy, seed, keep_logs=True)
    gaps = logs["gaps"]
    line = float(gaps[0][0] - line_before_gap) if len(gaps) else np.inf
    # logs[k] is the drive chosen at t[k] with the base where the step started.
    base_x = logs["robot_state"][:, robot_state.POS.start]
    steps, share = frozen_share(base_x[:-1], logs["omega"][:-1], line)
    labels = collections.defaultdict(collections.Counter)
    for s in result.get("strides", []):
        labels[s["segment"]][s["gait"]] += 1
    return {"seed": seed, "gaps_crossed": result.get("gaps_crossed"),
            "gaps_total": result.get("gaps_total"), "end": result["termination_reason"],
            "base_x_end": float(base_x[-1]), "line_x": line,
            "steps_past_line": steps, "frozen_share": share,
            "strides": {seg: dict(c) for seg, c in labels.items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", help="a run folder or checkpoint .zip")
    parser.add_argument("--strengths", default="0", help="comma-separated w_ij (0: no assist)")
    parser.add_argument("--gait", default="pronk")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--engage", type=float, default=None,
                       help="m before the first gap where the coupling comes on (default 0.6)")
    where.add_argument("--release", type=float, default=None,
                       help="m before the first gap where the coupling comes off")
    parser.add_argument("--seeds", default="1000,1001")
    parser.add_argument("--time-step", type=float, default=0.0025)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="env config override, e.g. scenario.terrain.num_gaps=4")
    args = parser.parse_args(argv)
    try:
        strengths = [float(w) for w in args.strengths.split(",")]
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError as e:
        parser.error(f"--strengths and --seeds take comma-separated numbers: {e}")
    engage = 0.6 if args.engage is None and args.release is None else args.engage
    line = engage if engage is not None else args.release

    import dt_drake.envs  # noqa: F401
    from dt_drake.envs.aids import CouplingAssist
    from dt_drake.training.evaluate import load_policy

    try:
        policy = load_policy(args.policy)
        env = gym.make(policy.env_id, config=policy.env_config,
                       overrides=[f"scenario.plant_config.time_step={args.time_step}",
                                  "episode.metrics=true", "episode.terrain_pool=0", *args.set])
    except (ConfigError, FileNotFoundError) as e:
        print(f"assist_probe: {e}", file=sys.stderr)
        return 2
    try:
        for w in strengths:
            try:
                env.unwrapped.use_aids([CouplingAssist.fixed(
                    args.gait, w, release_before_gap=args.release, engage_before_gap=engage)])
            except ConfigError as e:
                print(f"assist_probe: {e}", file=sys.stderr)
                return 2
            for seed in seeds:
                r = probe_episode(env, policy, seed, line)
                print(f"w={w:g} seed={seed}: gaps {r['gaps_crossed']}/{r['gaps_total']}, "
                      f"{r['end']}, base x {r['base_x_end']:.2f} m (line {r['line_x']:.2f}); "
                      f"all four omega < {FROZEN_OMEGA:g} rad/s in {r['frozen_share']:.0%} of "
                      f"{r['steps_past_line']} steps past the line; strides {r['strides']}",
                      flush=True)
    finally:
        env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
