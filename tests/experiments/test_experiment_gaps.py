"""`dt-drake experiment table1 | gap-crossing | hardware-course --quick`: an untrained gap policy
(a freshly initialised PPO) judged end to end; the numbers written are checked against the
per-episode values and logs they come from, and Table 1 against a fresh evaluation."""

import numpy as np
import pytest

from dt_drake.core import robot_state
from dt_drake.experiments import common, data, gap_crossing
from dt_drake.training import evaluate as ev
from tests.experiments.helpers_experiments import assert_png, run_quick

KEYS = ("cv_stride_duration", "cv_stride_length", "cot")


def test_table1_quick_numbers_come_from_the_evaluated_episodes(tmp_path):
    out = tmp_path / "table1"
    r, wall = run_quick("table1", out)
    assert r["episodes"] == common.QUICK_EPISODES and r["physics_step_s"] == 0.005
    assert r["policy"]["untrained"] is True
    assert "scenario.terrain.num_gaps=8" in r["overrides"]
    assert r["gaps_total"] == 8 * r["episodes"]
    # the summary is the mean over the episodes with a split of each episode's own Table 1
    split = [p["table1"] for p in r["per_episode"] if p["table1"]]
    assert len(split) == r["episodes_with_split"] >= 1
    for side in ("before", "after"):
        for key in KEYS:
            row = r["table1"][side][key]
            assert row["paper"] == ev.PAPER_TABLE1[side][key]
            values = [t[side][key] for t in split if t[side][key] is not None]
            if values:
                assert row["ours"]["mean"] == pytest.approx(np.mean(values))
                assert row["delta"] == pytest.approx(row["ours"]["mean"] - row["paper"])
    md = (out / "results.md").read_text()
    for value in ("0.38", "0.31", "0.44", "0.35", "0.84", "0.93", "untrained"):
        assert value in md
    cot_after = r["table1"]["after"]["cot"]["ours"]
    assert f"| after the transition | CoT | {common.fmt(cot_after)} | 0.93 |" in md
    assert_png(out / "table1.png")

    # The same stand-in (PPO's initialisation is seeded) evaluated afresh: the same first episode.
    run = common.untrained_run(tmp_path / "again", time_step=common.QUICK_TIME_STEP)
    again = ev.evaluate(run, episodes=1, seed=r["seeds"][0], time_step=r["physics_step_s"],
                        overrides=r["overrides"])["episodes"][0]
    first = r["per_episode"][0]
    assert (again["gaps_crossed"], again["termination_reason"]) == \
        (first["gaps_crossed"], first["termination_reason"])
    if first["table1"]:
        for side in ("before", "after"):
            for key in KEYS:
                assert again["table1"][side][key] == pytest.approx(first["table1"][side][key])
    print(f"table1 --quick: {wall:.1f} s")


def test_gap_crossing_quick_writes_fig3_and_the_three_test_sets(tmp_path):
    out = tmp_path / "gaps"
    r, wall = run_quick("gap-crossing", out)
    gaps_per_set = {"4 gaps": 4, "8 gaps": 8, "6+6 gaps": 12}
    assert list(r["test_sets"]) == list(gaps_per_set)
    for name, s in r["test_sets"].items():
        eps = s["per_episode"]
        assert len(eps) == s["episodes"] == common.QUICK_EPISODES
        assert all(e["gaps_total"] == gaps_per_set[name] for e in eps)
        assert s["gaps_total"] == gaps_per_set[name] * len(eps)
        assert s["gaps_crossed"] == sum(e["gaps_crossed"] for e in eps)
        assert s["success_rate"]["mean"] == pytest.approx(np.mean([e["success_rate"]
                                                                    for e in eps]))
    assert r["test_sets"]["6+6 gaps"]["paper_success"]["value"] == 1.0
    assert r["test_sets"]["4 gaps"]["paper_success"]["value"] is None  # not in the paper's text
    assert sum(s["gaps_crossed"] for s in r["test_sets"].values()) > 0  # narrow quick gaps

    # Fig. 3: the first episode of the 8-gap set, from its own log
    f3 = r["fig3"]
    assert f3["seed"] == r["test_sets"]["8 gaps"]["per_episode"][0]["seed"]
    assert f3["gaps_crossed"] == r["test_sets"]["8 gaps"]["per_episode"][0]["gaps_crossed"]
    with np.load(out / "fig3_episode.npz") as z:
        logs = {k: z[k] for k in z.files}
    assert logs["gaps"].shape == (8, 2) and f3["gaps"] == logs["gaps"].tolist()
    assert f3 == {**f3, **gap_crossing.segment_speeds(logs, [tuple(g) for g in logs["gaps"]])}
    vx = logs["robot_state"][:, robot_state.LIN_VEL][:, 0]
    assert f3["peak_speed_mps"] == pytest.approx(vx.max())
    for name in ("footfall", "base", "contact_forces", "drive", "course"):
        assert_png(out / "fig3" / f"{name}.png")
    assert_png(out / "success.png")
    md = (out / "results.md").read_text()
    s8 = r["test_sets"]["8 gaps"]
    assert f"| {s8['gaps_crossed']} / {s8['gaps_total']} |" in md
    assert "fig3/footfall.png" in md and "100 % over 2400 gaps" in md
    print(f"gap-crossing --quick: {wall:.1f} s")


def test_hardware_course_quick_runs_the_papers_gaps_with_the_policy(tmp_path):
    out = tmp_path / "hw"
    r, wall = run_quick("hardware-course", out)
    assert r["widths_m"] == pytest.approx([0.30, 0.21, 0.18, 0.14])
    assert r["paper_values"]["widths_m"] == [0.30, 0.21, 0.18, 0.14]
    assert r["gaps_total"] == 4 and 0 <= r["gaps_crossed"] <= 4
    assert r["policy_gait"] == "none"  # the gap policy's CPG ran, not the scenario's trot
    assert r["physics_step_s"] == 0.005 and r["duration_s"] == pytest.approx(3.0)
    with np.load(out / "hardware_course.npz") as z:
        x = z["robot_state"]
        t = z["t"]
        assert z["gaps"].tolist() == r["gaps"]
    base_x = x[:, robot_state.POS][:, 0]
    assert r["distance_m"] == pytest.approx(base_x[-1] - base_x[0])
    assert r["mean_forward_speed_mps"] == pytest.approx(r["distance_m"] / t[-1], rel=1e-3)
    assert [s["gait"] for s in r["strides"]] == r["gait_per_stride"]
    assert {s["statement"] for s in r["statements"]} >= {"all four gaps crossed"}
    assert_png(out / "footfall.png")
    assert_png(out / "course.png")
    md = (out / "results.md").read_text()
    assert "0.30, 0.21, 0.18, 0.14" in md and "| 1.3 |" in md
    assert f"{r['gaps_crossed']} of 4" in md
    print(f"hardware-course --quick: {wall:.1f} s")


def test_gap_experiments_refuse_bad_input_with_exit_2(tmp_path, capsys):
    from dt_drake.cli import main

    cases = [
        (["table1", "--policy", str(tmp_path / "nope")], "--policy: not found"),
        (["gap-crossing", "--runs", str(tmp_path)], "--runs"),
        (["hardware-course", "--episodes", "3"], "--episodes"),
        (["table1", "--time-step", "0.003", "--quick"], "--time-step"),
        (["table1", "--policy", "a", "--policy", "b"], "more than once"),
        (["table1", "--extended"], "--extended"),
    ]
    if not data.path(common.GAP_POLICY).exists():
        cases.append((["gap-crossing"], "is not shipped yet"))
    for argv, message in cases:
        assert main(["experiment", *argv, "--out", str(tmp_path / "o")]) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and "Traceback" not in err, err
    assert not (tmp_path / "o").exists()  # refused before anything ran or was written
    # a folder that is not a run: the policy loader's own error
    bad = tmp_path / "not_a_run"
    bad.mkdir()
    (bad / "policy.zip").write_bytes(b"not a zip")
    assert main(["experiment", "table1", "--policy", str(bad), "--out",
                 str(tmp_path / "o2")]) == 2
    assert "error: policy:" in capsys.readouterr().err

