"""Shared fixtures: scenarios built in code (tests never depend on the shell's working directory).
"""

import importlib.util
from pathlib import Path

import pytest

from dt_drake.core.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"

# Trot phases (0, pi, pi, 0) have sin(theta) = 0, so with r ~ 0 and omega = 0 every foot target
# sits still at (x_off, side l1, -h): the robot stands.
STANDING = ["cpg.gait=trot", "cpg.initial_amplitude_max=0.0", "drive.mu=[1e-6,1e-6,1e-6,1e-6]",
            "drive.omega_swing=[0,0,0,0]", "drive.omega_stance=[0,0,0,0]", "terrain.kind=flat"]


@pytest.fixture
def standing_scenario():
    return load_scenario(None, STANDING + ["duration=1.0"])


def scenario_file(name: str) -> Path:
    return DIAGRAMS / name


def training_script(relative: str):
    """A script under training/ (e.g. "assist_probe.py"), imported as a module so its functions
    can be tested; scripts keep their command line under `if __name__ == "__main__"`."""
    path = REPO / "training" / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_index() -> dict[str, dict[str, str]]:
    """The rows of training/runs/INDEX.md's tables, {run: {column: cell}}: the record of every
    training run, kept or removed from the tree (a removed run's figures live only there)."""
    rows, header = {}, None
    for line in (REPO / "training" / "runs" / "INDEX.md").read_text().splitlines():
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
        elif not set("".join(cells)) <= set("-: "):
            rows[cells[0].strip("`")] = dict(zip(header, cells))
    return rows
