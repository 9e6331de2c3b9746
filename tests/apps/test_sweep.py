"""Sweeps on a real local Ray (2 CPUs) with tiny PPO jobs; the experiment tables on their folders.

One module fixture runs the same 2-job sweep three times:
  1. case 11's folder holds a truncated checkpoint (what a killed job can leave): the sweep
     resumes from it, that job fails and is reported; case 1's folder holds only a partial
     learning curve (a sitting killed before its first checkpoint): it is cleared, and case 1
     trains, evaluates and completes;
  2. the bad checkpoint replaced by case 1's real 128-step one: case 1 is skipped, case 11
     resumes from step 128 and completes;
  3. both jobs are skipped (no Ray started, nothing rewritten).
"""

import argparse
import json
import shutil

import pytest
import yaml

from dt_drake.core.config import ConfigError
from dt_drake.experiments import couplings, observation_cases, reward_cases
from dt_drake.apps.sweep import load_sweep, run_sweep
from dt_drake.apps.sweep_cli import register
from tests.conftest import REPO

BASE = REPO / "training" / "configs" / "gap_crossing.yaml"
CASE1, CASE11 = "01_all_feet_distances", "11_walk_coupling"
TINY = {
    "name": "tiny",
    "base": str(BASE),
    "table": "observation_cases",
    "seeds": [0],
    "total_timesteps": 256,
    "overrides": ["ppo.batch_size=128", "ppo.minibatch_size=64", "ppo.n_epochs=1",
                  "checkpoint_every=128"],
    "env_overrides": ["episode.duration=0.5", "scenario.plant_config.time_step=0.005"],
    "evaluation": {"episodes": 1, "seed": 1000, "overrides": ["episode.metrics_dcm=true"]},
    "variants": [{"name": CASE1},
                 {"name": CASE11, "env_config": "observation_cases/11_walk_coupling.yaml"}],
}


def cli(argv) -> int:
    """`dt-drake sweep ...` through the subcommand's own parser (sweep_cli.register)."""
    parser = argparse.ArgumentParser(prog="dt-drake")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def read(path):
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def sweep_runs(tmp_path_factory):
    import ray

    tmp = tmp_path_factory.mktemp("sweep")
    sweep_file = tmp / "tiny.yaml"
    sweep_file.write_text(yaml.safe_dump(TINY))
    root = tmp / "runs"
    folder = root / "tiny"
    run1, run11 = folder / f"{CASE1}_seed0", folder / f"{CASE11}_seed0"
    (run11 / "checkpoints").mkdir(parents=True)
    (run11 / "checkpoints" / "ppo_128_steps.zip").write_bytes(b"PK\x03\x04 truncated")
    (run1 / "tb").mkdir(parents=True)
    (run1 / "learning_curve.csv").write_text("timesteps,episodes\n999,1\n")
    try:
        rc = cli(["sweep", str(sweep_file), "--runs-root", str(root), "--max-parallel", "2"])
        assert not ray.is_initialized()  # the sweep started its own Ray and shut it down
        first = read(folder / "sweep_summary.json")
        first_md = (folder / "sweep_summary.md").read_text()
        error_log = (run11 / "error.log").read_text()

        shutil.copy(run1 / "checkpoints" / "ppo_128_steps.zip", run11 / "checkpoints")
        shutil.copy(run1 / "checkpoints" / "ppo_vecnormalize_128_steps.pkl",
                    run11 / "checkpoints")
        sweep = load_sweep(sweep_file, runs_root=root)
        second = run_sweep(sweep, max_parallel=2, log=lambda *_: None)
        stamps = {p: p.stat().st_mtime_ns for p in (run1 / "eval.json", run11 / "eval.json")}
        third = run_sweep(load_sweep(sweep_file, runs_root=root), log=lambda *_: None)
        assert not ray.is_initialized()
    finally:
        if ray.is_initialized():
            ray.shutdown()
    return dict(folder=folder, run1=run1, run11=run11, rc=rc, first=first, first_md=first_md,
                error_log=error_log, second=second, third=third, stamps=stamps)


def jobs(summary):
    return {row["job"]: row for row in summary["jobs"]}


def test_failed_job_is_reported_and_the_other_completes(sweep_runs):
    s = sweep_runs
    assert s["rc"] == 1  # some job failed
    first = jobs(s["first"])
    assert s["first"]["counts"] == {"done": 1, "skipped": 0, "failed": 1, "not run": 0}
    ok, bad = first[f"{CASE1}_seed0"], first[f"{CASE11}_seed0"]
    assert (ok["status"], ok["action"], ok["cleared"]) == ("done", "new",
                                                           ["learning_curve.csv", "tb"])
    rows = (s["run1"] / "learning_curve.csv").read_text().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == [128, 256]  # fresh, not the stale row
    # The sweep resumed from the checkpoint it found; loading it failed, in training.
    assert (bad["status"], bad["action"], bad["resumed_from"]) == ("failed", "resume", 128)
    assert bad["phase"] == "train" and bad["error"]
    assert bad["error"].split(":")[0] in s["error_log"] and "Traceback" in s["error_log"]
    assert "| failed |" in s["first_md"] and bad["error"][:40] in s["first_md"]
    # The finished job: judged at 1 ms whatever it trained at, with the sweep's evaluation.
    result = read(s["run1"] / "eval.json")
    assert (result["physics_step_s"], result["trained_physics_step_s"]) == (0.001, 0.005)
    assert result["seeds"] == [1000, 1000] and result["summary"]["episodes"] == 1
    assert result["summary"]["gaps_total"] == 4  # one episode of 4 gaps
    assert result["summary"]["mean_abs_dcm_offset_y"]["mean"] > 0  # metrics_dcm from the sweep
    assert result["job"] == {"sweep_variant": CASE1, "seed": 0, "total_timesteps": 256}
    assert sorted(p.name for p in (s["run1"] / "checkpoints").glob("ppo_*_steps.zip")) == \
        ["ppo_128_steps.zip", "ppo_256_steps.zip"]
    trained = yaml.safe_load((s["run1"] / "train.yaml").read_text())
    assert (trained["n_envs"], trained["seed"], trained["total_timesteps"]) == (1, 0, 256)
    assert ok["eval"]["success_rate"] == value(result["summary"], "success_rate")


def test_rerun_resumes_the_unfinished_job_from_its_checkpoint(sweep_runs):
    s = sweep_runs
    second = jobs(s["second"])
    assert second[f"{CASE1}_seed0"]["status"] == "skipped"
    resumed = second[f"{CASE11}_seed0"]
    assert (resumed["status"], resumed["action"], resumed["resumed_from"]) == \
        ("done", "resume", 128)
    assert not (s["run11"] / "error.log").exists()
    assert (s["run11"] / "checkpoints" / "ppo_256_steps.zip").is_file()
    # Resumed, not retrained: only the rollout after step 128 is in its learning curve.
    rows = (s["run11"] / "learning_curve.csv").read_text().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == [256]
    env = yaml.safe_load((s["run11"] / "env.yaml").read_text())
    assert env["scenario"]["cpg"]["gait"] == "walk"  # the variant's env config
    assert read(s["run11"] / "eval.json")["summary"]["gaps_total"] == 4


def test_rerun_skips_finished_jobs(sweep_runs):
    s = sweep_runs
    third = s["third"]
    assert third["counts"] == {"done": 0, "skipped": 2, "failed": 0, "not run": 0}
    assert third["wall_s"] < 1.0  # no Ray, no training
    assert {p: p.stat().st_mtime_ns for p in s["stamps"]} == s["stamps"]
    # The sweep ended with its table.
    table = read(s["folder"] / "results" / "results.json")
    assert table["experiment"] == "observation_cases"
    assert third["table"]["name"] == "observation_cases"


def _eval(run):
    return read(run / "eval.json")["summary"]


def value(summary, key):
    """A summary number: a {"mean", ...} entry's mean, or the number itself."""
    v = summary.get(key)
    return v["mean"] if isinstance(v, dict) else v


def test_observation_cases_table(sweep_runs, tmp_path):
    s = sweep_runs
    result = observation_cases.run(s["folder"], tmp_path)
    cases = {c["case"]: c for c in result["cases"]}
    for n, run in ((1, s["run1"]), (11, s["run11"])):
        ev = _eval(run)
        c = cases[n]
        assert c["status"] == "present" and c["seeds"] == [0]
        assert c["success_rate"] == {"mean": value(ev, "success_rate"), "std": 0.0, "n": 1}
        for key in ("cot", "peak_force_n", "mean_abs_dcm_offset_y", "mean_angular_velocity"):
            assert c[key]["mean"] == pytest.approx(ev[key]["mean"])
        assert (c["gaps_crossed"], c["gaps_total"]) == (ev["gaps_crossed"], 4)
    assert cases[11]["paper_success"]["min"] == 0.48
    assert cases[11]["vs_paper"]["delta"] == pytest.approx(
        value(_eval(s["run11"]), "success_rate") - 0.48)
    assert cases[7]["paper_success"]["min"] == 0.16 and cases[8]["paper_success"]["min"] == 0.23
    assert cases[1]["paper_success"]["min"] is None  # the text gives no number: none invented
    assert result["missing"] == [observation_cases.CASES[n][0] for n in range(1, 14)
                                 if n not in (1, 11)]
    assert all("success_rate" not in cases[n] for n in range(2, 11))
    assert result["warnings"] == []  # env.yaml gaits match the cases
    statements = {st["statement"]: st["holds"] for st in result["statements"]}
    assert statements["cases 1, 2, 3 have the highest success rates"] is None  # cases missing
    md = (tmp_path / "results.md").read_text()
    assert "| 2 | blind + front feet distances | – | missing |" in md and "| 48 % |" in md
    png = (tmp_path / "observation_cases.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert json.loads((tmp_path / "results.json").read_text())["missing"] == result["missing"]


def test_couplings_table(sweep_runs, tmp_path):
    s = sweep_runs
    result = couplings.run(s["folder"], tmp_path)
    rows = {r["coupling"]: r for r in result["couplings"]}
    assert result["missing"] == ["trot", "bound"]
    walk, none = _eval(s["run11"]), _eval(s["run1"])
    assert rows["walk"]["success_rate"]["mean"] == value(walk, "success_rate")
    assert rows["none"]["success_rate"]["mean"] == value(none, "success_rate")
    assert [rows[c]["paper_success"]["min"] for c in couplings.COUPLINGS] == [None, 0.48, 0.13,
                                                                               0.25]
    holds = {st["statement"]: st["holds"] for st in result["statements"]}
    assert holds["walk coupling lowers the success rate below none"] == \
        (value(walk, "success_rate") < value(none, "success_rate"))
    assert holds["trot coupling lowers the success rate below none"] is None
    assert result["warnings"] == []
    assert (tmp_path / "couplings.png").stat().st_size > 5_000
    assert "| trot | 12 | – | missing |" in (tmp_path / "results.md").read_text()


def test_reward_cases_table(sweep_runs, tmp_path):
    s = sweep_runs
    runs = tmp_path / "runs"
    c19, c23, c10 = (reward_cases.CASES[n] for n in (19, 23, 10))
    # Case 19 from two seeds (the two tiny runs' evaluations), case 23 from one, case 10 unfinished.
    for name, src in ((f"{c19}_seed0", s["run1"]), (f"{c19}_seed1", s["run11"]),
                      (f"{c23}_seed0", s["run1"])):
        (runs / name).mkdir(parents=True)
        shutil.copy(src / "eval.json", runs / name)
        shutil.copy(src / "env.yaml", runs / name)  # case 1's env: r2 with case 19's weights
    (runs / f"{c10}_seed0").mkdir()
    result = reward_cases.run(runs, tmp_path / "out")
    cases = {c["case"]: c for c in result["cases"]}
    a, b = _eval(s["run1"]), _eval(s["run11"])
    assert cases[19]["seeds"] == [0, 1]
    assert cases[19]["cot"]["mean"] == pytest.approx((a["cot"]["mean"] + b["cot"]["mean"]) / 2)
    assert cases[19]["cot"]["std"] == pytest.approx(abs(a["cot"]["mean"] - b["cot"]["mean"]) / 2)
    excess = [next((e[k]["mean"] for k in ("mean_force_excess_n", "peak_force_excess_n")
                    if isinstance(e.get(k), dict)), None) for e in (a, b)]
    if None not in excess:  # the evaluation reports the mean force above 180 N
        assert cases[19]["force_excess_n"]["mean"] == pytest.approx(sum(excess) / 2)
    assert cases[19]["peak_force_n"]["n"] == 2
    assert cases[19]["gaps_total"] == 8
    assert cases[19]["vs_paper"]["delta"] == pytest.approx(
        (value(a, "success_rate") + value(b, "success_rate")) / 2 - 1.0)
    assert cases[23]["paper_success"]["min"] == 0.992
    assert cases[10]["status"] == "missing"
    assert cases[10]["incomplete"] == [str(runs / f"{c10}_seed0")]
    assert len(result["missing"]) == 25 and c19 not in result["missing"]
    assert cases[22]["paper_success"] == {"text": "> 98 %", "min": 0.98, "max": None}
    assert cases[12]["paper_success"]["max"] == 0.5
    # The weights in env.yaml are case 19's: case 23's folder is flagged, case 19's are not.
    assert len(result["warnings"]) == 1 and result["warnings"][0].startswith(f"{c23}_seed0")
    assert (tmp_path / "out" / "reward_cases.png").stat().st_size > 20_000
    md = (tmp_path / "out" / "results.md").read_text()
    assert "| 2 | low | low | medium | – | missing |" in md


def test_sweep_file_is_validated_before_anything_runs(tmp_path):
    good = tmp_path / "s.yaml"
    good.write_text(yaml.safe_dump(TINY))
    with pytest.raises(ConfigError, match=r"variants\[1\] \(11_walk_coupling, seed 0\): env "
                                          r"config: episode\.nope: unknown key"):
        load_sweep(good, ["variants=[{name: a}, {name: 11_walk_coupling, "
                          "env_overrides: [episode.nope=1]}]"])
    with pytest.raises(ConfigError, match=r"variants\[1\]\.name: duplicate"):
        load_sweep(good, ["variants=[{name: a}, {name: a}]"])
    with pytest.raises(ConfigError, match=r"evaluation\.time_step"):
        load_sweep(good, ["evaluation.time_step=0.003"])
    with pytest.raises(ConfigError, match=r"ppo\.minibatch_size"):
        load_sweep(good, ["overrides=[ppo.batch_size=32]"])
    with pytest.raises(ConfigError, match=r"table: expected one of"):
        load_sweep(good, ["table=fig9"])
    sweep = load_sweep(REPO / "training" / "sweeps" / "observation_cases.yaml",
                       runs_root=tmp_path)
    assert len(sweep.jobs) == 39 and sweep.folder == tmp_path / "observation_cases"
    assert {j.config.n_envs for j in sweep.jobs} == {1}
    assert sweep.jobs[-1].config.env_config.endswith("observation_cases/13_bound_coupling.yaml")
    for name, n in (("couplings", 12), ("reward_cases", 27)):
        assert len(load_sweep(REPO / "training" / "sweeps" / f"{name}.yaml").jobs) == n
