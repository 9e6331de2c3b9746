"""Figures of one logged run (plain matplotlib on the Agg canvas, numpy; no Drake).

`plot_run` takes the arrays of a `dt-drake simulate --log` file or of an episode log (`evaluate` /
`play`): ``t`` (N,) sample times and any subset of the ports ``robot_state`` (N, 37),
``contact_forces`` (N, 4), ``cpg_state`` (N, 16), ``mu`` / ``omega`` / ``x_offset`` (N, 4 each),
``dcm_offset`` (N, 2), plus optionally ``gaps`` (k, 2) of (x_start, x_end) and the fall the run's
report found (``fall_time_s`` (1,), ``fall_cause`` (1,)).  ``t`` and ``robot_state`` are
required; a figure whose inputs are missing is skipped and the result says why.  A fall (the
log's own, else `metrics.find_fall` on its base height and ``trunk_contact_force``) is marked on
every figure over time, the time after it greyed: the metrics stop there, and so do the strides.

Figures (PNG files in the output folder):

* ``footfall.png``: stance bars per leg, the FR strides the metrics' classifier cut
  (`dt_drake.analysis.metrics.classify_strides`, the same strides and labels as the report's
  ``gait_per_stride``) with each stride's gait label;
* ``cpg.png``: oscillator amplitudes r, phases theta and phases relative to FR;
* ``drive.png``: the supraspinal drive mu, omega, x_offset per leg;
* ``base.png``: base forward speed and height, the time over each gap shaded (paper Fig. 3d);
* ``contact_forces.png``: normal contact force per leg with the peak-force threshold
  (`a1.PEAK_FORCE_THRESHOLD`, 180 N) (paper Fig. 3e);
* ``dcm_offset.png``: the horizontal DCM offset (Supplementary S.3).
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from dt_drake.core import a1, cpg, robot_state
from dt_drake.analysis import metrics

__all__ = ["PlotResult", "Stride", "plot_run"]

DRIVE_KEYS = ("mu", "omega", "x_offset")
DRIVE_UNITS = {"mu": "mu", "omega": "omega (rad/s)", "x_offset": "x_off (m)"}
LEG_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")  # FR, FL, RR, RL
# Widths decrease and the hind legs are dashed, so legs whose signals coincide (in-phase pairs of a
# gait, equal drives) stay visible as nested lines.
LEG_STYLES = (dict(lw=3.4, ls="-"), dict(lw=2.4, ls="-"), dict(lw=1.6, ls=(0, (5, 2))),
              dict(lw=1.2, ls=(0, (2, 2))))
GAIT_COLORS = {"walk": "#8dd3c7", "trot": "#80b1d3", "pace": "#fdb462", "bound": "#bebada",
               "pronk": "#fb8072", "ambiguous": "#d9d9d9", "other": "#f0f0f0"}
GAP_COLOR = "#9ecae1"
DPI = 110


@dc.dataclass(frozen=True)
class Stride:
    """One whole stride of the reference foot (FR) as drawn: [start, end) s and its gait label."""

    start: float
    end: float
    label: str


@dc.dataclass
class PlotResult:
    """What `plot_run` drew.

    files: the PNGs written, in drawing order; skipped: figure name -> why it was not drawn;
    strides: the footfall figure's strides before the fall (empty when it was skipped);
    gap_intervals: the (t_start, t_end) spans shaded as "base over a gap" (s); fall: (time,
    cause) of the fall marked, or None.
    """

    files: list[Path]
    skipped: dict[str, str]
    strides: list[Stride]
    gap_intervals: list[tuple[float, float]]
    fall: tuple[float, str] | None = None


# --------------------------------------------------------------------------------------------------
# data helpers


def _stride_segments(t: np.ndarray, contact_forces: np.ndarray) -> list[Stride]:
    """FR's whole strides with the labels of `metrics.classify_strides` at the metrics' own contact
    threshold and stride debounce (the report's gait_per_stride is these labels, in order)."""
    contact = np.asarray(contact_forces, dtype=float) > a1.CONTACT_THRESHOLD
    debounce = dict(min_swing=metrics.MIN_SWING_S, min_stance=metrics.MIN_STANCE_S)
    labels = metrics.classify_strides(t, contact, **debounce)
    ref = metrics.touchdowns(t, contact, **debounce)[metrics.REFERENCE_FOOT]
    # classify_strides labels the stride opened by each touchdown but the last, in order.
    return [Stride(float(start), float(end), str(label))
            for (start, label), end in zip(labels, ref[1:])]


def _gap_time_intervals(t: np.ndarray, base_x: np.ndarray,
                       gaps: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Time spans (first, last sample) during which the base x is over a gap [x_start, x_end]."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(base_x, dtype=float)
    over = np.zeros(len(x), dtype=bool)
    for a, b in gaps:
        over |= (x >= a) & (x <= b)
    return [(float(t[a]), float(t[b - 1])) for a, b in _runs_true(over)]


def _runs_true(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last + 1) index pairs of the True runs of a boolean vector."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(d[::2], d[1::2]))


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _width(t: np.ndarray) -> float:
    duration = float(t[-1] - t[0]) if len(t) > 1 else 1.0
    return float(np.clip(1.6 * duration, 8.0, 32.0))


def _shade(ax, intervals, label: str | None = "base over a gap") -> None:
    for k, (a, b) in enumerate(intervals):
        ax.axvspan(a, b, color=GAP_COLOR, alpha=0.45, lw=0, zorder=0,
                   label=label if k == 0 else None)


def _mark_fall(fig: Figure, fall, t_end: float) -> None:
    """A red line at the fall on every axis of `fig`, the unmeasured time after it greyed."""
    if fall is None:
        return
    time, cause = fall
    lines = [ax.axvline(time, color="tab:red", lw=1.6, zorder=5) for ax in fig.axes]
    for ax in fig.axes:
        ax.axvspan(time, max(t_end, time), color="0.85", alpha=0.6, lw=0, zorder=0)
    # Added to the first axis's legend, whatever handles it was drawn with.
    ax, line = fig.axes[0], lines[0]
    old = ax.get_legend()
    handles = list(old.legend_handles) if old else []
    labels = [text.get_text() for text in old.get_texts()] if old else []
    ax.legend(handles + [line], labels + [f"fall ({cause.replace('_', ' ')}) at {time:.2f} s, "
                                          "not measured after"],
              loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)


def _fall_of(logs: Mapping, t: np.ndarray, x: np.ndarray):
    """The fall to mark: the log's recorded one, else the one its own samples show."""
    if "fall_time_s" in logs and np.size(logs["fall_time_s"]):
        cause = np.asarray(logs.get("fall_cause", ["fall"])).ravel()
        return float(np.asarray(logs["fall_time_s"]).ravel()[0]), str(cause[0])
    trunk = logs.get("trunk_contact_force")
    if trunk is not None and np.size(trunk) != len(t):
        trunk = None
    return metrics.find_fall(t, x[:, robot_state.POS][:, 2], trunk)


# --------------------------------------------------------------------------------------------------
# figures


def _footfall(fig: Figure, t, fn, strides: list[Stride], gap_intervals, title: str) -> None:
    ax = fig.add_subplot()
    contact = np.asarray(fn) > a1.CONTACT_THRESHOLD
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.01
    legs = a1.LEG_NAMES
    n = len(legs)
    _shade(ax, gap_intervals)
    for i, leg in enumerate(legs):
        y = n - i  # FR on top
        bars = [(t[a], (t[b - 1] - t[a]) + dt) for a, b in _runs_true(contact[:, i])]
        ax.broken_barh(bars, (y - 0.35, 0.7), facecolors=LEG_COLORS[i], edgecolors="none")
    # the stride row: one band per FR stride, coloured and labelled by its gait
    top = n + 1
    for s in strides:
        ax.broken_barh([(s.start, s.end - s.start)], (top - 0.4, 0.8),
                       facecolors=GAIT_COLORS.get(s.label, "#cccccc"), edgecolors="k", lw=0.5)
        ax.axvline(s.start, color="k", lw=0.4, alpha=0.35, zorder=1)
        narrow = (s.end - s.start) < 0.03 * max(float(t[-1] - t[0]), 1e-9)
        ax.text(0.5 * (s.start + s.end), top, s.label, ha="center", va="center",
                fontsize=7, rotation=90 if narrow else 0)
    if strides:
        ax.axvline(strides[-1].end, color="k", lw=0.4, alpha=0.35, zorder=1)
    ax.set_yticks(range(1, top + 1), [*reversed(legs), "stride"])
    ax.set_ylim(0.4, top + 0.6)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time (s)")
    counts = {}
    for s in strides:
        counts[s.label] = counts.get(s.label, 0) + 1
    summary = ", ".join(f"{k} {v}" for k, v in counts.items()) or "no whole stride"
    ax.set_title(f"{title}footfalls (stance bars) and FR strides: {summary}")
    handles = [Patch(color=GAIT_COLORS.get(k, "#cccccc"), label=k) for k in counts]
    if gap_intervals:
        handles.append(Patch(color=GAP_COLOR, alpha=0.45, label="base over a gap"))
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)


def _wrapped(values: np.ndarray, low: float) -> np.ndarray:
    """Angles wrapped to [low, low + 2 pi), with NaN breaking the line at each wrap."""
    w = np.mod(values - low, 2 * np.pi) + low
    w[1:][np.abs(np.diff(w)) > np.pi] = np.nan
    return w


def _cpg(fig: Figure, t, state, title: str) -> None:
    axes = fig.subplots(3, 1, sharex=True)
    r, theta = state[:, cpg.R], state[:, cpg.THETA]
    # Relative phases wrapped to [-pi/4, 7 pi/4): every library gait's offset (multiples of pi/2)
    # lies inside, away from the wrap.
    low = -np.pi / 4
    for i, leg in enumerate(a1.LEG_NAMES):
        style = dict(color=LEG_COLORS[i], label=leg, **LEG_STYLES[i])
        axes[0].plot(t, r[:, i], **style)
        axes[1].plot(t, _wrapped(theta[:, i], 0.0), **style)
        axes[2].plot(t, _wrapped(theta[:, i] - theta[:, 0], low), **style)
    axes[0].set_ylabel("amplitude r")
    axes[1].set_ylabel("phase theta (rad)")
    axes[1].set_ylim(0, 2 * np.pi)
    axes[2].set_ylabel("theta - theta_FR (rad)")
    axes[2].set_ylim(low, low + 2 * np.pi)
    ticks = [0, np.pi / 2, np.pi, 3 * np.pi / 2]
    names = ["0", "pi/2", "pi", "3pi/2"]
    axes[1].set_yticks(ticks + [2 * np.pi], names + ["2pi"])
    axes[2].set_yticks(ticks, names)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    axes[0].set_title(f"{title}CPG amplitudes and phases (coinciding legs drawn nested)")


def _drive(fig: Figure, t, drive: dict, title: str) -> None:
    axes = np.atleast_1d(fig.subplots(len(drive), 1, sharex=True))
    for ax, (name, values) in zip(axes, drive.items()):
        for i, leg in enumerate(a1.LEG_NAMES):
            ax.step(t, values[:, i], where="post", color=LEG_COLORS[i], label=leg,
                    **LEG_STYLES[i])
        ax.set_ylabel(DRIVE_UNITS[name])
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    axes[0].set_title(f"{title}supraspinal drive ({', '.join(drive)})")


def _base(fig: Figure, t, x, gap_intervals, gaps_known: bool, title: str, measured) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    speed = x[:, robot_state.LIN_VEL][:, 0]
    height = x[:, robot_state.POS][:, 2]
    for ax in axes:
        _shade(ax, gap_intervals)
    axes[0].plot(t, speed, color="k", lw=1, label="forward speed (world x)")
    # The mean over the measured time (before a fall), as the report's.
    tm, xm = t[measured], x[measured]
    duration = float(tm[-1] - tm[0]) if len(tm) > 1 else 0.0
    if duration > 0:
        mean = float(xm[-1, robot_state.POS][0] - xm[0, robot_state.POS][0]) / duration
        axes[0].axhline(mean, color="tab:blue", ls="--", lw=1, label=f"mean {mean:.2f} m/s")
    axes[0].set_ylabel("speed (m/s)")
    axes[1].plot(t, height, color="k", lw=1, label="base height")
    axes[1].axhline(a1.FALL_HEIGHT, color="tab:red", ls=":", lw=1,
                    label=f"fall height {a1.FALL_HEIGHT:.2f} m")
    axes[1].set_ylabel("height (m)")
    for ax in axes:
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    note = ("" if gaps_known else " (no gaps in the log)") if not gap_intervals else \
        f", {len(gap_intervals)} span(s) over a gap shaded"
    axes[0].set_title(f"{title}base forward speed and height{note}")


def _forces(fig: Figure, t, fn, gap_intervals, title: str) -> None:
    axes = fig.subplots(4, 1, sharex=True, sharey=True)
    threshold = a1.PEAK_FORCE_THRESHOLD
    for i, (ax, leg) in enumerate(zip(axes, a1.LEG_NAMES)):
        _shade(ax, gap_intervals, label=None)
        ax.plot(t, fn[:, i], color=LEG_COLORS[i], lw=0.8)
        ax.axhline(threshold, color="tab:red", ls="--", lw=1)
        ax.set_ylabel(f"{leg} (N)")
        ax.text(1.005, 0.5, f"peak {fn[:, i].max():.0f} N", transform=ax.transAxes, fontsize=8,
                va="center")
    axes[0].set_ylim(bottom=0, top=max(1.15 * float(fn.max()), 1.1 * threshold))
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    axes[0].set_title(f"{title}normal contact forces, dashed: {threshold:.0f} N threshold")


def _dcm(fig: Figure, t, offset, title: str) -> None:
    ax = fig.add_subplot()
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(t, offset[:, 0], color="tab:blue", lw=1, label="x")
    ax.plot(t, offset[:, 1], color="tab:orange", lw=1, label="y (lateral)")
    ax.set_ylabel("DCM offset (m)")
    ax.set_xlabel("time (s)")
    ax.set_xlim(t[0], t[-1])
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    mean_y = metrics.mean_abs_dcm_offset_y(offset)
    extra = f", mean |y| {mean_y:.3f} m" if mean_y is not None else ""
    ax.set_title(f"{title}DCM offset (DCM - CoP){extra}")


# --------------------------------------------------------------------------------------------------
# the entry point


def _array(logs: Mapping, key: str, n: int, cols: int) -> tuple[np.ndarray | None, str | None]:
    """logs[key] as an (n, cols) float array, or (None, why not)."""
    if key not in logs:
        return None, f"no {key!r} in the log"
    a = np.asarray(logs[key], dtype=float)
    if a.ndim != 2 or a.shape != (n, cols):
        return None, f"{key!r} has shape {a.shape}, expected ({n}, {cols})"
    return a, None


def plot_run(logs: Mapping[str, np.ndarray], out_dir: str | Path, *,
             gaps: Sequence[tuple[float, float]] | None = None, title: str = "",
             fall: tuple[float, str] | None = None) -> PlotResult:
    """Draw the figures of one logged run into `out_dir` (created if needed) as PNG files.

    `logs` maps key -> array (a loaded .npz works): ``t`` and ``robot_state`` are required,
    ``contact_forces``, ``cpg_state``, ``mu``, ``omega``, ``x_offset``, ``dcm_offset`` are used
    when present.  `gaps` (list of (x_start, x_end), m) shades the time the base is over a gap; when
    None, ``logs["gaps"]`` is used if the log has one.  `title` prefixes every figure's title.
    `fall` (time, cause) is the fall to mark; None: the log's own (see the module docstring).

    Raises ValueError when ``t`` or ``robot_state`` is missing or malformed, OSError when
    `out_dir` cannot be created.
    """
    if "t" not in logs:
        raise ValueError("log has no 't' (sample times)")
    t = np.asarray(logs["t"], dtype=float).ravel()
    if len(t) < 2:
        raise ValueError(f"log has {len(t)} sample(s); need at least 2 to plot")
    x, why = _array(logs, "robot_state", len(t), robot_state.SIZE)
    if x is None:
        raise ValueError(f"log: {why}")
    if gaps is None and "gaps" in logs:
        gaps = np.asarray(logs["gaps"], dtype=float).reshape(-1, 2)
    gaps_known = gaps is not None
    gaps = [(float(a), float(b)) for a, b in (gaps if gaps is not None else [])]
    title = f"{title}: " if title else ""

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    gap_intervals = _gap_time_intervals(t, x[:, robot_state.POS][:, 0], gaps)
    files, skipped, strides = [], {}, []
    fall = fall if fall is not None else _fall_of(logs, t, x)
    measured = t < fall[0] if fall is not None else np.ones(len(t), dtype=bool)

    def save(fig: Figure, name: str) -> None:
        _mark_fall(fig, fall, float(t[-1]))
        path = out / f"{name}.png"
        fig.savefig(path, dpi=DPI)
        files.append(path)

    fn, why_fn = _array(logs, "contact_forces", len(t), 4)
    if fn is not None:
        strides = _stride_segments(t[measured], fn[measured])
        fig = _figure(_width(t), 3.2)
        _footfall(fig, t, fn, strides, gap_intervals, title)
        save(fig, "footfall")
    else:
        skipped["footfall"] = why_fn

    state, why = _array(logs, "cpg_state", len(t), 16)
    if state is not None:
        fig = _figure(_width(t), 7.0)
        _cpg(fig, t, state, title)
        save(fig, "cpg")
    else:
        skipped["cpg"] = why

    drive, reasons = {}, []
    for key in DRIVE_KEYS:
        values, why = _array(logs, key, len(t), 4)
        if values is not None:
            drive[key] = values
        elif key in logs:
            reasons.append(why)
    if not drive and not reasons:
        reasons.append(f"no {', '.join(DRIVE_KEYS)} in the log")
    if drive:
        fig = _figure(_width(t), 2.2 * len(drive) + 0.8)
        _drive(fig, t, drive, title)
        save(fig, "drive")
    else:
        skipped["drive"] = "; ".join(reasons)

    fig = _figure(_width(t), 5.0)
    _base(fig, t, x, gap_intervals, gaps_known, title, measured)
    save(fig, "base")

    if fn is not None:
        fig = _figure(_width(t), 7.0)
        _forces(fig, t, fn, gap_intervals, title)
        save(fig, "contact_forces")
    else:
        skipped["contact_forces"] = why_fn

    offset, why = _array(logs, "dcm_offset", len(t), 2)
    if offset is not None and np.isfinite(offset).all():
        fig = _figure(_width(t), 3.2)
        _dcm(fig, t, offset, title)
        save(fig, "dcm_offset")
    else:
        skipped["dcm_offset"] = why or "'dcm_offset' has non-finite values"

    return PlotResult(files, skipped, strides, gap_intervals, fall)
