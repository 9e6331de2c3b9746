"""Compare a run's checkpoints on the gap courses that disagree: by default the 1.5 m run-up the
gap configs train on and the 3 m one (the official terrain's; `--run-ups` names others), each with
the paper's 4 gaps, at 1 ms, on the selection seeds (1000-1019; report on 3000-3049, which no
checkpoint was chosen on).

    python training/select_checkpoints.py runs/gap_omega_wider 7665456 8065456 --episodes 5
    # -> runs/gap_omega_wider/select/<steps>_<run-up>m.json and one table row per checkpoint

Each evaluation is its own `dt-drake evaluate` process, `--jobs` at a time (default: one per core).
"""

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from dt_drake.core.run_folder import checkpoint_zip


def share(summary, segment, gait):
    """The share of a segment's strides labelled `gait`, or "-" with no strides there."""
    counts = (summary.get("stride_labels") or {}).get(segment) or {}
    total = sum(counts.values())
    return f"{counts.get(gait, 0) / total:.2f}" if total else "-"


def phases(summary, segment):
    """FL, RR and RL's touchdown phases in FR's stride over a segment ("-" for a foot with none)."""
    found = (summary.get("touchdown_phases") or {}).get(segment)
    if not found:
        return "-"
    return " ".join("-" if p is None else f"{p:.2f}" for p in found["phases"][1:])


def cell(r):
    """One course's cell of the table, from its evaluation summary `r`."""
    return (f"{r['gaps_crossed']:>3}/{r['gaps_total']:<3} {r['falls']:>5}  "
            f"{r['trot_then_pronk_or_bound']:>11.2f}  {share(r, 'run_up', 'trot'):>11}  "
            f"{phases(r, 'run_up'):>13}  {phases(r, 'gaps')}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="run folder with checkpoints/")
    parser.add_argument("steps", type=int, nargs="+", help="checkpoints' sample counts")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1000, help="first seed (default 1000)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, help="JSON folder (default RUN/select)")
    parser.add_argument("--run-ups", type=float, nargs="+", default=[1.5, 3.0],
                        help="run-up lengths in m, one course each (default 1.5 3)")
    args = parser.parse_args()
    if args.episodes < 1 or args.jobs < 1:
        sys.exit("error: --episodes and --jobs must be >= 1")
    if min(args.run_ups) <= 0:
        sys.exit(f"error: --run-ups must be > 0 m, got {args.run_ups}")
    # Course name -> evaluate overrides, each with the paper's 4 gaps (Methods, "Gap crossing").
    courses = {f"{r:g}m": [f"scenario.terrain.run_up={r:g}", "scenario.terrain.num_gaps=4"]
               for r in args.run_ups}
    missing = [str(path) for path in (checkpoint_zip(args.run, s) for s in args.steps)
               if not path.is_file()]
    if missing:
        sys.exit(f"error: no checkpoint {', '.join(missing)}")
    out = args.out or args.run / "select"
    out.mkdir(parents=True, exist_ok=True)

    def evaluate(job):
        steps, course = job
        path = out / f"{steps}_{course}.json"
        command = ["dt-drake", "evaluate", str(checkpoint_zip(args.run, steps)), "--episodes",
                   str(args.episodes), "--seed", str(args.seed), "--json", str(path)]
        for override in courses[course]:
            command += ["--set", override]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode:
            raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr[-2000:]}")
        return job, json.loads(path.read_text())["summary"]

    jobs = [(s, c) for s in args.steps for c in courses]
    with ThreadPoolExecutor(args.jobs) as pool:
        results = dict(pool.map(evaluate, jobs))
    print(f"seeds {args.seed}-{args.seed + args.episodes - 1}, 4 gaps, 1 ms; touchdown phases of "
          "FL RR RL in FR's stride (trot 0.50 0.50 0.00, pronk 0 0 0)")
    print(f"{'samples':>10} | " + " | ".join(
        f"{c} crossed  falls  trot->pronk  run-up trot  run-up phases  gap phases" for c in courses))
    for s in args.steps:
        print(f"{s:>10,} | " + " | ".join(cell(results[(s, c)]) for c in courses))


if __name__ == "__main__":
    main()
