"""Copy a run's resumable state into a small folder that can be committed and resumed elsewhere.

The newest checkpoint (or the one `--steps` names), its VecNormalize, the learning curve up to it,
train.yaml (its paths rebased onto the new folder), env.yaml and the kept checkpoints (kept/,
`keep_every`) up to it.

    python training/snapshot_run.py runs/gap_crossing training/runs/gap_crossing
    # later, on any machine:
    cp -r training/runs/gap_crossing runs/ && \\
        dt-drake train training/runs/gap_crossing/train.yaml --resume

`--steps N` copies checkpoint N instead (e.g. the one chosen to ship under models/policies/).
The folder holds no checkpoints/: `--resume` starts from its policy.zip at the learning curve's
last step count (dt_drake.training.train.latest_checkpoint), so the curve goes on as one.
"""

import argparse
import csv
import io
import sys
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from dt_drake.core import atomic_file
from dt_drake.core.run_folder import (KEPT, checkpoint_stats, checkpoint_steps, checkpoint_zip,
                                      latest_checkpoint)
from dt_drake.training.config import load_train_config, relative_to

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("run", type=Path, help="run folder with checkpoints/")
parser.add_argument("dest", type=Path,
                    help="folder to write (its files are overwritten; "
                         "others, e.g. README.md, kept)")
parser.add_argument("--steps", type=int, help="the checkpoint's sample count (default: newest)")
args = parser.parse_args()

if args.steps is not None:
    policy, stats, steps = (checkpoint_zip(args.run, args.steps),
                            checkpoint_stats(args.run, args.steps), args.steps)
    if not policy.is_file():
        sys.exit(f"error: no checkpoint {policy}")
    stats = stats if stats.is_file() else None
else:
    found = latest_checkpoint(args.run) if (args.run / "checkpoints").is_dir() else None
    if found is None:
        sys.exit(f"error: no checkpoint in {args.run / 'checkpoints'}")
    policy, stats, steps = found
args.dest.mkdir(parents=True, exist_ok=True)
# Every file is replaced whole (dt_drake.core.atomic_file): a kill leaves each old or new, never torn.
if stats is not None:  # before the policy, as a run's checkpoints are written
    atomic_file.copy_file(stats, args.dest / "vecnormalize.pkl")
atomic_file.copy_file(policy, args.dest / "policy.zip")
atomic_file.copy_file(args.run / "env.yaml", args.dest / "env.yaml")
train_config = load_train_config(args.run / "train.yaml")
atomic_file.write_text(args.dest / "train.yaml",
                       yaml_dump_typed(relative_to(train_config, args.dest)))
with open(args.run / "learning_curve.csv") as f:
    reader = csv.DictReader(f)
    rows = [r for r in reader if int(r["timesteps"]) <= steps]
    columns = reader.fieldnames
text = io.StringIO(newline="")
writer = csv.DictWriter(text, columns)
writer.writeheader()
writer.writerows(rows)
atomic_file.write_text(args.dest / "learning_curve.csv", text.getvalue())
# The kept checkpoints (keep_every) up to it travel too: they are what the run is judged at.
kept = sorted(n for n in map(checkpoint_steps, (args.run / KEPT).glob("ppo_*_steps.zip"))
              if n is not None and n <= steps)
for n in kept:
    (args.dest / KEPT).mkdir(exist_ok=True)
    for path in (checkpoint_stats(args.run, n, KEPT), checkpoint_zip(args.run, n, KEPT)):
        if path.is_file():  # the statistics first, as a run writes its checkpoints
            atomic_file.copy_file(path, args.dest / KEPT / path.name)
print(f"{args.dest}: checkpoint at {steps:,} samples, {len(rows)} learning-curve rows, "
      f"{len(kept)} kept checkpoints")
