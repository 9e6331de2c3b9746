"""`dt-drake plot LOG.npz [--out DIR]`: the figures of a logged run (dt_drake.analysis.plots).

LOG is a `dt-drake simulate --log` file or an episode log of `evaluate` / `play` (same key names).
Bad input (a missing or unreadable file, a log without `t` or `robot_state`, an output folder that
cannot be created) stops with `error: ...` and exit status 2 before anything is drawn.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from dt_drake.core.config import ConfigError


def load_log(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of an .npz log, checked for what every figure needs (`t`, `robot_state`)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"log file not found: {path}")
    unreadable = (zipfile.BadZipFile, ValueError, OSError, EOFError)
    try:
        data = np.load(path, allow_pickle=False)
    except unreadable as e:
        raise ConfigError(f"{path}: not a readable .npz log ({_why(e)})") from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ConfigError(f"{path}: a single array, not an .npz archive of named arrays")
    try:
        with data:
            logs = {k: data[k] for k in data.files}
    except unreadable as e:
        raise ConfigError(f"{path}: not a readable .npz log ({_why(e)})") from None
    for key in ("t", "robot_state"):
        if key not in logs:
            raise ConfigError(f"{path}: no '{key}' array in the log (keys: "
                              f"{', '.join(sorted(logs)) or 'none'})")
    return logs


def _why(error: Exception) -> str:
    """numpy's reason, except its advice to load pickled data unsafely: a log never holds any,
    so a file that numpy takes for a pickle is simply not one."""
    if "pickle" in str(error):
        return "neither an .npz archive nor a .npy array"
    return str(error)


def prepare_out_dir(path: str | Path) -> Path:
    """Create the figures' folder (and its parents); ConfigError when that is not possible."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create output folder {path}: {e.strerror or e}") from None
    return path


def write_plots(logs, out_dir, *, gaps=None, title: str = "", fall=None):
    """plots.plot_run, printing the files written and the figures skipped (and why)."""
    from dt_drake.analysis.plots import plot_run

    try:
        result = plot_run(logs, prepare_out_dir(out_dir), gaps=gaps, title=title, fall=fall)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    names = ", ".join(p.name for p in result.files)
    print(f"wrote {len(result.files)} figure(s) to {out_dir}: {names}")
    for name, why in result.skipped.items():
        print(f"skipped {name}: {why}")
    return result


def cmd_plot(args) -> int:
    logs = load_log(args.log)
    log = Path(args.log)
    out = args.out if args.out is not None else log.with_name(log.stem + "_plots")
    write_plots(logs, out, title=log.name)
    return 0


def register(sub) -> None:
    p = sub.add_parser("plot", help="figures of a logged run (.npz of simulate --log or evaluate)")
    p.add_argument("log", help="the .npz log (dt-drake simulate --log, evaluate --log)")
    p.add_argument("--out", help="folder for the PNG figures (default: LOG's name + _plots, "
                   "beside it)")
    p.set_defaults(func=cmd_plot)
