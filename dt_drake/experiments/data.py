"""Where the experiments find the files they read, each named by its path in the repository:
scenario YAMLs (`diagrams/`), training configs and sweeps (`training/configs/`,
`training/sweeps/`), the shipped policies (`models/policies/`) and training runs
(`training/runs/`).

A path is looked up under these roots, the first that holds it wins:

1. the data root given with `dt-drake experiment --data-root DIR` (in Python: `with
   using(DIR):`), a folder laid out like the repository: a checkout, or one holding only
   `models/policies/NAME` or `training/runs/NAME`;
2. the package's own data.  In a source checkout (an editable install) that is the checkout.
   In an installed package it is `dt_drake/data/`, where the wheel puts `diagrams/*.yaml`,
   `training/configs/`, `training/sweeps/` and the loadable files of `models/policies/*/` at
   the same relative paths (pyproject.toml's package-data), so the paths inside them (a sweep's
   `base`, a config's `env_config`, a policy's `train.yaml`) still hold.  Training runs do not
   ship: `--data-root` a checkout, or name them (`--runs`).

A file no root holds is a ConfigError naming the path and the roots searched.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from dt_drake.core.config import ConfigError

_PACKAGE = Path(__file__).resolve().parents[1]  # dt_drake/
INSTALLED = _PACKAGE / "data"
_CHECKOUT = _PACKAGE.parent

_given: Path | None = None  # --data-root, while a `using` block runs


def package_root() -> Path:
    """The package's data root: dt_drake/data/ in an installed package, else the source checkout
    the package is imported from (its pyproject.toml beside dt_drake/)."""
    if INSTALLED.is_dir() or not (_CHECKOUT / "pyproject.toml").is_file():
        return INSTALLED
    return _CHECKOUT


def roots() -> list[Path]:
    """The roots searched, in order."""
    return ([_given] if _given is not None else []) + [package_root()]


@contextlib.contextmanager
def using(root):
    """Within the block, look paths up under `root` first (None: the package's data only)."""
    global _given
    if root is not None and not Path(root).is_dir():
        raise ConfigError(f"--data-root: no such folder: {root}")
    before, _given = _given, (Path(root).resolve() if root is not None else None)
    try:
        yield
    finally:
        _given = before


def path(relative) -> Path:
    """The file or folder `relative` (a repository path such as "diagrams/gaps_hardware.yaml")
    under the first root that holds it; when none does, where the package's data would."""
    for root in roots():
        if (root / relative).exists():
            return root / relative
    return package_root() / relative


def require(relative, what: str) -> Path:
    """path(relative), or a ConfigError (`what`: the option or experiment asking) when no root
    holds it."""
    found = path(relative)
    if not found.exists():
        raise ConfigError(f"{what}: {relative} not found under {' or '.join(map(str, roots()))} "
                          "(--data-root DIR: a folder that holds it, e.g. a checkout of the "
                          "repository)")
    return found


def rel(p) -> str:
    """`p` relative to the root holding it (for reports), else as given."""
    p = Path(p)
    for root in roots():
        try:
            return str(p.resolve().relative_to(root.resolve()))
        except ValueError:
            continue
    return str(p)
