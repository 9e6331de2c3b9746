"""Shared checks of the experiment tests: run a --quick command, read a PNG back.  Its wall time
is printed, not asserted: speed is measured by benchmarks, never by timed tests (a loaded host
runs cot-speed --quick in 77-200 s, a quiet one in under 60 s)."""

import contextlib
import io
import json
import time
from pathlib import Path
from unittest import mock

import numpy as np
from matplotlib.figure import Figure

from dt_drake.cli import main


def run_quick(name: str, out: Path, *extra: str) -> tuple[dict, float]:
    """`dt-drake experiment NAME --quick --out OUT ...`: (results.json, wall seconds).

    A --quick run is a stand-in and says so: results.json's stand_in, the label in front of
    every line it prints about a figure and in every figure's titles (each savefig is seen)."""
    titles, printed = [], io.StringIO()
    savefig = Figure.savefig

    def seen(fig, path, *args, **kwargs):
        titles.append((str(path), [fig.get_suptitle(), *(ax.get_title() for ax in fig.axes)]))
        return savefig(fig, path, *args, **kwargs)

    start = time.perf_counter()
    with mock.patch.object(Figure, "savefig", seen), contextlib.redirect_stdout(printed):
        assert main(["experiment", name, "--quick", "--out", str(out), *extra]) == 0
    wall = time.perf_counter() - start
    print(printed.getvalue(), end="")
    for f in ("results.json", "results.md"):
        assert (out / f).is_file(), f
    result = json.loads((out / "results.json").read_text())
    label = result["stand_in_label"]
    assert result["stand_in"] is True and label.startswith("STAND-IN (")
    lines = [line for line in printed.getvalue().splitlines() if not line.startswith("-> ")]
    assert lines and all(line.startswith(f"{label}: ") for line in lines), lines
    assert titles and all(any(label in text for text in texts) for _, texts in titles), titles
    return result, wall


def assert_png(path: Path) -> np.ndarray:
    """A readable PNG with something drawn on it (not one flat colour)."""
    from matplotlib.image import imread

    assert path.is_file(), path
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300, image.shape
    assert float(np.ptp(image[..., :3])) > 0.5, f"{path} looks blank"
    return image
