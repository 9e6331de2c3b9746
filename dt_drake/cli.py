"""`dt-drake`: simulate scenarios, benchmark, train / evaluate / play policies, and bridge to the A1.

Every subcommand loads its inputs and validates them before any simulation starts; a bad argument or
config stops with `error: <what is wrong>` and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from dt_drake import __version__
from dt_drake.apps.cli_args import load_scenario_args as _load, positive as _positive
from dt_drake.apps.cli_args import positive_int, writable as _writable
from dt_drake.core.config import ConfigError


def cmd_simulate(args) -> int:
    scenario = _load(args)
    outputs = {k: _writable(getattr(args, k)) for k in ("json", "html", "log", "graph")}
    if args.plot is not None:
        from dt_drake.apps.plot_cli import prepare_out_dir

        prepare_out_dir(args.plot)
    from dt_drake.diagrams.simulate import run_simulation, save_logs

    result = run_simulation(scenario, html=outputs["html"] is not None,
                            stop_at_fall=not args.continue_after_fall)
    r = result.report
    fall = (f"FELL at {r['fall_time_s']:.2f} s ({r['fall_cause'].replace('_', ' ')}; "
            "measured until then)" if r["fell"] else "did not fall")
    print(f"{args.scenario}: gait {r['gait']}, {r['duration_s']:.2f} s simulated, "
          f"{r['distance_m']:.2f} m forward ({r['mean_forward_speed_mps']:.2f} m/s), "
          f"min base height {r['min_base_height_m']:.3f} m, {fall}, "
          f"realtime x{r['realtime_factor']:.2f}")
    if r.get("gaps_total"):
        print(f"gaps crossed {r['gaps_crossed']} / {r['gaps_total']} "
              f"(success rate {r['success_rate']:.2f})")
    if r.get("error"):
        print(f"warning: {r['error']}", file=sys.stderr)
    if outputs["json"]:
        outputs["json"].write_text(json.dumps(r, indent=2, allow_nan=False) + "\n")
    gaps = result.diagram.terrain.gaps
    fall = (r["fall_time_s"], r["fall_cause"]) if r["fell"] else None
    if outputs["log"]:
        save_logs(outputs["log"], result.logs, gaps=gaps, fall=fall)
    if outputs["html"]:
        outputs["html"].write_text(result.html)
    if outputs["graph"]:
        outputs["graph"].write_text(result.diagram.diagram.GetGraphvizString(max_depth=1))
    if args.plot is not None:
        from dt_drake.apps.plot_cli import write_plots

        write_plots(result.logs, args.plot, gaps=gaps, title=Path(args.scenario).name, fall=fall)
    return 1 if r.get("error") else 0


def cmd_bench(args) -> int:
    from dt_drake.apps.bench import main as bench_main

    return bench_main(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dt-drake", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"dt-drake {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    sim = sub.add_parser("simulate", help="build a scenario's Diagram, simulate it, report")
    sim.add_argument("scenario", help="scenario YAML (e.g. diagrams/flat_trot.yaml)")
    sim.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                     help="override a scenario value (repeatable), e.g. cpg.gait=pronk")
    sim.add_argument("--duration", type=_positive, help="simulated seconds (overrides the YAML)")
    sim.add_argument("--time-step", dest="time_step", type=_positive, metavar="S",
                     help="physics step, s (overrides plant_config.time_step; default the "
                          "scenario's, 0.001: the paper's 1 kHz)")
    sim.add_argument("--seed", type=int,
                     help="seed of the scenario's random draws: the gap course (terrain.seed) "
                          "and the oscillators' initial amplitudes (cpg.seed)")
    sim.add_argument("--continue-after-fall", dest="continue_after_fall", action="store_true",
                     help="simulate on after a fall (the run stops there by default); the "
                          "report still measures only the time before it")
    sim.add_argument("--json", help="write the report as JSON")
    sim.add_argument("--html", help="write a standalone Meshcat replay")
    sim.add_argument("--log", help="write the inspectable ports' time series (.npz)")
    sim.add_argument("--graph", help="write the Diagram's wiring (Graphviz dot)")
    sim.add_argument("--plot", metavar="DIR",
                     help="write the run's figures (as dt-drake plot) into DIR")
    sim.set_defaults(func=cmd_simulate)

    bench = sub.add_parser("bench", help="microseconds per 1 ms step: plant alone vs full diagram")
    bench.add_argument("--seconds", type=_positive, default=2.0, help="simulated seconds per run")
    bench.add_argument("--runs", type=positive_int, default=5,
                       help="runs per case (median reported; default 5)")
    bench.add_argument("--scenario", help="scenario YAML to time (default: the open-loop trot)")
    bench.add_argument("--json", help="write the figures as JSON")
    bench.add_argument("--ports", help="comma-separated ports the sensors case pulls "
                       "(default: all nine sensor ports)")
    bench.add_argument("--breakdown", action="store_true",
                       help="also time each sensor computation inside one extra sensors run")
    bench.set_defaults(func=cmd_bench)

    for register in _extra_commands():
        register(sub)
    return parser


def _extra_commands():
    """Subcommands living beside their subsystems (training, hardware bridge, figures, sweeps)."""
    from dt_drake.apps import hardware_cli, plot_cli, sweep_cli
    from dt_drake.training import cli as training_cli

    return [training_cli.register, hardware_cli.register, plot_cli.register, sweep_cli.register,
            __import__("dt_drake.experiments.cli", fromlist=["register"]).register]


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C (train: TERM too), after the command saved its state
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
