"""The package works installed, not only from its checkout (issue 35): built and installed
non-editable into a temporary folder without network (no index, no build isolation, no
dependencies: this interpreter has them), then run from another folder, importing that copy.

`pytest -m install` selects it; it runs in the normal suite (about a minute here: the build,
then `dt-drake experiment table1 --quick`).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.install

# Not part of a build: the training record (tens of MB), the documents and the tests.
LEFT_OUT = ("training/runs/", "docs/", "tests/")

# Every data file the experiments read by default, as a repository path: the wheel ships each.
SHIPPED = """
import json
from dt_drake.experiments import common, data, transition
from dt_drake.experiments.registry import MODULES
from dt_drake.experiments.tables import SweepTable

names = [common.GAP_POLICY, *common.FLAT_POLICIES.values(), common.GAP_TRAIN_CONFIG,
         common.HARDWARE_SCENARIO,
         *(f"{transition.CONFIGS}/gap_premise_{k}.yaml" for k in ("none", "trot")),
         *(f"{common.SWEEPS}/{m.TABLE.module}.yaml" for m in MODULES
           if isinstance(getattr(m, "TABLE", None), SweepTable))]
print(json.dumps({"package": __import__("dt_drake").__file__, "root": str(data.package_root()),
                  "files": {n: str(data.path(n)) for n in names}}))
"""


def _checkout_files() -> list[str]:
    """The files a fresh clone has (git's tracked and untracked-but-not-ignored ones)."""
    listed = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard"], capture_output=True, check=True).stdout
    return [f for f in listed.decode().split("\0")
            if f and not f.startswith(LEFT_OUT) and (REPO / f).is_file()]


def _can_build() -> str | None:
    """Why this interpreter cannot build a wheel offline, or None."""
    import importlib.metadata as md
    import importlib.util

    if importlib.util.find_spec("setuptools") is None:
        return "setuptools is not installed"
    major, minor = (int(x) for x in md.version("setuptools").split(".")[:2])
    if (major, minor) < (70, 1) and importlib.util.find_spec("wheel") is None:
        return "setuptools < 70.1 needs the wheel package (pip install -e '.[dev]')"
    return None


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(site folder with the installed package, environment that imports it first)."""
    why = _can_build()
    if why:
        pytest.skip(f"cannot build the package offline: {why}")
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout: which files a clone has is unknown")
    root = tmp_path_factory.mktemp("install")
    source, site = root / "source", root / "site"
    for name in _checkout_files():
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / name, source / name)
    env = {**os.environ, "PIP_CONFIG_FILE": os.devnull, "PIP_NO_INDEX": "1",
           "PIP_DISABLE_PIP_VERSION_CHECK": "1", "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps",
                           "--no-build-isolation", "--no-index", "--target", str(site),
                           str(source)], capture_output=True, text=True, env=env, cwd=root)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    # The editable install's finder comes after sys.path's entries: PYTHONPATH wins.
    env["PYTHONPATH"] = str(site)
    return site, env


def test_the_installed_package_ships_its_data(installed, tmp_path):
    site, env = installed
    done = subprocess.run([sys.executable, "-c", SHIPPED], capture_output=True, text=True,
                          env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert Path(found["package"]).is_relative_to(site)
    assert Path(found["root"]) == site / "dt_drake" / "data"
    for name, path in found["files"].items():
        assert Path(path) == site / "dt_drake" / "data" / name and Path(path).exists(), name
    policy = site / "dt_drake" / "data" / "models" / "policies" / "gap_crossing"
    assert sorted(p.name for p in policy.iterdir()) == [
        "README.md", "env.yaml", "policy.zip", "train.yaml", "vecnormalize.pkl"]
    assert not (site / "dt_drake" / "data" / "training" / "runs").exists()
    assert (site / "dt_drake" / "models" / "a1" / "a1.urdf").is_file()


def test_table1_quick_runs_from_the_installed_package(installed, tmp_path):
    site, env = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    done = subprocess.run([str(site / "bin" / "dt-drake"), "experiment", "table1", "--quick",
                           "--out", "out/e"], capture_output=True, text=True, env=env, cwd=work,
                          timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    out = work / "out" / "e"
    assert sorted(p.name for p in out.iterdir()) == ["results.json", "results.md", "table1.png"]
    result = json.loads((out / "results.json").read_text())
    assert result["stand_in_label"] == "STAND-IN (untrained)" and result["episodes"] == 2
    assert result["episodes_with_split"] >= 1  # the stand-in reaches the gaps: Table 1 has rows
    assert done.stdout.startswith("STAND-IN (untrained): table1: ")
    assert "-> out/e/results.md, out/e/results.json" in done.stdout
    assert (out / "table1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
