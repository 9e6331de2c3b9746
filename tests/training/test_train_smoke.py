"""A real PPO smoke run (2 envs in 2 processes, the single engine with every training aid), then
the policy in evaluate, simulate and play; the batched engine's run below."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from dt_drake.cli import main
from dt_drake.builders.policy import load_policy
from dt_drake.core.run_folder import latest_checkpoint, policy_files
from dt_drake.training.train import COLUMNS
from tests.conftest import REPO, scenario_file

CONFIG = REPO / "training" / "configs" / "gap_crossing.yaml"
# The single engine (gap_crossing.yaml trains batched), which runs every training aid.
SMOKE = ["engine=single", "total_timesteps=256", "n_envs=2", "ppo.batch_size=128",
         "ppo.minibatch_size=64",
         "ppo.n_epochs=1", "checkpoint_every=128", "keep_every=256",
         "env_overrides=[episode.duration=0.5, scenario.plant_config.time_step=0.005]",
         # Run-up restarts on (a save line the first step passes), so the workers restart too.
         "run_up_restarts.probability=0.5", "run_up_restarts.save_x=[-0.1, -0.1]",
         "random_phase_share=0.5",
         # The coupling assist falls from 1 to 0 over the run: 1 for the first rollout, 0.5 next.
         "coupling_assist.gait=pronk", "coupling_assist.until=256"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    args = ["train", str(CONFIG), "--run-root", str(root), "--run-name", "smoke", "--no-progress"]
    for s in SMOKE:
        args += ["--set", s]
    assert main(args) == 0
    return root / "smoke"


def test_run_folder_has_everything(run_dir):
    for name in ("policy.zip", "vecnormalize.pkl", "train.yaml", "env.yaml"):
        assert (run_dir / name).is_file(), name
    checkpoints = sorted(p.name for p in (run_dir / "checkpoints").glob("ppo_*_steps.zip"))
    assert checkpoints == ["ppo_128_steps.zip", "ppo_256_steps.zip"]
    # keep_every=256: a copy of the 256-sample checkpoint, with its statistics, in kept/ (which
    # a run under training/runs/ commits), found by whatever loads a checkpoint.
    kept = sorted(p.name for p in (run_dir / "kept").iterdir())
    assert kept == ["ppo_256_steps.zip", "ppo_vecnormalize_256_steps.pkl"]
    assert policy_files(run_dir / "kept" / "ppo_256_steps.zip") == (
        run_dir / "kept" / "ppo_256_steps.zip", run_dir / "kept" / "ppo_vecnormalize_256_steps.pkl",
        run_dir)
    assert load_policy(run_dir / "kept" / "ppo_256_steps.zip").act(
        np.zeros(load_policy(run_dir).observation_size)).shape == (12,)
    assert any((run_dir / "tb").rglob("events.out.tfevents.*"))
    rows = _curve(run_dir / "learning_curve.csv")
    assert list(rows[0]) == COLUMNS and len(rows) == 2  # one row per 128-sample rollout
    assert float(rows[-1]["samples_per_s"]) > 0 and float(rows[-1]["wall_s"]) > 0
    assert 0 <= float(rows[-1]["gap_success"]) <= 1 and rows[-1]["curriculum_level"] == "0"
    # The one-epoch update between the two rollouts; unknown before the sitting's first update.
    assert rows[0]["ppo_epochs"] == "" and rows[1]["ppo_epochs"] == "1"
    assert "time_step: 0.005" in (run_dir / "env.yaml").read_text()  # trained at 5 ms
    assert "probability: 0.5" in (run_dir / "train.yaml").read_text()
    assert "random_phase_share: 0.5" in (run_dir / "train.yaml").read_text()
    assert [float(r["coupling_assist"]) for r in rows] == [1.0, 0.5]
    # The record names its env config relative to the run folder, not this machine's checkout.
    assert "env_config: ../../" in (run_dir / "train.yaml").read_text()


def test_numpy_policy_matches_sb3(run_dir):
    from stable_baselines3 import PPO

    policy = load_policy(run_dir)
    model = PPO.load(str(run_dir / "policy.zip"), device="cpu")
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.normal(size=policy.observation_size)
        expected, _ = model.predict(policy.normalize(obs).astype(np.float32), deterministic=True)
        np.testing.assert_allclose(policy.act(obs), expected, atol=1e-5)


def test_rollouts_use_one_torch_thread_and_the_update_the_configured_count(run_dir, tmp_path):
    import collections

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure

    from dt_drake.training.train import LearningCurve

    model = PPO.load(str(run_dir / "policy.zip"), device="cpu")
    model.set_logger(configure(None, []))
    model.ep_info_buffer = collections.deque()
    curve = LearningCurve(tmp_path / "curve.csv", update_threads=2)
    curve.init_callback(model)
    before = torch.get_num_threads()
    try:
        curve.on_rollout_start()
        assert torch.get_num_threads() == 1
        curve.on_rollout_end()
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
        curve.on_training_end()


def test_evaluate_and_simulate_load_the_policy(run_dir, tmp_path):
    out = tmp_path / "eval.json"
    assert main(["evaluate", str(run_dir), "--episodes", "2", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["summary"]["episodes"] == 2
    assert all(e["steps"] >= 1 for e in result["episodes"])
    assert result["summary"]["gaps_total"] == 8  # 2 episodes x 4 gaps
    # Judged at 1 ms unless told otherwise, whatever the training step; the report says both.
    assert (result["physics_step_s"], result["trained_physics_step_s"]) == (0.001, 0.005)
    assert result["seeds"] == [1000, 1001]
    assert all(e["termination_reason"] in ("fall", "trunk_contact", "time_limit")
               for e in result["episodes"])
    report = tmp_path / "sim.json"
    assert main(["simulate", str(scenario_file("gaps_open_loop.yaml")), "--duration", "0.5",
                 "--set", f"policy={run_dir}", "--json", str(report)]) == 0
    sim = json.loads(report.read_text())
    assert sim["duration_s"] == pytest.approx(0.5) and sim["gaps_total"] == 4
    assert sim["physics_step_s"] == 0.001 and sim["gait"] == "none"  # the policy's CPG ran


def test_resume_continues_from_the_last_checkpoint(run_dir):
    root, name = run_dir.parent, run_dir.name
    args = ["train", str(CONFIG), "--run-root", str(root), "--run-name", name, "--no-progress"]
    for s in SMOKE:
        args += ["--set", s.replace("total_timesteps=256", "total_timesteps=384")]
    assert main(args) == 2  # refuses to overwrite a run with checkpoints
    assert main(args + ["--resume"]) == 0
    assert (run_dir / "checkpoints" / "ppo_384_steps.zip").is_file()


def test_play_writes_a_replay(run_dir, tmp_path):
    page = tmp_path / "play.html"
    assert main(["play", str(run_dir), "--html", str(page), "--duration", "0.3"]) == 0
    text = page.read_text()
    assert "meshcat" in text.lower() and len(text) > 100_000


def test_a_run_shorter_than_its_checkpoint_interval_resumes(tmp_path, capsys):
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "short",
            "--no-progress"]
    smoke = [s.replace("checkpoint_every=128", "checkpoint_every=100000") for s in SMOKE]
    first = [a for s in smoke for a in ("--set", s.replace("total_timesteps=256",
                                                            "total_timesteps=100"))]
    assert main(args + first) == 0
    out = capsys.readouterr().out
    # 100 asked, one whole update of 128 trained, and said so.
    assert "to 100 samples" in out and "128 samples trained" in out
    assert (tmp_path / "short" / "checkpoints" / "ppo_128_steps.zip").is_file()
    assert main(args + first) == 2  # a second run into the same folder is refused
    # A sitting stopped between checkpoints leaves rows past the last one: resuming drops them.
    curve = tmp_path / "short" / "learning_curve.csv"
    curve.write_text(curve.read_text() + "200,9,0,0,0,1,1,,0,1\n")
    more = [a for s in smoke for a in ("--set", s)]
    assert main(args + more + ["--resume"]) == 0
    assert "256 samples trained" in capsys.readouterr().out
    steps = [line.split(",")[0] for line in curve.read_text().splitlines()[1:]]
    assert steps == ["128", "256"]


def test_gap_curriculum_promotes_on_success_and_moves_every_worker():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from dt_drake.envs import aids
    from dt_drake.training.config import CurriculumConfig
    from dt_drake.training.train import GapCurriculum, make_env

    settings = CurriculumConfig(gap_widths=[[0.02, 0.04], [0.06, 0.08]], promote_at=0.5, window=4)
    venv = DummyVecEnv([make_env("dt_drake/GapCrossing-v0", "", ["episode.duration=0.1"],
                                 aids=[aids.GapCurriculum(settings)])] * 2)
    curriculum = GapCurriculum(settings)
    curriculum.apply(venv)
    terrains = lambda: [e.unwrapped.config.scenario.terrain for e in venv.envs]  # noqa: E731
    assert all((t.gap_width_min, t.gap_width_max) == (0.02, 0.04) for t in terrains())
    for success in (1.0, 0.0, 0.25, 0.5):  # mean 0.44 < 0.5 over a full window: stays
        curriculum.record(success, venv)
    assert curriculum.level == 0
    curriculum.record(0.5, venv)  # window (0, 0.25, 0.5, 0.5): mean 0.31, stays
    assert curriculum.level == 0
    curriculum.record(1.0, venv)  # (0.25, 0.5, 0.5, 1): mean 0.56 >= 0.5, promoted
    assert curriculum.level == 1 and len(curriculum.recent) == 0
    assert all((t.gap_width_min, t.gap_width_max) == (0.06, 0.08) for t in terrains())
    venv.reset()
    gaps = venv.envs[0].unwrapped.terrain.gaps
    assert all(0.06 <= end - start <= 0.08 for start, end in gaps)
    for _ in range(10):  # the last level is the last
        curriculum.record(1.0, venv)
    assert curriculum.level == 1
    venv.close()


def test_each_worker_trains_on_its_own_terrain_pool():
    from pydrake.common.yaml import yaml_dump_typed

    from dt_drake.core.config import replace_path
    from dt_drake.training.train import make_env, worker_env
    from dt_drake.training.config import load_train_config

    config = load_train_config(CONFIG, ["env_overrides=[episode.duration=0.1, "
                                        "episode.terrain_pool=5, episode.terrain_cache_size=5]"])
    assert worker_env(config, 0) is config.env  # worker 0 trains on the config's own pool
    own = worker_env(config, 2)
    assert own.scenario.terrain.seed == 10 and config.env.scenario.terrain.seed == 0
    # Typed, and only the seed moved: everything else is the config's env.
    assert yaml_dump_typed(replace_path(own, "scenario.terrain.seed", 0)) == \
        yaml_dump_typed(config.env)
    assert worker_env(config, 2, batched=True) is config.env  # the batched engine's own lanes
    env = make_env(config.env_id, own)()
    seeds = {env.reset(seed=k)[1]["terrain_seed"] for k in range(30)}
    env.close()
    assert seeds == set(range(10, 15))  # worker 2 draws seeds 10..14, workers 0 and 1 0..9
    flat = load_train_config(REPO / "training" / "configs" / "flat_trot.yaml")
    assert worker_env(flat, 3) is flat.env


def test_worker_time_steps_cycle_over_the_workers_and_are_checked():
    from dt_drake.core.config import ConfigError
    from dt_drake.training.config import load_train_config
    from dt_drake.training.train import make_env, worker_env

    config = load_train_config(CONFIG, ["worker_time_steps=[0.005, 0.0025]",
                                        "env_overrides=[episode.duration=0.1]"])
    typed = [worker_env(config, w).scenario.plant_config.time_step for w in (0, 1, 2)]
    assert typed == [0.005, 0.0025, 0.005]
    assert config.env.scenario.plant_config.time_step == 0.001  # the config's own, unchanged
    steps = []
    for worker in (0, 1):
        env = make_env(config.env_id, worker_env(config, worker))()
        steps.append(env.unwrapped.config.scenario.plant_config.time_step)
        env.close()
    assert steps == [0.005, 0.0025]
    # The batched engine's blocks take their step too.
    assert worker_env(config, 1, batched=True).scenario.plant_config.time_step == 0.0025
    pooled = load_train_config(CONFIG, ["worker_time_steps=[0.005, 0.0025]",
                                        "env_overrides=[episode.terrain_pool=5]"])
    both = worker_env(pooled, 1)
    assert (both.scenario.terrain.seed, both.scenario.plant_config.time_step) == (5, 0.0025)
    with pytest.raises(ConfigError, match=r"worker_time_steps\[0\]: must divide the 0.01 s control"):
        load_train_config(CONFIG, ["worker_time_steps=[0.003]"])


def test_start_x_range_is_checked_against_the_terrain_before_training(tmp_path, capsys):
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--no-progress",
            "--set", "start_x_range=[0.0, 1.4]"]  # the config's run-up is 1.5 m
    assert main(args) != 0
    assert "must start on the run-up, within [-0.65, 1.15] m" in capsys.readouterr().err
    assert not (tmp_path / "gap_crossing").exists() or \
        not any((tmp_path / "gap_crossing").iterdir())


def test_bad_run_up_restarts_are_refused_before_training(tmp_path, capsys):
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--no-progress",
            "--set", "run_up_restarts.probability=0.5",
            "--set", "run_up_restarts.save_x=[0.5, 1.4]",
            "--set", "run_up_restarts.confirm_steps=-1"]
    assert main(args) != 0
    assert "run_up_restarts.confirm_steps: must be >= 0" in capsys.readouterr().err
    assert main(["train", str(CONFIG), "--run-root", str(tmp_path), "--no-progress",
                 "--set", "run_up_restarts.probability=0.5"]) != 0
    assert "run_up_restarts.save_x: needs [min, max]" in capsys.readouterr().err


def _curve(path):
    import csv

    with path.open() as f:
        return list(csv.DictReader(f))


def test_a_resumed_run_restarts_its_curriculum_at_the_logged_level(tmp_path, capsys):
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "curriculum",
            "--no-progress"]
    sets = SMOKE + ["curriculum.gap_widths=[[0.02, 0.04], [0.06, 0.08]]"]
    assert main(args + [a for s in sets for a in ("--set", s)]) == 0
    curve = tmp_path / "curriculum" / "learning_curve.csv"
    assert _curve(curve)[-1]["curriculum_level"] == "0"
    # As if the run had been promoted before it stopped.
    level = COLUMNS.index("curriculum_level")
    lines = curve.read_text().splitlines()
    last = lines[-1].split(",")
    last[level] = "1"
    curve.write_text("\n".join(lines[:-1] + [",".join(last)]) + "\n")
    more = [s.replace("total_timesteps=256", "total_timesteps=384") for s in sets]
    assert main(args + [a for s in more for a in ("--set", s)] + ["--resume"]) == 0
    assert _curve(curve)[-1]["curriculum_level"] == "1"
    # Resumed with a one-level curriculum: refused by name, the curve left as it was.
    rows = _curve(curve)
    shorter = [s.replace("[[0.02, 0.04], [0.06, 0.08]]", "[[0.02, 0.04]]") for s in more]
    assert main(args + [a for s in shorter for a in ("--set", s)] + ["--resume"]) == 2
    assert "ends at curriculum level 1, but curriculum.gap_widths has 1 levels" \
        in capsys.readouterr().err
    assert _curve(curve) == rows


def test_a_resumed_run_takes_the_configs_ppo_settings_and_a_new_action_std(run_dir, tmp_path,
                                                                          capsys):
    import shutil

    from stable_baselines3 import PPO

    shutil.copytree(run_dir, tmp_path / "std")
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "std",
            "--no-progress", "--resume"]
    sets = [s.replace("total_timesteps=256", "total_timesteps=512") for s in SMOKE]
    # Twice the workers: the batch stays 128, each worker collects half as many steps.
    sets += ["ppo.ent_coef=0.0", "ppo.learning_rate=5e-5", "n_envs=4"]
    assert main(args + [a for s in sets for a in ("--set", s)] + ["--action-std", "0.5"]) == 0
    assert "-> 0.5" in capsys.readouterr().out
    model = PPO.load(str(tmp_path / "std" / "policy.zip"), device="cpu")
    assert model.ent_coef == 0.0 and model.learning_rate == 5e-5
    assert (model.n_envs, model.n_steps) == (4, 32)
    rows = _curve(tmp_path / "std" / "learning_curve.csv")
    # The std is logged after each rollout: 0.5 then what the (noise-free) updates make of it.
    assert abs(float(rows[-1]["action_std"]) - 0.5) < 0.02
    bad = sets + ["ppo.hidden_layers=[64, 64]"]
    before = (tmp_path / "std" / "train.yaml").read_text()
    assert main(args + [a for s in bad for a in ("--set", s)]) == 2
    assert "ppo.hidden_layers" in capsys.readouterr().err
    assert main(args + [a for s in sets + ["ppo.batch_size=256"] for a in ("--set", s)]) == 2
    assert "ppo.batch_size: the checkpoint" in capsys.readouterr().err
    assert (tmp_path / "std" / "train.yaml").read_text() == before  # the record is kept


def test_a_snapshot_resumes_from_its_policy_with_its_own_train_yaml(run_dir, tmp_path):
    """training/snapshot_run.py's folder (as models/policies/<name>/) holds no checkpoints:
    policy.zip, vecnormalize.pkl and the learning curve are enough to continue the run, and its
    train.yaml, rebased onto the new folder, is the config that continues it."""
    shipped = tmp_path / "shipped"
    subprocess.run([sys.executable, str(REPO / "training" / "snapshot_run.py"), str(run_dir),
                    str(shipped)], check=True, capture_output=True)
    from dt_drake.training.config import load_train_config

    rebased, original = (load_train_config(d / "train.yaml") for d in (shipped, run_dir))
    assert rebased.env_config == original.env_config  # the same file from the new folder
    # the kept checkpoint (keep_every=256) travels with it, byte for byte
    for name in ("ppo_256_steps.zip", "ppo_vecnormalize_256_steps.pkl"):
        assert (shipped / "kept" / name).read_bytes() == (run_dir / "kept" / name).read_bytes()
    steps = int((shipped / "learning_curve.csv").read_text().splitlines()[-1].split(",")[0])
    args = ["train", str(shipped / "train.yaml"), "--run-root", str(tmp_path), "--run-name",
            "shipped", "--no-progress", "--resume", "--set", f"total_timesteps={steps + 128}"]
    assert main(args) == 0
    assert (shipped / "checkpoints" / f"ppo_{steps + 128}_steps.zip").is_file()


def test_action_std_per_block_and_bad_counts(run_dir):
    from stable_baselines3 import PPO

    from dt_drake.core.config import ConfigError
    from dt_drake.training.train import set_action_std

    model = PPO.load(str(run_dir / "policy.zip"), device="cpu")
    set_action_std(model, [0.5, 0.2, 0.4])  # mu, omega, x_off blocks of the 12 gap actions
    np.testing.assert_allclose(model.policy.log_std.detach().exp().numpy(),
                               np.repeat([0.5, 0.2, 0.4], 4), rtol=1e-6)
    set_action_std(model, 0.3)
    np.testing.assert_allclose(model.policy.log_std.detach().exp().numpy(), 0.3, rtol=1e-6)
    for bad in ([0.5, 0.2], [0.1] * 5, [0.5, -0.2, 0.4]):
        with pytest.raises(ConfigError, match="--action-std: expected 1, 3 .* or 12 values"):
            set_action_std(model, bad)


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT])
def test_a_stopped_run_saves_a_checkpoint_it_resumes_from(tmp_path, stop):
    """TERM or Ctrl-C to the whole process group (how a long run is stopped): the run ends
    within seconds, says so, and leaves a checkpoint at the samples it reached."""
    smoke = [s.replace("total_timesteps=256", "total_timesteps=1000000")
             .replace("checkpoint_every=128", "checkpoint_every=1000000") for s in SMOKE]
    cmd = [sys.executable, "-m", "dt_drake.cli", "train", str(CONFIG), "--run-root",
           str(tmp_path), "--run-name", "stopped", "--no-progress",
           *[a for s in smoke for a in ("--set", s)]]
    log = tmp_path / "train.log"  # a file, not a pipe: nobody must read for the run to go on
    with log.open("w") as sink:
        proc = subprocess.Popen(cmd, stdout=sink, stderr=subprocess.STDOUT,
                                start_new_session=True, cwd=REPO)
    try:
        curve = tmp_path / "stopped" / "learning_curve.csv"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not curve.exists() or
                                               len(curve.read_text().splitlines()) < 3):
            time.sleep(0.2)  # two updates done: the stop lands inside training
        os.killpg(proc.pid, stop)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    out = log.read_text()
    assert proc.returncode == 130, out
    reached = int(re.search(rf"stopped by {stop.name} at ([\d,]+) samples", out)
                  .group(1).replace(",", ""))
    assert reached >= 256  # two updates of 128 at least
    policy, stats, steps = latest_checkpoint(tmp_path / "stopped")
    assert steps == reached and policy.name == f"ppo_{reached}_steps.zip" and stats.is_file()
    assert "Traceback" not in out


def test_select_checkpoints_judges_each_on_both_run_up_courses(run_dir, tmp_path):
    done = subprocess.run([sys.executable, str(REPO / "training" / "select_checkpoints.py"),
                           str(run_dir), "128", "256", "--episodes", "1", "--out", str(tmp_path)],
                          check=True, capture_output=True, text=True)
    rows = [line for line in done.stdout.splitlines() if re.match(r"\s+(128|256) \|", line)]
    assert len(rows) == 2 and all(line.count("/4") == 2 for line in rows)  # 4 gaps, both courses
    for steps in (128, 256):
        for course, run_up in (("1.5m", 1.5), ("3m", 3)):
            result = json.loads((tmp_path / f"{steps}_{course}.json").read_text())
            assert f"scenario.terrain.run_up={run_up}" in result["overrides"]
            assert result["seeds"][0] == 1000 and result["physics_step_s"] == 0.001
    missing = subprocess.run([sys.executable, str(REPO / "training" / "select_checkpoints.py"),
                              str(run_dir), "999"], capture_output=True, text=True)
    assert missing.returncode != 0 and "no checkpoint" in missing.stderr
    subprocess.run([sys.executable, str(REPO / "training" / "select_checkpoints.py"), str(run_dir),
                    "128", "--episodes", "1", "--run-ups", "2.5", "--out", str(tmp_path / "2.5")],
                   check=True, capture_output=True, text=True)
    result = json.loads((tmp_path / "2.5" / "128_2.5m.json").read_text())
    assert "scenario.terrain.run_up=2.5" in result["overrides"]
    bad = subprocess.run([sys.executable, str(REPO / "training" / "select_checkpoints.py"),
                          str(run_dir), "128", "--run-ups", "0"], capture_output=True, text=True)
    assert bad.returncode != 0 and "--run-ups must be > 0" in bad.stderr


def test_the_batched_engine_trains_a_policy_the_single_env_runs(tmp_path):
    """engine: batched, 2 processes of 2 robots on the gap task with its curriculum, a start-x
    range and random phases: the run folder has its checkpoints, one curve row per rollout with
    gap success and level, and the policy evaluates in the single-robot env."""
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "batched",
            "--no-progress"]
    for s in ["total_timesteps=256", "n_envs=4", "engine=batched", "robots_per_worker=2",
              "lanes_per_level=4", "ppo.batch_size=128", "ppo.minibatch_size=64",
              "ppo.n_epochs=1", "checkpoint_every=128", "start_x_range=[0.0, 0.5]",
              "random_phase_share=0.5",
              "env_overrides=[episode.duration=0.2, scenario.plant_config.time_step=0.005]"]:
        args += ["--set", s]
    assert main(args) == 0
    run = tmp_path / "batched"
    assert sorted(p.name for p in (run / "checkpoints").glob("ppo_*_steps.zip")) == \
        ["ppo_128_steps.zip", "ppo_256_steps.zip"]
    rows = _curve(run / "learning_curve.csv")
    assert [r["timesteps"] for r in rows] == ["128", "256"]
    # 0.2 s episodes: each robot ends some within a 32-step rollout; SB3 saw their returns.
    assert int(rows[-1]["episodes"]) >= 4 and rows[-1]["mean_return"] != ""
    assert 0 <= float(rows[-1]["gap_success"]) <= 1 and rows[-1]["curriculum_level"] == "0"
    report = tmp_path / "eval.json"
    assert main(["evaluate", str(run), "--episodes", "1", "--set", "episode.duration=0.2",
                 "--json", str(report)]) == 0
    assert json.loads(report.read_text())["summary"]["gaps_total"] == 4
