"""A training run's folder as the experiments read it: the policies it holds (checkpoints, kept
ones, the final policy.zip) and which of them to judge, and its learning curve (wall time, paused
time, the training rollouts beside a judged policy).  Only reads."""

from __future__ import annotations

import csv
import json
import zipfile
from pathlib import Path

import numpy as np

from dt_drake.core import run_folder as rf
from dt_drake.core.config import ConfigError


def policy_samples(path: Path) -> int:
    """A policy zip's sample count: a checkpoint's name, else SB3's num_timesteps inside it."""
    steps = rf.checkpoint_steps(path)
    if steps is not None:
        return steps
    try:
        with zipfile.ZipFile(path) as z:
            return int(json.loads(z.read("data"))["num_timesteps"])
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as e:
        raise ConfigError(f"policy: cannot read the sample count of {path}: {e}") from None


def trained_policies(folder: Path) -> dict[int, Path]:
    """samples -> policy zip of a run folder: its checkpoints, its kept ones (which win a tie:
    they are committed) and its policy.zip (which wins any tie: the end of a sitting is saved as
    a checkpoint too)."""
    found = {rf.checkpoint_steps(p): p for sub in (rf.CHECKPOINTS, rf.KEPT)
             for p in sorted((folder / sub).glob("ppo_*_steps.zip"))}
    found.pop(None, None)
    if (folder / rf.POLICY).is_file():
        found[policy_samples(folder / rf.POLICY)] = folder / rf.POLICY
    return found


def choose(found: dict[int, Path], every: int | None) -> list[tuple[int, Path]]:
    """The newest policy, and with `every` the one nearest each multiple of it (within half of
    it), in sample order."""
    newest = max(found)
    chosen = {newest}
    for k in range(1, (newest // every if every else 0) + 1):
        nearest = min(found, key=lambda s: (abs(s - k * every), s))
        if abs(nearest - k * every) <= every / 2:
            chosen.add(nearest)
    return [(s, found[s]) for s in sorted(chosen)]


# A learning-curve row that took this many times the run's median wall time per sample was
# paused (a stopped process, a suspended machine) for the rest of it.
IDLE_FACTOR = 10.0


def wall_time(folder: Path, samples: int) -> tuple[float | None, float]:
    """The run's training wall time (s) at `samples`, learning_curve.csv's last row at or before
    it (wall_s adds up over resumed sittings), and the idle time in it: what rows slower than
    IDLE_FACTOR x the median wall time per sample spent beyond that median's pace."""
    rows = [r for r in curve_rows(folder / rf.LEARNING_CURVE)
            if r["timesteps"] <= samples and r["wall_s"] is not None]
    if not rows:
        return None, 0.0
    steps = [(b["wall_s"] - a["wall_s"], b["timesteps"] - a["timesteps"])
             for a, b in zip(rows, rows[1:]) if b["timesteps"] > a["timesteps"]]
    pace = float(np.median([dw / ds for dw, ds in steps])) if steps else 0.0
    idle = sum(dw - pace * ds for dw, ds in steps if dw > IDLE_FACTOR * pace * ds)
    return rows[-1]["wall_s"], float(idle)


# The training rollouts beside a judged policy: learning_curve.csv's rows of the last this many
# samples up to it (SB3's 100-episode means, so a window of several rows).
TRAINING_WINDOW = 500_000


def training_window(folder: Path, samples: int) -> dict | None:
    """The mean of the training rollouts' gap success and return over the TRAINING_WINDOW samples
    up to `samples` (None without a learning curve row there)."""
    rows = [r for r in curve_rows(folder / rf.LEARNING_CURVE)
            if samples - TRAINING_WINDOW < r["timesteps"] <= samples]

    def mean(key):
        values = [r[key] for r in rows if r[key] is not None]
        return float(np.mean(values)) if values else None

    return {"window": TRAINING_WINDOW, "samples": [rows[0]["timesteps"], rows[-1]["timesteps"]],
            "gap_success": mean("gap_success"), "mean_return": mean("mean_return")} \
        if rows else None


def curve_rows(path: Path) -> list[dict]:
    if not path.is_file():
        return []

    def number(text):
        try:
            return float(text)
        except (TypeError, ValueError):
            return None

    with open(path, newline="") as f:
        return [{"timesteps": int(row["timesteps"]), **{k: number(row.get(k)) for k in (
            "mean_return", "gap_success", "wall_s")}} for row in csv.DictReader(f)
            if (row.get("timesteps") or "").isdigit()]
