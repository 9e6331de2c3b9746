"""`dt-drake experiment NAME`: one pipeline per result of the paper this project can produce.

Each writes results.json, results.md (our numbers beside the paper's, only those its text or
tables state) and PNG figures into --out (default out/experiments/NAME):

    table1             Table 1: CV of stride duration / length and CoT before and after the gait
                       transition of a gap policy over 8 gaps       (dt_drake.experiments.table1)
    gap-crossing       Fig. 3 (one episode over 8 gaps) and the success over the 4-gap, 8-gap and
                       6+6 test sets                           (dt_drake.experiments.gap_crossing)
    hardware-course    the 0.30 / 0.21 / 0.18 / 0.14 m hardware course in simulation
                                                            (dt_drake.experiments.hardware_course)
    cot-speed          Fig. 2A-B: CoT, CV, DCM offset, peak force against speed for the flat walk
                       and trot, CoT fits and the EOTS; --extended: Fig. 2C
                                                                  (dt_drake.experiments.cot_speed)
    observation-cases  Fig. 5 from a sweep's run folders  (dt_drake.experiments.observation_cases)
    couplings          Fig. 5 cases 1, 11-13 from a sweep's run folders
    reward-cases       Fig. 4 from a sweep's run folders
    transition         issue 34: does the trot -> pronk transition emerge, and does the trot fail
                       over the gaps where no coupling crosses (the premise), judged from training
                       runs (--runs NAME=FOLDER ..., default issue 34's under training/runs/)
                                                                 (dt_drake.experiments.transition)

--quick trains nothing and runs in well under a minute: few, short episodes at a coarse physics
step; the gap pipelines without --policy judge an untrained PPO (a stand-in that tests the
pipeline), the table pipelines without --runs judge untrained runs of two of their variants.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dt_drake.apps.cli_args import positive_int
from dt_drake.core.config import ConfigError
from dt_drake.experiments.common import REPORT_SEED

GAP_EXPERIMENTS = ("table1", "gap-crossing", "hardware-course")
TABLES = {"observation-cases": "observation_cases", "couplings": "couplings",
          "reward-cases": "reward_cases"}
NAMES = (*GAP_EXPERIMENTS, "cot-speed", *TABLES, "transition")
# --quick tables: two variants of each sweep (run folders <variant>_seed0), untrained.
QUICK_VARIANTS = {
    "observation_cases": ("01_all_feet_distances", "10_no_gap_information"),
    "couplings": ("none", "walk"),
    "reward_cases": ("19_viability-high_cot-low_force-low", "01_viability-low_cot-low_force-low"),
}


def _check(args) -> None:
    """Options that do not apply to the experiment: a ConfigError naming them."""
    name = args.name
    wrong = []
    if args.policy and (name in TABLES or name == "transition"):
        wrong.append("--policy (it reads run folders: --runs)")
    if args.policy and len(args.policy) > 1 and name != "cot-speed":
        wrong.append("--policy more than once (only cot-speed takes one per gait)")
    if args.runs is not None and name not in TABLES and name != "transition":
        wrong.append("--runs (only observation-cases, couplings, reward-cases, transition)")
    if args.runs is not None and name in TABLES and len(args.runs) > 1:
        wrong.append("--runs more than once (a table reads one sweep folder)")
    for option, value in (("--checkpoints", args.checkpoints), ("--doc", args.doc)):
        if value is not None and name != "transition":
            wrong.append(f"{option} (only transition)")
    if args.extended and name != "cot-speed":
        wrong.append("--extended (only cot-speed)")
    if args.episodes is not None and (name == "hardware-course" or
                                      (name in TABLES and not args.quick)):
        wrong.append("--episodes (hardware-course is one run; a table's sweep sets its episodes)")
    if args.time_step is not None and name in TABLES:
        wrong.append("--time-step (a table's sweep sets its physics step)")
    if wrong:
        raise ConfigError(f"experiment {name}: " + "; ".join(wrong) + " does not apply")
    if args.time_step is not None:
        from dt_drake.core.rates import check_physics_step

        check_physics_step(args.time_step, "--time-step")


def cmd_experiment(args) -> int:
    from dt_drake.experiments import common as c

    _check(args)
    out = Path(args.out) if args.out else Path("out") / "experiments" / args.name
    seed = args.seed
    if seed is None:
        from dt_drake.experiments.transition import SEED

        seed = SEED if args.name == "transition" else REPORT_SEED
    settings = c.Settings(quick=args.quick, episodes=args.episodes, seed=seed,
                          time_step=args.time_step)
    policy = args.policy[0] if args.policy and args.name != "cot-speed" else None
    r = _run(args, out, settings, policy)

    def say(line: str) -> None:  # a --quick stand-in's figures say so on every line
        print(c.labelled(line, r.get("stand_in_label")))

    if args.name == "table1":
        t = r["table1"]
        cells = []
        for key in ("cv_stride_duration", "cv_stride_length", "cot"):
            b, a = t["before"][key]["ours"], t["after"][key]["ours"]
            cells.append(f"{key} {c.fmt(b)} -> {c.fmt(a)} (paper {t['before'][key]['paper']} "
                         f"-> {t['after'][key]['paper']})")
        say(f"table1: {r['episodes_with_split']} of {r['episodes']} episodes with a split "
            f"({', '.join(f'{k}: {v}' for k, v in r['split_by'].items()) or 'none'}); "
            + "; ".join(cells))
    elif args.name == "gap-crossing":
        from dt_drake.training.evaluate import gait_text

        for name, s in r["test_sets"].items():
            say(f"{name}: gaps crossed {s['gaps_crossed']} / {s['gaps_total']} "
                f"(success {c.fmt(s['success_rate'], '.1f', 100)} %), falls {s['falls']}")
        f3 = r["fig3"]
        say(f"Fig. 3 episode (seed {f3['seed']}): {f3['gaps_crossed']} / {f3['gaps_total']} "
            f"gaps, gait {gait_text(f3['run_up_gait'])} -> {gait_text(f3['gaps_gait'])} over "
            f"the gaps, {len(r['figures']) - 1} panels in {out / 'fig3'}")
    elif args.name == "hardware-course":
        say(f"hardware course: gaps crossed {r['gaps_crossed']} / {r['gaps_total']}, "
            + (f"FELL at {r['fall_time_s']:.2f} s" if r["fell"] else "no fall")
            + f", speed over the gaps {c.fmt(r['gaps_mean_speed_mps'])} m/s (paper: 4 / 4 at "
            "1.3 m/s), transitions "
            + (", ".join(f"{t['from']}->{t['to']}" for t in r["transitions"]) or "none"))
    elif args.name == "cot-speed":
        for gait, g in r["gaits"].items():
            say(f"{gait}: " + ("missing (" + g["path"] + ")" if g["status"] == "missing" else
                               f"{len(g['speeds'])} speeds x {g['episodes_per_speed']} "
                               f"episode(s), {g['path']}"))
        say(r["eots"]["statement"])
    elif args.name == "transition":
        for line in r["lines"]:
            say(line)
    else:
        say(f"{args.name}: {len(r.get('missing', []))} case(s) missing; table from "
            f"{r['runs_dir']}")
    print(f"-> {out / 'results.md'}, {out / 'results.json'}")
    return 0


def _run(args, out: Path, settings, policy) -> dict:
    """The experiment's pipeline: its result (results.json's content)."""
    if args.name == "table1":
        from dt_drake.experiments import table1

        return table1.run(out, policy, settings)
    if args.name == "gap-crossing":
        from dt_drake.experiments import gap_crossing

        return gap_crossing.run(out, policy, settings)
    if args.name == "hardware-course":
        from dt_drake.experiments import hardware_course

        return hardware_course.run(out, policy, settings)
    if args.name == "cot-speed":
        from dt_drake.experiments import cot_speed

        return cot_speed.run(out, args.policy, settings, extended=args.extended)
    if args.name == "transition":
        from dt_drake.experiments import transition

        return transition.run(out, settings, args.runs, args.checkpoints, args.doc,
                              _command(args))
    return _table(args, out, settings)


def _command(args) -> str:
    """The command line that makes this output again (the document names it): the options
    given."""
    words = ["dt-drake experiment", args.name]
    words += [f"--runs {' '.join(args.runs)}"] if args.runs else []
    for option, value in (("--checkpoints", args.checkpoints), ("--episodes", args.episodes),
                          ("--seed", args.seed), ("--time-step", args.time_step),
                          ("--out", args.out), ("--doc", args.doc)):
        words += [f"{option} {value}"] if value is not None else []
    return " ".join(words)


def _table(args, out: Path, settings) -> dict:
    import importlib

    from dt_drake.experiments import common as c

    module_name = TABLES[args.name]
    module = importlib.import_module(f"dt_drake.experiments.{module_name}")
    if args.runs is not None:
        runs = Path(args.runs[0])
        if not runs.is_dir():
            raise ConfigError(f"--runs: no such folder: {runs}")
    elif not args.quick:
        runs = Path("runs") / module_name
        if not runs.is_dir():
            raise ConfigError(f"no sweep folder {runs}: run `dt-drake sweep "
                              f"training/sweeps/{module_name}.yaml` first, or pass --runs DIR "
                              "(or --quick to try the pipeline on untrained runs)")
    out = c.prepare_out(out)
    untrained = args.quick and args.runs is None
    if untrained:
        runs = c.quick_sweep(module_name, QUICK_VARIANTS[module_name], out / "quick_runs",
                             settings)
    result = module.run(runs, out, c.STAND_IN_UNTRAINED if untrained else None)
    if args.quick and args.runs is None:  # say so in the table's own outputs
        result["quick"] = {"untrained": True, "variants": list(QUICK_VARIANTS[module_name]),
                           "runs": c.rel(runs)}
        c.write_json(out / "results.json", result)
        note = c.quick_note({"untrained": True}, settings)
        note[0] += (f" Run folders: untrained runs of {', '.join(QUICK_VARIANTS[module_name])} "
                    f"(seed 0) in `{c.rel(runs)}`, {settings.n_episodes(0)} episode(s) of "
                    f"{c.QUICK_EPISODE_S:g} s at {settings.physics_step() * 1e3:g} ms on gaps of "
                    "U[0.02, 0.04] m.")
        md = (out / "results.md").read_text().split("\n", 2)
        (out / "results.md").write_text("\n".join([md[0], md[1], *note, md[2]]))
    return result


def _samples(text: str) -> int:
    """An argparse type: a sample count >= 1, also written as 5e6."""
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not (value >= 1 and value == int(value)):
        raise argparse.ArgumentTypeError(f"expected a whole sample count >= 1 (e.g. 5e6), "
                                         f"got {text!r}")
    return int(value)


def register(sub) -> None:
    p = sub.add_parser("experiment", help="reproduce one of the paper's results (tables, "
                       "figures, markdown beside the paper's numbers)",
                       description=__doc__.split("\n\n")[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=__doc__.split("\n\n", 1)[1])
    p.add_argument("name", choices=NAMES, metavar="NAME", help=", ".join(NAMES))
    p.add_argument("--policy", action="append", metavar="RUN",
                   help="policy run folder or .zip (gap experiments: default "
                   "models/policies/gap_crossing; cot-speed: once per gait, default "
                   "models/policies/flat_walk and flat_trot)")
    p.add_argument("--quick", action="store_true",
                   help="train nothing, few short episodes: a check of the pipeline (< 60 s)")
    p.add_argument("--out", metavar="DIR", help="output folder (default out/experiments/NAME)")
    p.add_argument("--runs", nargs="+", metavar="DIR",
                   help="tables: the sweep folder to read (default runs/<sweep name>); "
                   "transition: NAME=FOLDER of each run to judge (default: issue 34's runs "
                   "under training/runs/ that hold a policy)")
    p.add_argument("--checkpoints", type=_samples, metavar="EVERY",
                   help="transition: also judge the checkpoint nearest every multiple of EVERY "
                   "samples (e.g. 5e6)")
    p.add_argument("--doc", metavar="FILE",
                   help="transition: also write the document (docs/results/transition.md), its "
                   "figure links pointing into --out")
    p.add_argument("--episodes", type=positive_int, metavar="N",
                   help="seeded episodes per test set / per speed (default: the experiment's)")
    p.add_argument("--seed", type=int,
                   help=f"seed of the first episode (default {REPORT_SEED}, transition 3000: "
                   "checkpoints are chosen on 1000-1019)")
    p.add_argument("--time-step", dest="time_step", type=float, metavar="S",
                   help="physics step, s (default 0.001; --quick: 0.005, cot-speed the "
                   "policy's training step)")
    p.add_argument("--extended", action="store_true",
                   help="cot-speed: also the extended gaits of Fig. 2C")
    p.set_defaults(func=cmd_experiment)
