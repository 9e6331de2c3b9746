"""A training run's folder as the experiments read it (dt_drake.experiments.training_runs): the
policies to judge and the learning curve's wall time, paused time and training window."""

import json
import zipfile

import pytest

from dt_drake.experiments import training_runs


def test_policies_of_a_run_and_the_ones_chosen_to_judge(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    for steps in (100_000, 4_900_000, 5_300_000, 9_600_000, 10_400_000):
        (run / "checkpoints" / f"ppo_{steps}_steps.zip").write_bytes(b"")
    with zipfile.ZipFile(run / "policy.zip", "w") as z:  # SB3's data entry holds the count
        z.writestr("data", json.dumps({"num_timesteps": 10_400_000}))
    found = training_runs.trained_policies(run)
    assert sorted(found) == [100_000, 4_900_000, 5_300_000, 9_600_000, 10_400_000]
    assert found[10_400_000] == run / "policy.zip"  # the final policy wins the tie
    assert training_runs.choose(found, None) == [(10_400_000, run / "policy.zip")]
    assert [s for s, _ in training_runs.choose(found, 5_000_000)] == [4_900_000, 9_600_000,
                                                                    10_400_000]
    # 2e6 and 8e6 have none within 1e6; 1e7 lies halfway between two (the earlier one)
    assert [s for s, _ in training_runs.choose(found, 2_000_000)] == [
        4_900_000, 5_300_000, 9_600_000, 10_400_000]
    # kept/ (keep_every: committed with the run) counts too, and wins a tie with checkpoints/
    (run / "kept").mkdir()
    for steps in (5_000_512, 5_300_000):
        (run / "kept" / f"ppo_{steps}_steps.zip").write_bytes(b"")
    found = training_runs.trained_policies(run)
    assert found[5_300_000] == run / "kept" / "ppo_5300000_steps.zip"
    assert [(s, p.parent.name) for s, p in training_runs.choose(found, 5_000_000)] == [
        (5_000_512, "kept"), (9_600_000, "checkpoints"), (10_400_000, "run")]


def test_wall_time_paused_time_and_the_training_window(tmp_path):
    run = tmp_path
    (run / "learning_curve.csv").write_text(
        "timesteps,episodes,mean_return,wall_s,gap_success\n4096,15,-17.3,53.4,0.0\n"
        "8192,47,-18.5,114.3,0.25\n12288,60,-12.0,170.0,\n")
    assert training_runs.wall_time(run, 8191) == (53.4, 0.0)
    assert training_runs.wall_time(run, 10_000) == (114.3, 0.0)
    assert training_runs.wall_time(run, 100) == (None, 0.0)
    # A row 20 x slower than the median pace (59.45 s per 4096 samples: the middle two of 60.9,
    # 55.7, 1230 and 58 s) was paused: its time beyond that pace is idle.
    (run / "learning_curve.csv").write_text(
        "timesteps,wall_s\n4096,53.4\n8192,114.3\n12288,170.0\n16384,1400.0\n20480,1458.0\n")
    wall, idle = training_runs.wall_time(run, 20480)
    assert wall == 1458.0 and idle == pytest.approx(1230.0 - 59.45)
    # the training rollouts' means over the 0.5M samples up to a judged policy
    (run / "learning_curve.csv").write_text(
        "timesteps,mean_return,gap_success\n100000,1.0,0.0\n400000,2.0,0.1\n600000,4.0,\n"
        "900000,6.0,0.3\n")
    w = training_runs.training_window(run, 900_000)
    assert (w["samples"], w["gap_success"], w["mean_return"]) == ([600_000, 900_000], 0.3, 5.0)
    assert training_runs.training_window(run, 50_000) is None
