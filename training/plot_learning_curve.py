"""Plot a run's learning curve: mean episode return, forward speed and, on gap terrains, the
fraction of gaps crossed (with the gap-width curriculum's level) per PPO rollout.

    python training/plot_learning_curve.py models/policies/flat_trot models/policies/flat_trot/learning_curve.png
"""

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("run", type=Path, help="run folder with learning_curve.csv")
parser.add_argument("png", type=Path, help="image to write")
args = parser.parse_args()

with open(args.run / "learning_curve.csv") as f:
    rows = [r for r in csv.DictReader(f) if r["mean_forward_speed_mps"]]
steps = [int(r["timesteps"]) for r in rows]
gaps = [r for r in rows if r.get("gap_success")]
fig, axes = plt.subplots(3 if gaps else 2, 1, sharex=True, figsize=(7, 7 if gaps else 5))
axes[0].plot(steps, [float(r["mean_return"]) for r in rows])
axes[0].set_ylabel("mean episode return")
axes[1].plot(steps, [float(r["mean_forward_speed_mps"]) for r in rows], color="tab:orange")
axes[1].set_ylabel("mean forward speed (m/s)")
if gaps:
    x = [int(r["timesteps"]) for r in gaps]
    axes[2].plot(x, [float(r["gap_success"]) for r in gaps], color="tab:green",
                 label="gaps crossed (fraction)")
    levels = [r for r in gaps if r.get("curriculum_level")]
    if levels:
        twin = axes[2].twinx()
        twin.step([int(r["timesteps"]) for r in levels],
                  [int(r["curriculum_level"]) for r in levels], where="post", color="tab:gray")
        twin.set_ylabel("curriculum level", color="tab:gray")
    axes[2].set_ylim(0, 1)
    axes[2].set_ylabel("gaps crossed")
axes[-1].set_xlabel("environment steps")
axes[0].set_title(f"PPO learning curve: {args.run.name}")
fig.tight_layout()
fig.savefig(args.png, dpi=100)
print(f"wrote {args.png} ({len(rows)} rollouts, up to {steps[-1] if steps else 0} steps)")
