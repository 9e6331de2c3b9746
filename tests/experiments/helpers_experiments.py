"""Shared checks of the experiment tests: run a command timed, read a PNG back."""

import json
import time
from pathlib import Path

import numpy as np

from dt_drake.cli import main

# Acceptance: every `dt-drake experiment NAME --quick` finishes in under a minute.
QUICK_LIMIT_S = 60.0


def run_quick(name: str, out: Path, *extra: str) -> tuple[dict, float]:
    """`dt-drake experiment NAME --quick --out OUT ...`: (results.json, wall seconds)."""
    start = time.perf_counter()
    assert main(["experiment", name, "--quick", "--out", str(out), *extra]) == 0
    wall = time.perf_counter() - start
    assert wall < QUICK_LIMIT_S, f"{name} --quick took {wall:.1f} s"
    for f in ("results.json", "results.md"):
        assert (out / f).is_file(), f
    return json.loads((out / "results.json").read_text()), wall


def assert_png(path: Path) -> np.ndarray:
    """A readable PNG with something drawn on it (not one flat colour)."""
    from matplotlib.image import imread

    assert path.is_file(), path
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300, image.shape
    assert float(np.ptp(image[..., :3])) > 0.5, f"{path} looks blank"
    return image
