"""`dt-drake bridge | sim-robot | estop | log-metrics | soak`: the LCM bridge to a Unitree A1
and its tools.

Registered into `dt_drake.cli` through `register(subparsers)`.  Every bad argument or config is a
ConfigError (`error: ...`, exit status 2), never a traceback.
"""

from __future__ import annotations

import dataclasses as dc
import json
import logging
import os
import sys
import time
from pathlib import Path

from dt_drake.apps.cli_args import load_scenario_args as _scenario, positive as _positive
from dt_drake.apps.cli_args import positive_int, writable as _output
from dt_drake.core.config import ConfigError

ESTOP_REPEAT_INTERVAL = 0.01  # s between the copies of an e-stop datagram


def _url(args, scenario) -> str:
    from dt_drake.core.hardware_config import check_lcm_url

    url = args.lcm_url or scenario.hardware.lcm_url
    if not url:
        raise ConfigError("--lcm-url is required (or set hardware.lcm_url in the scenario), e.g. "
                          "--lcm-url udpm://239.255.76.67:7667?ttl=0 for lcm_server, memq:// "
                          "for an in-process test")
    return check_lcm_url(url)


def _logging(verbose: bool) -> None:
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING,
                        format="%(asctime)s %(name)s %(levelname)s: %(message)s")


def _report(summary: dict, json_path: Path | None, quiet: bool = False) -> None:
    """The end-of-run summary on stdout (not with --quiet) and as JSON."""
    if not quiet:
        for k, v in summary.items():
            print(f"{k}: {v}")
    if json_path:
        json_path.write_text(json.dumps(summary, indent=2, default=str) + "\n")


def cmd_bridge(args) -> int:
    from dt_drake.diagrams.hardware import run_bridge

    scenario = _scenario(args)
    url = _url(args, scenario)
    log, js = _output(args.log), _output(args.json)
    if args.keepalive and not args.dry_run:
        raise ConfigError("--keepalive only applies to --dry-run")
    _logging(not args.quiet)
    mode = "DRY RUN (publishing nothing" + (", damping keep-alive" if args.keepalive else "") + \
        ")" if args.dry_run else "LIVE: commanding the robot"
    if not args.quiet:
        hw = scenario.hardware
        print(f"bridge on {url}: {mode}; {hw.command_rate:g} Hz, watchdog "
              f"{hw.watchdog_timeout * 1e3:g} ms (trips at a state age of "
              f"{hw.watchdog_trip_age * 1e3:g} ms); Ctrl-C stops (damping)", file=sys.stderr)
    if args.realtime_rate != 1.0:
        print(f"warning: --realtime-rate {args.realtime_rate:g}: only for a sim-robot run at the "
              "same rate, never for a real robot", file=sys.stderr)
    summary = run_bridge(scenario, url, dry_run=args.dry_run, keepalive=args.keepalive,
                         log_path=log, duration=args.duration, realtime_rate=args.realtime_rate)
    _report(summary, js, args.quiet)
    return 0


def cmd_sim_robot(args) -> int:
    from dt_drake.diagrams.sim_robot import run_sim_robot

    scenario = _scenario(args)
    url = _url(args, scenario)
    log, js, record = _output(args.log), _output(args.json), _output(args.record)
    _logging(not args.quiet)
    if not args.quiet:
        print(f"simulated A1 on {url} (LCM_Low_Cmd in, LCM_Low_State out at "
              f"{scenario.sim_robot.state_rate:g} Hz); Ctrl-C stops", file=sys.stderr)
    summary = run_sim_robot(scenario, url, duration=args.duration, log_path=log,
                            realtime_rate=args.realtime_rate, record_path=record)
    _report(summary, js, args.quiet)
    return 0


def cmd_estop(args) -> int:
    from dt_drake.diagrams.hardware import make_lcm, send_safety_cmd
    from dt_drake.core.hardware_config import HardwareConfig, check_lcm_url

    url = check_lcm_url(args.lcm_url)
    if url.startswith("memq://"):
        raise ConfigError("--lcm-url: memq:// delivers only inside one process, so an e-stop "
                          "from this command reaches no bridge; give the bridge's URL, e.g. "
                          "udpm://239.255.76.67:7667?ttl=0")
    lcm = make_lcm(url)
    channel = args.channel or HardwareConfig().safety_channel
    # UDP multicast may drop a datagram: repeat it (the bridge latches the first it gets).
    for k in range(args.repeat):
        if k:
            time.sleep(ESTOP_REPEAT_INTERVAL)
        send_safety_cmd(lcm, channel, estop=not args.reset, reset=args.reset, reason=args.reason)
    print(f"sent {'reset' if args.reset else 'e-stop'} x{args.repeat} on {channel} ({url})")
    return 0


def cmd_log_metrics(args) -> int:
    from dt_drake.diagrams.hardware import metrics_from_lcm_log
    from dt_drake.core.hardware_config import load_hardware_scenario

    scenario = load_hardware_scenario(args.scenario, args.set or []) if args.scenario else None
    js = _output(args.json)
    out = metrics_from_lcm_log(args.log, scenario)
    text = json.dumps(out, indent=2, allow_nan=False)
    print(text)
    if js:
        js.write_text(text + "\n")
    return 0


def cmd_soak(args) -> int:
    from dt_drake.apps import soak
    from dt_drake.core.soak_config import load_soak_config
    from dt_drake.apps.soak_report import summary_lines

    # The flags are typed values applied after the file and the user's --set strings (a flag
    # wins over a --set of its key); every error comes before anything starts.
    config = load_soak_config(args.config, args.set or [])
    flags = {key: getattr(args, key) for key in ("duration", "realtime_rate", "seed")
             if getattr(args, key) is not None}
    if flags:
        config = dc.replace(config, **flags)
        config.validate()
    out = Path(args.out)
    if not out.parent.is_dir():
        raise ConfigError(f"--out: folder does not exist: {out.parent}")
    if os.environ.get(soak.NAMESPACE_ENV) != "1":  # the same command line, inside a namespace
        argv = ["soak", *(["--config", args.config] if args.config else []),
                *[a for s in args.set or [] for a in ("--set", s)],
                *[a for key, value in flags.items()
                  for a in (f"--{key.replace('_', '-')}", str(value))], "--out", str(out)]
        return soak.rerun_in_namespace(argv)
    report = soak.run(config, out)
    print("\n".join(summary_lines(report)))
    print(f"report: {out / 'report.json'}, figure: {out / 'torque.png'}")
    return 0 if report["passed"] else 1


def register(sub) -> None:
    """Add the hardware subcommands to the `dt-drake` parser's subparsers."""
    b = sub.add_parser("bridge", help="run the controller on a Unitree A1 (or sim-robot) over LCM")
    b.add_argument("scenario", help="scenario YAML with a hardware: section "
                                    "(e.g. diagrams/hardware_trot.yaml)")
    b.add_argument("--lcm-url", help="LCM URL (lcm_server: udpm://239.255.76.67:7667?ttl=0)")
    b.add_argument("--dry-run", action="store_true",
                   help="read the state and log what would be sent; publish nothing")
    b.add_argument("--keepalive", action="store_true",
                   help="with --dry-run: publish damping commands (Kp = 0) so lcm_server keeps "
                        "running")
    b.add_argument("--log", help="write an LCM log (LowState, LowCmd, bridge_status_t, "
                                 "policy_action_t)")
    b.add_argument("--duration", type=_positive, help="stop after this many seconds (default: "
                                                       "until Ctrl-C)")
    b.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a scenario value (repeatable), e.g. hardware.command_rate=1000")
    b.add_argument("--json", help="write the end-of-run summary as JSON")
    b.add_argument("--realtime-rate", type=_positive, default=1.0,
                   help="simulated seconds per wall second (default 1; < 1 only against a "
                        "sim-robot run at the same rate on a slow machine)")
    b.add_argument("--quiet", action="store_true",
                   help="warnings and errors only (no banner, no summary on stdout; --json "
                        "still written)")
    b.set_defaults(func=cmd_bridge)

    s = sub.add_parser("sim-robot", help="a simulated A1 behind lcm_server's LCM interface")
    s.add_argument("scenario", help="scenario YAML (model, terrain, optional sim_robot: section)")
    s.add_argument("--lcm-url", help="LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0")
    s.add_argument("--duration", type=_positive, help="stop after this many seconds (default: "
                                                       "until Ctrl-C)")
    s.add_argument("--log", help="write an LCM log of LowState / LowCmd")
    s.add_argument("--record", metavar="FILE.npz",
                   help="write the robot side's check of every plant step (demanded and applied "
                        "torque, damping, base position; needs --duration)")
    s.add_argument("--realtime-rate", type=_positive, default=1.0,
                   help="simulated seconds per wall second (default 1)")
    s.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a scenario value, e.g. sim_robot.state_drop_rate=0.01")
    s.add_argument("--json", help="write the end-of-run summary as JSON")
    s.add_argument("--quiet", action="store_true",
                   help="warnings and errors only (no banner, no summary on stdout)")
    s.set_defaults(func=cmd_sim_robot)

    e = sub.add_parser("estop", help="send an e-stop (or --reset) safety_cmd_t to the bridge")
    e.add_argument("--lcm-url", required=True, help="the bridge's LCM URL")
    e.add_argument("--reset", action="store_true", help="clear a latched stop (soft start again)")
    e.add_argument("--reason", default="operator", help="text logged by the bridge")
    e.add_argument("--channel", help="safety channel (default DT_SAFETY_CMD)")
    e.add_argument("--repeat", type=positive_int, default=5,
                   help=f"copies sent, {ESTOP_REPEAT_INTERVAL * 1e3:g} ms apart (default 5)")
    e.set_defaults(func=cmd_estop)

    k = sub.add_parser("soak", help="sim-robot and bridge over multicast in a network namespace "
                                    "of their own, with faults on the link, measured")
    k.add_argument("--config", help="soak config YAML (default: dt_drake.core.soak_config's "
                                    "defaults)")
    k.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a soak config value, e.g. mild.drop=0.1 or "
                        "'scenario_overrides=[hardware.soft_start_duration=0.5]'")
    k.add_argument("--duration", type=_positive, help="simulated seconds (default 60)")
    k.add_argument("--realtime-rate", dest="realtime_rate", type=_positive,
                   help="simulated seconds per wall second (default 0.25)")
    k.add_argument("--seed", type=int, help="faults' seed (default 0)")
    k.add_argument("--out", default="soak", help="folder of the report, figure, logs "
                                                 "(default ./soak)")
    k.set_defaults(func=cmd_soak)

    m = sub.add_parser("log-metrics", help="locomotion metrics from a bridge / sim-robot LCM log")
    m.add_argument("log", help="LCM log file written with --log")
    m.add_argument("--scenario", help="the scenario YAML of the run (terrain gaps, thresholds)")
    m.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a value of --scenario (repeatable), e.g. "
                        "hardware.contact_force_threshold=20")
    m.add_argument("--json", help="also write the metrics as JSON")
    m.set_defaults(func=cmd_log_metrics)
