"""`dt-drake sweep SWEEP.yaml`: train + evaluate jobs (variants x seeds) on Ray (dt_drake.apps.sweep)."""

from dt_drake.apps.cli_args import positive_int


def cmd_sweep(args) -> int:
    from dt_drake.apps.sweep import job_state, load_sweep, run_sweep

    sweep = load_sweep(args.sweep, args.set or [], runs_root=args.runs_root)
    if args.dry_run:
        print(f"sweep {sweep.config.name}: {len(sweep.jobs)} jobs of "
              f"{sweep.jobs[0].config.total_timesteps} steps -> {sweep.folder}")
        for job in sweep.jobs:
            state = job_state(job)
            steps = f" from {state['steps']} steps" if state.get("steps") else ""
            print(f"  {job.name}: {state['state']}{steps} ({job.cpus} CPU)")
        return 0
    summary = run_sweep(sweep, address=args.address, max_parallel=args.max_parallel)
    return 1 if summary["counts"]["failed"] else 0


def register(sub) -> None:
    p = sub.add_parser("sweep", help="train + evaluate a sweep's jobs (variants x seeds) on Ray")
    p.add_argument("sweep", help="sweep YAML (training/sweeps/*.yaml)")
    p.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a sweep value, e.g. total_timesteps=200000 or seeds=[0]")
    p.add_argument("--address", help="join a running Ray cluster (e.g. auto, ray://head:10001); "
                   "default: a local Ray started for the sweep, one job per core")
    p.add_argument("--max-parallel", dest="max_parallel", type=positive_int,
                   help="at most N jobs at once (local Ray: N x the job's CPUs)")
    p.add_argument("--runs-root", dest="runs_root",
                   help="folder of sweep folders (default: the sweep's runs_root, runs)")
    p.add_argument("--dry-run", dest="dry_run", action="store_true",
                   help="list the jobs and what each would do (new, resume, evaluate, done)")
    p.set_defaults(func=cmd_sweep)
