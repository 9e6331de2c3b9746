"""`dt-drake train | evaluate | play`."""

import argparse
import contextlib
import dataclasses as dc
import sys
import tempfile
from pathlib import Path

from dt_drake.apps.cli_args import positive, positive_int, positive_list
from dt_drake.core.config import ConfigError
from dt_drake.core.rates import PHYSICS_DT


def _milliseconds(seconds) -> str:
    """"2.5" for 0.0025 s; "1, 2.5" for a mixed-step run's [0.001, 0.0025]."""
    steps = seconds if isinstance(seconds, list) else [seconds]
    return ", ".join(f"{h * 1e3:g}" for h in steps)


# `dt-drake train`'s flags that set a TrainConfig field of the same name.
TRAIN_FLAGS = ("total_timesteps", "n_envs", "seed", "run_name", "run_root")


def train_config_of(args):
    """The TrainConfig of `dt-drake train ARGS`: the file, the user's --set strings, then the
    flags as typed values (a flag wins over a --set of its key), checked again."""
    from dt_drake.training.config import load_train_config

    config = load_train_config(args.config, args.set or [])
    flags = {key: getattr(args, key) for key in TRAIN_FLAGS if getattr(args, key) is not None}
    if flags:
        config = dc.replace(config, **flags)
        config.validate()
    return config


def cmd_train(args) -> int:
    from dt_drake.training.train import train

    train(train_config_of(args), resume=args.resume, progress_bar=not args.no_progress,
          action_std=args.action_std)
    return 0


def cmd_evaluate(args) -> int:
    from dt_drake.training.evaluate import evaluate, write_json

    def progress(k, episode):
        print(episode_line(k, args.episodes, episode), flush=True)

    if args.plot is not None:
        from dt_drake.apps.plot_cli import prepare_out_dir

        prepare_out_dir(args.plot)
    with _episode_log(args.log, args.plot) as log:
        result = evaluate(args.policy, episodes=args.episodes, seed=args.seed,
                          time_step=args.time_step, overrides=args.set or [], progress=progress,
                          log=log, stochastic=args.stochastic,
                          random_phases=args.random_phases, workers=args.workers)
        if args.plot is not None:
            from dt_drake.apps.plot_cli import load_log, write_plots

            logs = load_log(log)
            write_plots(logs, args.plot, gaps=logs.get("gaps"),
                        title=f"{Path(str(args.policy)).name}, seed {args.seed}")
    print("\n".join(summary_lines(result)))
    if args.json:
        write_json(args.json, result)
    if args.log:
        print(f"first episode's signals (100 Hz) -> {args.log}")
    return 0


def episode_line(k: int, episodes: int, episode: dict) -> str:
    """One evaluated episode in words: seed, commanded speed, end (and fall time), speed, gaps,
    gaits."""
    from dt_drake.training.evaluate import gait_text

    speed, v_des = episode.get("mean_forward_speed_mps"), episode.get("v_des")
    gaits = ""
    if episode.get("strides"):
        gaits = f", gaits: run-up {gait_text(episode.get('run_up_gait'))}" + (
            f", gaps {gait_text(episode.get('gaps_gait'))}" if episode.get("gaps") else "")
    fall = (f" at {episode['fall_time_s']:.2f} s" if episode.get("fall_time_s") is not None
            else "")
    return (f"  episode {k + 1}/{episodes} (seed {episode['seed']}"
            + (f", v_des {v_des:.2f} m/s" if v_des is not None else "") + "): "
            f"{episode['steps']} steps, {episode['termination_reason']}{fall}"
            + (f", {speed:.2f} m/s" if speed is not None else "")
            + (f", gaps {episode['gaps_crossed']}/{episode['gaps_total']}"
               if episode.get("gaps_total") else "") + gaits)


def summary_lines(result: dict) -> list[str]:
    """evaluate's summary in words: the course, the episodes' figures, the strides by segment,
    footholds, the drive, and Table 1 over the episodes with a transition (those without one,
    split where the gaps begin, apart)."""
    s = result["summary"]
    speed = s["mean_forward_speed_mps"]
    lines = [f"course: {course_text(result['course'])}",
             f"{result['policy']} ({result['actions']} actions) at "
             f"{result['physics_step_s'] * 1e3:g} ms physics (trained at "
             f"{_milliseconds(result['trained_physics_step_s'])} ms): {s['episodes']} episodes, "
             f"falls {s['falls']}, return {s['episode_return']['mean']:.2f} +- "
             f"{s['episode_return']['std']:.2f}"
             + (f", forward speed {speed['mean']:.2f} m/s" if speed else "")]
    if s["gaps_total"]:
        rate = s["success_rate"]
        lines.append(f"gaps crossed {s['gaps_crossed']} / {s['gaps_total']} (success rate "
                     f"{rate['mean']:.2f} +- {rate['std']:.2f} over episodes); trot on the "
                     f"run-up and pronk or bound over the gaps: "
                     f"{s['trot_then_pronk_or_bound']:.0%} of episodes")
    for segment, counts in s["stride_labels"].items():
        total = sum(counts.values())
        shares = ", ".join(f"{g} {n / total:.0%}" for g, n in
                           sorted(counts.items(), key=lambda kv: -kv[1]))
        phases = (s["touchdown_phases"].get(segment) or {}).get("phases")
        lines.append(f"strides ({segment}): {total}: {shares}" + (
            "; touchdown phase in FR's stride FR FL RR RL " + " ".join(
                "-" if p is None else f"{p:.2f}" for p in phases) if phases else ""))
    holds = s.get("footholds")
    if holds and holds["touchdowns"]:
        from dt_drake.analysis.footholds import REGISTER_WITHIN_M

        def share(key):
            return f"{holds[key]['mean']:.0%}" if holds[key] else "-"

        reg = holds["hind_registration_median_m"]
        lines.append(f"footholds on the gap series ({holds['touchdowns']} touchdowns): "
                     f"{share('over_gap')} with the foot's centre over a gap, "
                     f"{share('near_edge')} within a foot radius of an edge; hind feet within "
                     f"{REGISTER_WITHIN_M * 100:g} cm of the front foot's footprint "
                     f"{share('hind_registered')}"
                     + (f" (median {reg['mean'] * 100:.1f} cm)" if reg else ""))
    if s["drive"]:
        lines.append("drive at its bounds (share of control steps, legs FR FL RR RL; "
                     "mean change per step, share of the range): " + "; ".join(
                         f"{k} " + " ".join(f"{v:.0%}" for v in d["at_bounds"])
                         + f", {sum(d['mean_step_change']) / 4:.2f}"
                         for k, d in s["drive"].items()))
    for table, what in ((s["table1"], "with a transition"),
                        (s["table1_at_gaps"], "without a transition, split where the gaps begin")):
        if not table["episodes"]:
            continue
        lines.append(f"Table 1 over {table['episodes']} episode(s) {what} (this run, the "
                     "paper's beside it; - : a window without a whole stride):")
        for side in ("before", "after"):
            cells = []
            for key in ("cv_stride_duration", "cv_stride_length", "cot"):
                v = table[side][key]
                cells.append(f"{key} {v['mean']:.2f}" if v else f"{key} -")
                cells[-1] += f" ({s['table1']['paper'][side][key]:.2f})"
            lines.append(f"  {side:6s} " + ", ".join(cells))
    return lines


def course_text(course: dict) -> str:
    """The course of an evaluation in words (evaluate.course_of)."""
    if course["kind"] == "flat":
        return "flat ground"
    lo, hi = course["gap_widths_m"][0], course["gap_widths_m"][-1]
    widths = (", ".join(f"{w:.2f}" for w in course["gap_widths_m"]) + " m"
              if course["fixed_widths"] else f"U[{lo:.2f}, {hi:.2f}] m")
    series = f" x {course['num_series']} series" if course["num_series"] > 1 else ""
    platforms = ", ".join(f"{x:.2f}" for x in course.get("platform_lengths_m")
                          or [course["platform_length_m"]])
    return (f"{course['num_gaps']} {course['kind']} of {widths}{series}, platforms "
            f"{platforms} m, run-up {course['run_up_m']:.2f} m, "
            f"{course['lateral_width_m']:g} m wide")


@contextlib.contextmanager
def _episode_log(log, plot):
    """Where evaluate writes the first episode's signals: `log` (--log), else a temporary file
    when --plot needs them, else None (nothing recorded)."""
    if log is not None or plot is None:
        yield log
        return
    with tempfile.TemporaryDirectory(prefix="dt_drake_eval_") as tmp:
        yield str(Path(tmp) / "episode.npz")


def cmd_play(args) -> int:
    import dataclasses as dc

    from dt_drake.builders.policy import load_policy
    from dt_drake.core.scenario import with_time_step
    from dt_drake.diagrams.simulate import run_simulation

    html = Path(args.html)
    if not html.parent.is_dir():  # before minutes of simulation, not after
        raise ConfigError(f"--html: output folder does not exist: {html.parent}")
    policy = load_policy(args.policy)
    scenario = dc.replace(with_time_step(policy.env_config.scenario, args.time_step),
                          policy=str(args.policy),
                          duration=args.duration or policy.env_config.episode.duration)
    if args.terrain_seed is not None:
        scenario.terrain = dc.replace(scenario.terrain, seed=args.terrain_seed)
    if args.plot is not None:
        from dt_drake.apps.plot_cli import prepare_out_dir

        prepare_out_dir(args.plot)
    result = run_simulation(scenario, html=True)
    Path(args.html).write_text(result.html)
    if args.plot is not None:
        from dt_drake.apps.plot_cli import write_plots

        write_plots(result.logs, args.plot, gaps=result.diagram.terrain.gaps,
                    title=Path(str(args.policy)).name)
    r = result.report
    print(f"{args.policy}: {r['duration_s']:.2f} s, {r['distance_m']:.2f} m, "
          f"{'FELL' if r['fell'] else 'no fall'}, gaps "
          f"{r.get('gaps_crossed')}/{r.get('gaps_total')}"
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
    train.add_argument("--total-timesteps", dest="total_timesteps", type=positive_int,
                       help="samples to train to (default: the config's total_timesteps, the "
                            "paper's 3.5e7; rounded up to whole PPO batches)")
    train.add_argument("--n-envs", dest="n_envs", type=positive_int,
                       help="envs stepped in parallel (default: the config's n_envs)")
    train.add_argument("--seed", type=int, help="training seed (default: the config's, 0)")
    train.add_argument("--run-name", dest="run_name",
                       help="run folder name (default: the config file's stem)")
    train.add_argument("--run-root", dest="run_root",
                       help="folder of run folders (default: runs)")
    train.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.add_argument("--action-std", type=positive_list, metavar="S[,S...]",
                       help="set the policy's exploration std ([-1, 1] action scale) before "
                            "training, e.g. when resuming a run whose noise has grown: one value "
                            "for every action, one per block (mu,omega[,x_off]) or one per action")
    train.set_defaults(func=cmd_train)

    ev = sub.add_parser("evaluate", help="the paper's metrics over seeded episodes of a policy")
    ev.add_argument("policy", type=_policy_path, help="run folder or policy .zip")
    ev.add_argument("--episodes", type=positive_int, default=5,
                    help="seeded episodes (default 5)")
    ev.add_argument("--seed", type=int, default=1000,
                    help="seed of the first episode (default 1000; training seeds its workers "
                         "from 0)")
    ev.add_argument("--time-step", dest="time_step", type=float, default=PHYSICS_DT,
                    help="physics step, s (default 0.001, the paper's 1 kHz, whatever the "
                         "policy was trained at)")
    ev.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                    help="override the policy's env config, e.g. episode.v_des_range=[1.5,1.5]")
    ev.add_argument("--stochastic", action="store_true",
                    help="sample the actions with the policy's training std (seeded per episode) "
                         "instead of taking the mean: the policy PPO optimised")
    ev.add_argument("--random-phases", dest="random_phases", action="store_true",
                    help="start each episode's oscillators at random phases (the training aid "
                         "random_phase_share = 1; each episode records its initial_phases) "
                         "instead of the gait's: which phase relations the policy crosses with, "
                         "not a judgement of it")
    ev.add_argument("--workers", type=positive_int, default=1, metavar="N",
                    help="run the episodes in N processes (Ray; default 1), each a block of "
                         "consecutive seeds: the same episodes and summary as one process")
    ev.add_argument("--json", help="write per-episode metrics and the summary")
    ev.add_argument("--log", metavar="FILE.npz",
                    help="write the first episode's signals at 100 Hz (the keys of simulate "
                         "--log, plus the drive mu, omega, x_offset and the gaps)")
    ev.add_argument("--plot", metavar="DIR",
                    help="write the first episode's figures (as dt-drake plot) into DIR")
    ev.set_defaults(func=cmd_evaluate)

    play = sub.add_parser("play", help="a Meshcat replay of one rollout of a policy")
    play.add_argument("policy", type=_policy_path, help="run folder or policy .zip")
    play.add_argument("--html", required=True, help="standalone replay file to write")
    play.add_argument("--duration", type=positive, help="seconds (default: the env's episode)")
    play.add_argument("--terrain-seed", dest="terrain_seed", type=int,
                      help="seed of the gap course to lay (default: the env config's "
                           "terrain.seed)")
    play.add_argument("--time-step", dest="time_step", type=float, default=PHYSICS_DT,
                      help="physics step, s (default 0.001)")
    play.add_argument("--plot", metavar="DIR",
                      help="write the rollout's figures (as dt-drake plot) into DIR")
    play.set_defaults(func=cmd_play)


if __name__ == "__main__":
    sys.exit("use: dt-drake train | evaluate | play")
