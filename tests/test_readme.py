"""The README's commands work on the checkout: every line of its `bash` code blocks exits 0.

The rules (README.md states them too, under its first code block):

1. Every line of a code block marked `bash` is a command and runs; blocks marked `console`
   (commands that need the robot or multicast LCM, or minutes to hours of training or
   benchmarking), `text` (synopses) or anything else do not run.  A line ending in `\\`
   continues on the next; blank lines and lines starting with `#` are skipped (a trailing
   `# comment` is bash's to ignore).
2. The set-up and the test command are not rerun (CI runs them first, `.ci/run`, and this test
   is part of the latter): an `&&` chain is split at `&&`, its parts that create or activate the
   venv (`python3 -m venv`, `. .venv/bin/activate`, `source .venv/bin/activate`), `pip install`
   or run the tests (`python -m pytest`, `pytest`) are dropped, and the rest runs.
3. `--duration S` runs as `--duration 1`, `--episodes N` (evaluate's) as `--episodes 1 --set
   episode.duration=2`: one episode of 2 s.
4. The commands run in README order, each with `bash -c`, all in one temporary copy of the
   checkout's files (git's tracked and untracked-but-not-ignored files, less the package folder
   `dt_drake/`: the installed package runs them), with this interpreter's bin folder first on
   PATH.  Each must exit 0 within COMMAND_TIMEOUT_S.
5. The `dt-drake` lines of `console` blocks do not run, but the CLI's parser must accept them,
   and a `python -m MODULE` line there must name an importable module.
"""

import importlib.util
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
COMMAND_TIMEOUT_S = 300
SHORT = {"--duration": "1", "--episodes": "1 --set episode.duration=2"}
SETUP_OR_TEST = re.compile(r"^(python3? -m venv\b|\. \.venv/bin/activate$"
                           r"|source \.venv/bin/activate$|pip3? install\b"
                           r"|python3? -m pip install\b|python3? -m pytest\b|pytest\b)")


def code_blocks(text: str) -> list[tuple[str, list[str]]]:
    """[(language, lines)] of the fenced code blocks (fences at the start of a line)."""
    blocks, language, lines = [], None, []
    for line in text.splitlines():
        if line.startswith("```"):
            if language is None:
                language, lines = line[3:].strip() or "-", []
            else:
                blocks.append((language, lines))
                language = None
        elif language is not None:
            lines.append(line)
    return blocks


def commands(lines: list[str]) -> list[str]:
    """The command lines of a block: continuations joined, blanks and comment lines dropped."""
    out, pending = [], None
    for line in lines:
        text = line.strip() if pending is None else f"{pending} {line.strip()}"
        if text.endswith("\\"):
            pending = text[:-1].rstrip()
            continue
        pending = None
        if text and not text.startswith("#"):
            out.append(text)
    return out


def as_tested(command: str) -> str | None:
    """The command as the test runs it (rules 2 and 3), or None when nothing of it is left."""
    parts = [p.strip() for p in command.split("&&")]
    kept = [p for p in parts if p and not SETUP_OR_TEST.match(p)]
    if not kept:
        return None
    line = " && ".join(kept)
    for option, value in SHORT.items():
        line = re.sub(rf"{option}(\s+|=)\S+", f"{option} {value}", line)
    return line


def readme_commands(language: str) -> list[str]:
    return [c for lang, lines in code_blocks(README.read_text()) if lang == language
            for c in commands(lines)]


RUN = [c for c in (as_tested(c) for c in readme_commands("bash")) if c]
CONSOLE = readme_commands("console")


def _id(command: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.=/-]+", "_", command)[:60]


@pytest.fixture(scope="module")
def checkout_copy(tmp_path_factory):
    """A copy of the checkout's files, as a fresh clone has them (rule 4)."""
    root = tmp_path_factory.mktemp("readme_checkout")
    try:
        listed = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z", "--cached", "--others",
                                 "--exclude-standard"], capture_output=True, check=True).stdout
        files = [f for f in listed.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: the tree, less outputs
        skip = {".git", ".venv", "runs", "dt_drake", "__pycache__", "build", "dist"}
        files = [str(p.relative_to(REPO)) for p in REPO.rglob("*")
                 if p.is_file() and not skip & set(p.relative_to(REPO).parts)]
    for name in files:
        source = REPO / name
        if name.startswith("dt_drake/") or not source.is_file():
            continue
        target = root / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source, target)
    return root


def test_the_rules():
    # Rule 2 and 3 on the README's own first block, and the block parsing.
    setup = ('python3 -m venv .venv && . .venv/bin/activate && pip install torch==2.13.0 && '
             'pip install -e ".[dev]" && dt-drake simulate diagrams/flat_trot.yaml --duration 10 '
             '--json flat_trot.json')
    assert as_tested(setup) == ("dt-drake simulate diagrams/flat_trot.yaml --duration 1 "
                                "--json flat_trot.json")
    assert as_tested(". .venv/bin/activate && python -m pytest -q") is None
    assert as_tested("dt-drake evaluate P --episodes=10") == \
        "dt-drake evaluate P --episodes 1 --set episode.duration=2"
    blocks = code_blocks("x\n```bash\na \\\n  b\n# c\n\nd  # e\n```\n```console\nf\n```\n")
    assert [(lang, commands(lines)) for lang, lines in blocks] == [
        ("bash", ["a b", "d  # e"]), ("console", ["f"])]


def test_the_readme_has_its_main_job():
    assert any(c.startswith("dt-drake simulate diagrams/flat_trot.yaml") for c in RUN), RUN


@pytest.mark.parametrize("command", RUN, ids=[f"{i:02d}-{_id(c)}" for i, c in enumerate(RUN)])
def test_bash_command_exits_0(command, checkout_copy):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env.pop("PYTHONPATH", None)
    try:
        done = subprocess.run(["bash", "-c", command], cwd=checkout_copy, env=env,
                              capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"README command ran over {COMMAND_TIMEOUT_S} s: {command}")
    assert done.returncode == 0, (
        f"README command exited {done.returncode}: {command}\n--- stdout\n{done.stdout[-3000:]}"
        f"\n--- stderr\n{done.stderr[-3000:]}")


@pytest.mark.parametrize("command", CONSOLE, ids=[_id(c) for c in CONSOLE])
def test_console_command_is_well_formed(command, checkout_copy, monkeypatch):
    argv = shlex.split(command, comments=True)
    monkeypatch.chdir(checkout_copy)
    if argv[0] == "dt-drake":
        from dt_drake.cli import build_parser

        build_parser().parse_args(argv[1:])  # argparse exits (a test error) on a bad option
    elif argv[:2] in (["python", "-m"], ["python3", "-m"]):
        assert importlib.util.find_spec(argv[2]) is not None, f"no module {argv[2]}: {command}"
    else:
        pytest.fail(f"a console line this test does not know how to check: {command}")
