"""Files replaced whole: a process killed (or a machine lost) while writing leaves the old file or
the new one, never a torn one.

The new content goes to a hidden temporary file beside the target (`.NAME.PID.partial`, which no
reader's name pattern matches), is flushed to disk, and is renamed over the target (an atomic
step on POSIX file systems); the folder is flushed too, so the rename survives a power loss.
A writer killed before the rename leaves its temporary file behind: `remove_partials` sweeps
them.  Plain Python, no project imports.

Test hook: with `DT_DRAKE_PAUSE_BEFORE_RENAME=GLOB:SECONDS` in the environment, a write whose
target name matches GLOB sleeps that long between writing the temporary file and renaming it,
so a test can kill the process in the middle of that write.
"""

from __future__ import annotations

import contextlib
import fnmatch
import os
import time
from pathlib import Path

PARTIAL_SUFFIX = ".partial"
PAUSE_ENV = "DT_DRAKE_PAUSE_BEFORE_RENAME"


def partial_path(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}{PARTIAL_SUFFIX}")


def _pause_for(name: str) -> None:
    spec = os.environ.get(PAUSE_ENV)
    if spec:
        pattern, _, seconds = spec.rpartition(":")
        if fnmatch.fnmatch(name, pattern):
            time.sleep(float(seconds))


def _fsync_folder(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def replacing(path, mode: str = "w", **open_kwargs):
    """`with replacing(path) as f: f.write(...)`: `f` is a temporary file beside `path`; a clean
    exit renames it over `path`, an exception removes it and leaves `path` as it was."""
    path = Path(path)
    tmp = partial_path(path)
    try:
        with open(tmp, mode, **open_kwargs) as f:
            yield f
            f.flush()
            _pause_for(path.name)
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_folder(path.parent)


def write_text(path, text: str) -> None:
    with replacing(path, "w") as f:
        f.write(text)


def copy_file(source, dest) -> None:
    """Copy `source`'s bytes to `dest`, replacing it whole."""
    with open(source, "rb") as src, replacing(dest, "wb") as f:
        while chunk := src.read(1 << 20):
            f.write(chunk)


def remove_partials(folder) -> list[Path]:
    """Delete the temporary files that killed writers left in `folder` (not below it)."""
    found = sorted(Path(folder).glob(f".*{PARTIAL_SUFFIX}"))
    for path in found:
        path.unlink(missing_ok=True)
    return found
