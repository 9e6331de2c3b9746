"""Training under sudden death: `dt-drake train` SIGKILLed (its process group) at random instants,
inside a checkpoint, statistics and learning-curve write, and resumed each time: the run folder
is never torn, each sitting continues from the last complete checkpoint, and the finished run's
learning curve and TensorBoard scalars have every rollout once.  Also training/snapshot_run.py
and evaluate's --json writer killed inside their writes."""

import csv
import os
import pickle
import random
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import yaml

from dt_drake.core.atomic_file import PARTIAL_SUFFIX, PAUSE_ENV
from dt_drake.core.run_folder import latest_checkpoint
from dt_drake.training.train import COLUMNS
from tests.conftest import REPO

CONFIG = REPO / "training" / "configs" / "flat_trot.yaml"
BATCH = 128
TOTAL = 10 * BATCH
TINY = ["n_envs=1", f"ppo.batch_size={BATCH}", "ppo.minibatch_size=64", "ppo.n_epochs=1",
        "ppo.hidden_layers=[16, 16]"]
# Chain "samples" checkpoints by samples; chain "clock" only by the wall clock
# (checkpoint_minutes); both at every rollout end here.
CHAINS = {"samples": [f"checkpoint_every={BATCH}", "checkpoint_minutes=0"],
          "clock": ["checkpoint_every=1000000", "checkpoint_minutes=0.001"]}
PAUSE_S = 3.0  # a paused write, long enough for the poll below to see it
# Five kills per chain: (when, the write to pause and die in).  "start-up": U(0.5, 4) s after
# the start; "training": U(0, 1.5) s after the sitting's first learning-curve row (so every
# sitting trains a little); "write" / "append": inside that write, once the sitting trains.
KILLS = {
    "samples": [("start-up", None), ("write", "ppo_*_steps.zip"), ("training", None),
                ("append", "learning_curve.csv"), ("training", None)],
    "clock": [("training", None), ("append", "learning_curve.csv"), ("training", None),
              ("write", "ppo_vecnormalize_*_steps.pkl"), ("write", "ppo_*_steps.zip")],
}
STARTED = re.compile(r"to [\d,]+ samples \(([\d,]+) to go")


def train_command(root: Path, chain: str, resume: bool) -> list[str]:
    sets = [a for s in TINY + CHAINS[chain] for a in ("--set", s)]
    return [sys.executable, "-m", "dt_drake.cli", "train", str(CONFIG), "--run-root", str(root),
            "--run-name", chain, "--total-timesteps", str(TOTAL), "--no-progress", *sets,
            *(["--resume"] if resume else [])]


class Sitting:
    """One `dt-drake train` in its own process group, killed when its trigger fires."""

    def __init__(self, root: Path, chain: str, k: int, trigger, pause: str | None):
        self.run, self.trigger, self.pause = root / chain, trigger, pause
        self.checkpoint = latest_checkpoint(self.run) if self.run.exists() else None
        self.partials = sorted(self.run.rglob(f".*{PARTIAL_SUFFIX}")) if self.run.exists() else []
        self.curve = self.run / "learning_curve.csv"
        # The header and the rows up to the checkpoint: the curve the sitting starts from.
        self.rows = 1 + (self.checkpoint[2] // BATCH if self.checkpoint else 0)
        self.log = root / f"{chain}_{k}.log"
        env = dict(os.environ)
        if pause:
            env[PAUSE_ENV] = f"{pause}:{PAUSE_S}"
        with self.log.open("w") as sink:  # a file, not a pipe: nobody must read for it to run
            self.proc = subprocess.Popen(train_command(root, chain, resume=k > 0), stdout=sink,
                                         stderr=subprocess.STDOUT, start_new_session=True,
                                         cwd=REPO, env=env)
        self.spawned = time.monotonic()
        self.started = self.trained = self.killed_at = None

    def output(self) -> str:
        return self.log.read_text()

    def curve_rows(self) -> int:
        return len(self.curve.read_text().splitlines()) if self.curve.exists() else 0

    def poll(self) -> bool:
        """Kill when due; True once the process has ended."""
        if self.proc.poll() is not None:
            return True
        if self.started is None and STARTED.search(self.output()):
            self.started = time.monotonic()
        if self.trained is None and self.started is not None and self.curve_rows() > self.rows:
            self.trained = time.monotonic()
        when, arg = self.trigger
        now = time.monotonic()
        if when == "never":
            return False
        if when == "start-up":
            due = now - self.spawned >= arg
        elif when == "training":
            due = self.trained is not None and now - self.trained >= arg
        else:  # inside the paused write of `pause` (an append: after the sitting has started)
            partials = self.run.rglob(f".{self.pause}*{PARTIAL_SUFFIX}")
            due = self.started is not None and any(partials)
        if due:
            self.killed_at = when
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            return True
        return False


def check_run_folder(run: Path) -> None:
    """Every file of the run (but a killed writer's partial ones and TensorBoard's own) whole."""
    for path in run.rglob("*"):
        if path.is_dir() or path.name.endswith(PARTIAL_SUFFIX) or "tfevents" in path.name:
            continue
        if path.suffix == ".zip":
            with zipfile.ZipFile(path) as z:
                assert z.testzip() is None and "policy.pth" in z.namelist(), path
        elif path.suffix == ".pkl":
            with path.open("rb") as f:
                assert pickle.load(f).obs_rms.mean.shape, path
        elif path.suffix == ".yaml":
            assert isinstance(yaml.safe_load(path.read_text()), dict), path
        elif path.suffix == ".csv":
            steps = curve_steps(path)
            assert steps == sorted(set(steps)) and all(s % BATCH == 0 for s in steps), path
    found = latest_checkpoint(run) if (run / "checkpoints").is_dir() else None
    if found:
        assert found[1] is not None, f"{found[0]} without its statistics"


def curve_steps(path: Path) -> list[int]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == COLUMNS and all(len(r) == len(COLUMNS) for r in rows), path
    return [int(r[0]) for r in rows[1:]]


def tensorboard_steps(run: Path) -> list[int]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    newest = max((run / "tb").iterdir(), key=lambda d: int(d.name.split("_")[-1]))
    events = EventAccumulator(str(newest))
    events.Reload()
    return [e.step for e in events.Scalars("dt_drake/samples_per_s")]


def test_training_killed_ten_times_resumes_each_time_and_loses_nothing_on_disk(tmp_path):
    rng = random.Random(38)
    trials = []
    for k in range(len(KILLS["samples"]) + 1):
        sittings = {}
        for chain, kills in KILLS.items():
            if k < len(kills):
                when, pause = kills[k]
                arg = rng.uniform(0.5, 4.0) if when == "start-up" else rng.uniform(0.0, 1.5)
                trigger = (when, arg if pause is None else pause)
            else:
                trigger, pause = ("never", None), None  # the last sitting finishes the run
            sittings[chain] = Sitting(tmp_path, chain, k, trigger, pause)
        deadline = time.monotonic() + 300
        while not all(s.poll() for s in sittings.values()):
            assert time.monotonic() < deadline, {c: s.output() for c, s in sittings.items()}
            time.sleep(0.01)
        for chain, s in sittings.items():
            out = s.output()
            assert "Traceback" not in out, out
            if s.killed_at is None:
                assert s.proc.returncode == 0, out
            check_run_folder(s.run)
            if k > 0 and (s.started or s.killed_at is None):
                # It went on from the newest complete checkpoint the kill before left, or
                # afresh when there was none, and swept the partial files that kill left.
                go = int(STARTED.search(out).group(1).replace(",", ""))
                if s.checkpoint is None:
                    assert "no checkpoint" in out and "starting the run afresh" in out, out
                    assert go == TOTAL
                else:
                    assert go == TOTAL - s.checkpoint[2], out
                for partial in s.partials:
                    assert f"removed {partial.name}" in out and not partial.exists()
            trials.append((chain, s.killed_at, s.checkpoint[2] if s.checkpoint else 0))
    kills = [t for t in trials if t[1] is not None]
    print("\n".join(f"{c}: killed in {w}, resumed from {n} samples" for c, w, n in trials))
    assert len(kills) == 10
    assert {w for _, w, _ in kills} == {"start-up", "training", "write", "append"}
    for chain in KILLS:
        run = tmp_path / chain
        every = list(range(BATCH, TOTAL + 1, BATCH))
        # One curve: in the last sitting every rollout once; TensorBoard the same steps.
        assert curve_steps(run / "learning_curve.csv") == every
        assert tensorboard_steps(run) == every
        assert latest_checkpoint(run)[2] == TOTAL
    check_snapshot_killed_in_its_policy_write(tmp_path / "samples", tmp_path / "snapshot")


def kill_inside_write(cmd, folder: Path, target: str) -> None:
    """Run `cmd` with the write of `target` paused, and SIGKILL it inside that write."""
    env = {**os.environ, PAUSE_ENV: f"{target}:{PAUSE_S}"}
    proc = subprocess.Popen(cmd, start_new_session=True, cwd=REPO, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not any(folder.glob(f".{target}*{PARTIAL_SUFFIX}")):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def check_snapshot_killed_in_its_policy_write(run: Path, dest: Path) -> None:
    old = b"the previous snapshot\n"
    dest.mkdir()
    (dest / "policy.zip").write_bytes(old)
    kill_inside_write([sys.executable, str(REPO / "training" / "snapshot_run.py"), str(run),
                       str(dest)], dest, "policy.zip")
    assert (dest / "policy.zip").read_bytes() == old


def test_evaluate_json_killed_in_its_write_leaves_the_old_file(tmp_path):
    old = b'{"the previous": "evaluation"}\n'
    dest = tmp_path / "eval.json"
    dest.write_bytes(old)
    kill_inside_write([sys.executable, "-c", "from dt_drake.training.evaluate import write_json; "
                       f"write_json({str(dest)!r}, {{'episodes': list(range(100000))}})"],
                      tmp_path, "eval.json")
    assert dest.read_bytes() == old
