"""Sweep run folders for the experiment tables: `<variant>_seed<k>/eval.json` (and env.yaml).

Only reads: a table never trains or evaluates.  A run folder without eval.json is "incomplete"; a
case with no finished run is "missing" and has no numbers (never invented).
"""

import dataclasses as dc
import json
import math
import re
from pathlib import Path

import numpy as np

from dt_drake.core import run_folder as rf

RUN_NAME = re.compile(r"^(?P<variant>.+)_seed(?P<seed>\d+)$")

# Per-run numbers taken from eval.json's summary (means over its episodes): our name -> the
# summary keys that hold it, first found wins (the mean force above 180 N has had two names).
METRICS = {key: (key,) for key in (
    "success_rate", "cot", "peak_force_n", "mean_abs_dcm_offset_y", "mean_angular_velocity",
    "cv_stride_duration", "cv_stride_length", "mean_forward_speed_mps", "episode_return")}
METRICS["force_excess_n"] = ("mean_force_excess_n", "peak_force_excess_n")


@dc.dataclass
class Run:
    variant: str
    seed: int
    path: Path
    eval: dict | None  # eval.json, None when the run has not finished
    env: dict | None  # env.yaml as plain YAML, None when absent

    @property
    def finished(self) -> bool:
        return self.eval is not None

    def metric(self, name: str):
        """A finite number from eval.json's summary (METRICS names), or None."""
        summary = (self.eval or {}).get("summary", {})
        for key in METRICS.get(name, (name,)):
            value = summary.get(key)
            if isinstance(value, dict):
                value = value.get("mean")
            if (isinstance(value, (int, float)) and not isinstance(value, bool)
                    and math.isfinite(value)):
                return float(value)
        return None


def scan(runs_dir) -> list[Run]:
    """Every `<variant>_seed<k>` folder of runs_dir (sorted by name)."""
    import yaml

    runs = []
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        return runs
    for path in sorted(p for p in runs_dir.iterdir() if p.is_dir()):
        match = RUN_NAME.match(path.name)
        if not match:
            continue
        ev = env = None
        if (path / rf.EVALUATION).is_file():
            ev = json.loads((path / rf.EVALUATION).read_text())
        if (path / rf.ENV_CONFIG).is_file():
            try:
                env = yaml.safe_load((path / rf.ENV_CONFIG).read_text())
            except yaml.YAMLError:
                env = None
        runs.append(Run(match["variant"], int(match["seed"]), path, ev, env))
    return runs


def stat(values) -> dict | None:
    """{"mean", "std", "n"} of the numbers among values (None entries dropped), or None."""
    values = [v for v in values if v is not None]
    if not values:
        return None
    return {"mean": float(np.mean(values)), "std": float(np.std(values)), "n": len(values)}


def case_entry(runs: list[Run]) -> dict:
    """A case's numbers over its finished runs (one per seed): each metric's mean / std over the
    seeds, the gaps summed over every episode, and what was read."""
    done = [r for r in runs if r.finished]
    entry = {"seeds": sorted(r.seed for r in done), "runs": [str(r.path) for r in done],
             "incomplete": [str(r.path) for r in runs if not r.finished]}
    if not done:
        entry["status"] = "missing"
        return entry
    entry["status"] = "present"
    for key in METRICS:
        entry[key] = stat(r.metric(key) for r in done)
    summaries = [r.eval["summary"] for r in done]
    entry["episodes"] = sum(s.get("episodes") or 0 for s in summaries)
    entry["gaps_crossed"] = sum(s.get("gaps_crossed") or 0 for s in summaries)
    entry["gaps_total"] = sum(s.get("gaps_total") or 0 for s in summaries)
    entry["falls"] = sum(s.get("falls") or 0 for s in summaries)
    entry["physics_step_s"] = sorted({r.eval.get("physics_step_s") for r in done},
                                     key=lambda x: (x is None, x))
    return entry


def env_value(run: Run, dotted: str):
    """A value of the run's env.yaml by dotted path, or None."""
    node = run.env
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def claim(text: str, low: float | None = None, high: float | None = None) -> dict:
    """A statement of the paper's text about a success rate: `text` as printed, and the bounds it
    implies (low == high for an exact number; None where it gives none)."""
    return {"text": text, "min": low, "max": high}


def check_claim(paper: dict | None, ours: dict | None) -> dict:
    """Our mean against a paper claim: delta (ours - paper, exact numbers) and within (bounds)."""
    if not paper or ours is None or (paper["min"] is None and paper["max"] is None):
        return {}
    mean = ours["mean"]
    out = {"within": ((paper["min"] is None or mean >= paper["min"] - 1e-12)
                      and (paper["max"] is None or mean <= paper["max"] + 1e-12))}
    if paper["min"] is not None and paper["min"] == paper["max"]:
        out["delta"] = mean - paper["min"]
    return out


def fmt_stat(s: dict | None, scale: float = 1.0, spec: str = ".2f") -> str:
    if s is None:
        return "–"
    text = format(s["mean"] * scale, spec)
    if s["n"] > 1:
        text += " ± " + format(s["std"] * scale, spec)
    return text


def fmt_bool(value) -> str:
    return {True: "yes", False: "no", None: "cannot tell"}[value]


def write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=2, allow_nan=False, default=str) + "\n")


def figure(width: float, height: float):
    """A matplotlib Figure on the Agg canvas (no pyplot state, no display)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def bar_panel(ax, labels, stats, title: str, ylabel: str, scale: float = 1.0,
              paper=None, color="tab:blue", ylim=None) -> None:
    """Bars of our means (std over seeds as error bars), 'missing' where a case has no run, and
    the paper's numbers as red markers where it states one."""
    x = np.arange(len(labels))
    for i, s in enumerate(stats):
        if s is None:
            ax.text(i, 0, "missing", rotation=90, ha="center", va="bottom", fontsize=7,
                    color="0.4")
            continue
        bars = ax.bar(i, s["mean"] * scale, yerr=s["std"] * scale if s["n"] > 1 else None,
                      color=color, capsize=2)
        ax.bar_label(bars, fmt="%.3g", fontsize=6, padding=2)
    if paper:
        px = [i for i, p in enumerate(paper) if p is not None]
        if px:
            ax.plot(px, [paper[i] * scale for i in px], "rx", markersize=8, mew=2,
                    label="paper (text)")
            ax.legend(fontsize=7, loc="best")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel(ylabel, fontsize=8)


_CASE_PREFIX = re.compile(r"^(\d+)_")


def case_number(variant: str) -> int | None:
    """The leading case number of a variant name ("03_lidar" -> 3), or None."""
    match = _CASE_PREFIX.match(variant)
    return int(match.group(1)) if match else None
