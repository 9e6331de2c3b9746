"""`dt-drake train | evaluate | play`."""

import argparse
import sys
from pathlib import Path



def cmd_train(args) -> int:
    from dt_drake.training.config import load_train_config
    from dt_drake.training.train import train

    overrides = list(args.set or [])
    for key in ("total_timesteps", "n_envs", "seed", "run_name", "run_root"):
        value = getattr(args, key)
        if value is not None:
            overrides.append(f"{key}={value}")
    config = load_train_config(args.config, overrides)
    run_dir = train(config, resume=args.resume, progress_bar=not args.no_progress)
    print(f"trained {config.total_timesteps} steps: {run_dir}")
    return 0


def cmd_evaluate(args) -> int:
    from dt_drake.training.evaluate import evaluate, write_json

    result = evaluate(args.policy, episodes=args.episodes, seed=args.seed)
    s = result["summary"]
    speed = s["mean_forward_speed_mps"]
    print(f"{result['policy']}: {s['episodes']} episodes, falls {s['falls']}, "
          f"return {s['episode_return']['mean']:.2f} +- {s['episode_return']['std']:.2f}, "
          f"forward speed {speed['mean']:.2f} m/s" if speed else "")
    if s["gaps_total"]:
        print(f"gaps crossed {s['gaps_crossed']} / {s['gaps_total']} "
              f"(success rate {s['success_rate']:.2f})")
    if args.json:
        write_json(args.json, result)
    return 0


def cmd_play(args) -> int:
    import dataclasses as dc

    from dt_drake.policy import load_policy
    from dt_drake.simulate import run_simulation

    policy = load_policy(args.policy)
    scenario = dc.replace(policy.env_config.scenario, policy=str(args.policy),
                          duration=args.duration or policy.env_config.episode.duration)
    if args.terrain_seed is not None:
        scenario.terrain = dc.replace(scenario.terrain, seed=args.terrain_seed)
    result = run_simulation(scenario, html=True)
    Path(args.html).write_text(result.html)
    r = result.report
    print(f"{args.policy}: {r['duration_s']:.2f} s, {r['distance_m']:.2f} m, "
          f"{'FELL' if r['fell'] else 'no fall'}, gaps {r.get('gaps_crossed')}/{r.get('gaps_total')}"
          f" -> {args.html}")
    return 0


def _policy_path(text: str) -> Path:
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"policy not found: {path}")
    return path


def register(sub) -> None:
    train = sub.add_parser("train", help="train a supraspinal-drive policy with SB3 PPO")
    train.add_argument("config", help="training config YAML (training/configs/*.yaml)")
    train.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                       help="override a training config value (env config: env_overrides)")
    train.add_argument("--total-timesteps", dest="total_timesteps", type=int)
    train.add_argument("--n-envs", dest="n_envs", type=int)
    train.add_argument("--seed", type=int)
    train.add_argument("--run-name", dest="run_name")
    train.add_argument("--run-root", dest="run_root")
    train.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.set_defaults(func=cmd_train)

    ev = sub.add_parser("evaluate", help="the paper's metrics over seeded episodes of a policy")
    ev.add_argument("policy", type=_policy_path, help="run folder or policy .zip")
    ev.add_argument("--episodes", type=int, default=5)
    ev.add_argument("--seed", type=int, default=1000, help="seed of the first episode")
    ev.add_argument("--json", help="write per-episode metrics and the summary")
    ev.set_defaults(func=cmd_evaluate)

    play = sub.add_parser("play", help="a Meshcat replay of one rollout of a policy")
    play.add_argument("policy", type=_policy_path, help="run folder or policy .zip")
    play.add_argument("--html", required=True, help="standalone replay file to write")
    play.add_argument("--duration", type=float, help="seconds (default: the env's episode)")
    play.add_argument("--terrain-seed", dest="terrain_seed", type=int)
    play.set_defaults(func=cmd_play)


if __name__ == "__main__":
    sys.exit("use: dt-drake train | evaluate | play")
