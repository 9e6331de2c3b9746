"""Plot a run's learning curve (mean episode return and forward speed per PPO rollout).

    python training/plot_learning_curve.py runs/flat_trot_400k docs/flat_trot_learning_curve.png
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
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
top.plot(steps, [float(r["mean_return"]) for r in rows])
top.set_ylabel("mean episode return")
bottom.plot(steps, [float(r["mean_forward_speed_mps"]) for r in rows], color="tab:orange")
bottom.set_ylabel("mean forward speed (m/s)")
bottom.set_xlabel("environment steps")
top.set_title(f"PPO learning curve: {args.run.name}")
fig.tight_layout()
fig.savefig(args.png, dpi=100)
print(f"wrote {args.png} ({len(rows)} rollouts, up to {steps[-1] if steps else 0} steps)")
