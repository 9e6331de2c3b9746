"""`dt-drake experiment NAME`: one pipeline per result of the paper this project can produce.

Each writes results.json, results.md (our numbers beside the paper's, only those its text or
tables state) and PNG figures into --out (default out/experiments/NAME):

--quick trains nothing and runs in well under a minute: few, short episodes at a coarse physics
step; the gap pipelines without --policy judge an untrained PPO (a stand-in that tests the
pipeline), the table pipelines without --runs judge untrained runs of two of their variants.

The files they read (scenarios, training configs and sweeps, the shipped policies, training runs)
are looked up under --data-root DIR first, then in the package's data: the source checkout, or in
an installed package what ships under dt_drake/data/ (dt_drake.experiments.data).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dt_drake.apps.cli_args import positive_int
from dt_drake.core.config import ConfigError
from dt_drake.experiments.common import REPORT_SEED
from dt_drake.experiments.experiment import Experiment, Request, misused_options
from dt_drake.experiments.registry import EXPERIMENTS, listing

NAMES = tuple(EXPERIMENTS)


def _check(experiment: Experiment, args) -> None:
    """Options that do not apply to the experiment: a ConfigError naming them."""
    wrong = misused_options(experiment, args, EXPERIMENTS.values())
    if wrong:
        raise ConfigError(f"experiment {experiment.name}: " + "; ".join(wrong) + " does not apply")
    if args.time_step is not None:
        from dt_drake.core.rates import check_physics_step

        check_physics_step(args.time_step, "--time-step")


def cmd_experiment(args) -> int:
    from dt_drake.experiments import common as c
    from dt_drake.experiments import data

    experiment = EXPERIMENTS[args.name]
    _check(experiment, args)
    out = Path(args.out) if args.out else Path("out") / "experiments" / args.name
    settings = c.Settings(quick=args.quick, episodes=args.episodes,
                          seed=experiment.seed if args.seed is None else args.seed,
                          time_step=args.time_step, workers=args.workers or 1)
    request = Request(out, settings, tuple(args.policy or ()),
                      None if args.runs is None else tuple(args.runs), args.checkpoints,
                      args.doc, args.extended, _command(args))
    with data.using(args.data_root), _workers(settings.workers):
        r = experiment.run(request)
    for line in experiment.summary(r, request):  # a --quick stand-in's say so on every line
        print(c.labelled(line, r.get("stand_in_label")))
    print(f"-> {out / 'results.md'}, {out / 'results.json'}")
    return 0


def _workers(n: int):
    """One Ray for all of an experiment's parallel evaluations (each would start its own)."""
    import contextlib

    from dt_drake.training import local_ray

    return local_ray.session(n) if n > 1 else contextlib.nullcontext()


def _command(args) -> str:
    """The command line that makes this output again (the document names it): the options
    given."""
    words = ["dt-drake experiment", args.name]
    words += [f"--runs {' '.join(args.runs)}"] if args.runs else []
    for option, value in (("--checkpoints", args.checkpoints), ("--episodes", args.episodes),
                          ("--seed", args.seed), ("--time-step", args.time_step),
                          ("--workers", args.workers),
                          ("--out", args.out), ("--doc", args.doc),
                          ("--data-root", args.data_root)):
        words += [f"{option} {value}"] if value is not None else []
    return " ".join(words)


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


def _epilog() -> str:
    """The docstring past its first paragraph, with the registry's list after its second."""
    paragraphs = __doc__.split("\n\n")
    return "\n\n".join([paragraphs[1], listing(), *paragraphs[2:]])


def register(sub) -> None:
    p = sub.add_parser("experiment", help="reproduce one of the paper's results (tables, "
                       "figures, markdown beside the paper's numbers)",
                       description=__doc__.split("\n\n")[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=_epilog())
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
    p.add_argument("--workers", type=positive_int, metavar="N",
                   help="evaluate each policy's episodes in N processes (Ray; default 1): the "
                   "same numbers, about N times sooner on N free cores")
    p.add_argument("--extended", action="store_true",
                   help="cot-speed: also the extended gaits of Fig. 2C")
    p.add_argument("--data-root", dest="data_root", metavar="DIR",
                   help="look the data files up here first (a folder laid out like the "
                   "repository: diagrams/, training/, models/policies/), then in the package's")
    p.set_defaults(func=cmd_experiment)
