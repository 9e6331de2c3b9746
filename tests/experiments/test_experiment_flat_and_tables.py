"""`dt-drake experiment cot-speed --quick --extended` on the shipped flat walk and trot (a gait
whose policy is not shipped is reported missing), the EOTS arithmetic, the three sweep tables on
--quick untrained run folders, and `evaluate --plot` / `play --plot`."""

import importlib
import json

import numpy as np
import pytest

from dt_drake.cli import main
from dt_drake.experiments import common, cot_speed, data
from dt_drake.builders.policy import load_policy
from tests.experiments.helpers_experiments import assert_png, run_quick

WALK, TROT = (data.path(common.FLAT_POLICIES[g]) for g in ("walk", "trot"))


def test_cot_speed_quick_extended_sweeps_both_shipped_gaits(tmp_path):
    out = tmp_path / "cot"
    r, wall = run_quick("cot-speed", out, "--extended")
    walk, trot = r["gaits"]["walk"], r["gaits"]["trot"]
    assert walk["status"] == ("present" if WALK.exists() else "missing")
    assert trot["status"] == "present" and trot["v_des_range"] == [0.9, 2.1]
    commanded = [row["v_des"] for row in trot["speeds"]]
    assert len(commanded) >= 8 and commanded == pytest.approx(np.linspace(0.9, 2.1, 8))
    points = []
    for row in trot["speeds"]:
        eps = row["per_episode"]
        assert len(eps) == row["episodes"] == cot_speed.QUICK_EPISODES
        assert all(e["v_des"] == pytest.approx(row["v_des"]) for e in eps)  # fixed command
        standing = [e for e in eps if not e["fell"]]
        assert row["falls"] == len(eps) - len(standing)
        for key in ("cot", "cv_stride_duration", "mean_abs_dcm_offset_y", "peak_force_n"):
            if standing:
                assert row[key]["mean"] == pytest.approx(np.mean([e[key] for e in standing]))
        points += [(e["mean_forward_speed_mps"], e["cot"]) for e in standing]
    # the second-order fit is the least-squares one of the episodes that did not fall
    assert len(points) >= 3
    v, y = np.array(points).T
    assert trot["fit"]["coefficients"] == pytest.approx(list(np.polyfit(v, y, 2)))
    if walk["status"] == "missing":
        assert r["missing"] == ["walk"] and r["eots"]["status"] == "one_gait"
        assert r["eots"]["speed_mps"] is None and "one gait" in r["eots"]["statement"]
    else:
        assert walk["v_des_range"] == [0.3, 1.0] and r["missing"] == []
        assert [row["v_des"] for row in walk["speeds"]] == pytest.approx(np.linspace(0.3, 1.0, 8))
        # The shipped walk tracks its command (0.03 m/s at 1 ms); 2 s at 2.5 ms here.
        assert all(abs(row["mean_forward_speed_mps"]["mean"] - row["v_des"]) < 0.15
                   for row in walk["speeds"] if row["falls"] == 0)
        assert r["eots"]["status"] in ("crossing", "no_crossing")
        walk_length = load_policy(WALK).env_config.scenario.pattern.step_length
        assert [row["step_length_m"] for row in r["extended"]["walk"]["speeds"]] == pytest.approx(
            [walk_length * v / 1.0 for v in cot_speed.EXTENDED["walk"][::2]], abs=1e-6)  # longer
        if r["eots"]["status"] == "crossing":
            assert 0.3 <= r["eots"]["speed_mps"] <= 2.1
    ext = r["extended"]["trot"]
    assert [row["v_des"] for row in ext["speeds"]] == cot_speed.EXTENDED["trot"][::2]  # quick
    assert max(cot_speed.EXTENDED["trot"]) < 0.9  # below the trained range
    # shorter steps in proportion (the trained step length at the range's 0.9 m/s edge)
    trot_length = load_policy(TROT).env_config.scenario.pattern.step_length
    assert [row["step_length_m"] for row in ext["speeds"]] == pytest.approx(
        [trot_length * v / 0.9 for v in cot_speed.EXTENDED["trot"][::2]], abs=1e-6)
    for name in ("fig2a", "fig2b", "fig2c"):
        assert_png(out / f"{name}.png")
    md = (out / "results.md").read_text()
    first = trot["speeds"][0]
    assert f"| {first['v_des']:.2f} | {first['episodes'] - first['falls']}/1 |" in md
    assert "value not in the text" in md  # the paper states no EOTS number
    if walk["status"] == "missing":
        assert "`models/policies/flat_walk` not shipped" in md
    print(f"cot-speed --quick --extended: {wall:.1f} s")


def _fit(points):
    v, y = np.array(points).T
    return {"coefficients": list(np.polyfit(v, y, 2)), "speed_range": [v.min(), v.max()],
            "points": len(v)}


def test_eots_is_where_the_walk_fit_stops_being_the_cheaper_one():
    v_walk = np.linspace(0.3, 1.0, 8)
    v_trot = np.linspace(0.9, 2.1, 8)
    walk = _fit(list(zip(v_walk, 0.5 + 0.8 * (v_walk - 0.4) ** 2)))
    trot = _fit(list(zip(v_trot, 0.62 + 0.1 * (v_trot - 1.2) ** 2)))
    e = cot_speed.eots(walk, trot)
    diff = np.polysub(walk["coefficients"], trot["coefficients"])
    assert e["status"] == "crossing" and 0.3 <= e["speed_mps"] <= 2.1
    assert np.polyval(diff, e["speed_mps"]) == pytest.approx(0.0, abs=1e-9)
    assert np.polyval(diff, e["speed_mps"] - 0.05) < 0 < np.polyval(diff, e["speed_mps"] + 0.05)
    # trot always cheaper: no crossing in range, said so
    cheap = _fit(list(zip(v_trot, 0.1 + 0.0 * v_trot + 0.01 * v_trot ** 2)))
    e = cot_speed.eots(walk, cheap)
    assert e["status"] == "no_crossing" and e["speed_mps"] is None
    assert "no EOTS in [0.30, 2.10] m/s" in e["statement"]
    assert cot_speed.eots(None, trot)["status"] == "one_gait"
    assert cot_speed.fit_cot([(1.0, 1.0), (1.0, 2.0), (None, 3.0)]) is None  # < 3 speeds


@pytest.mark.parametrize("name", ["observation-cases", "couplings", "reward-cases"])
def test_table_quick_reads_the_untrained_run_folders_it_made(tmp_path, name):
    out = tmp_path / name
    r, wall = run_quick(name, out)
    module = name.replace("-", "_")
    runs = out / "quick_runs" / module
    variants = importlib.import_module(f"dt_drake.experiments.{module}").TABLE.quick_variants
    folders = sorted(p.name for p in runs.iterdir())
    assert folders == sorted(f"{v}_seed0" for v in variants)
    rows = r.get("cases") or r.get("couplings")
    present = [row for row in rows if row["status"] == "present"]
    assert len(present) == 2 and len(r["missing"]) == len(rows) - 2
    for row in present:
        (run,) = row["runs"]
        summary = json.loads((runs / run.split("/")[-1] / "eval.json").read_text())["summary"]
        assert row["gaps_crossed"] == summary["gaps_crossed"]
        assert row["gaps_total"] == summary["gaps_total"] == 4 * common.QUICK_EPISODES
        assert row["success_rate"]["mean"] == pytest.approx(summary["success_rate"]["mean"])
    assert r["quick"]["untrained"] is True
    assert_png(next(out.glob("*.png")))
    md = (out / "results.md").read_text()
    assert "untrained" in md and "missing" in md
    print(f"{name} --quick: {wall:.1f} s")


def test_tables_without_runs_say_what_to_do(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no runs/ here
    assert main(["experiment", "couplings"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no sweep folder runs/couplings")
    assert "dt-drake sweep training/sweeps/couplings.yaml" in err
    assert main(["experiment", "reward-cases", "--runs", str(tmp_path / "none")]) == 2
    assert "--runs: no such folder" in capsys.readouterr().err
    assert main(["experiment", "couplings", "--policy", "x"]) == 2
    assert "--policy" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_evaluate_and_play_plot_the_episode(tmp_path, capsys):
    trot = TROT
    plots, log = tmp_path / "eval_plots", tmp_path / "ep.npz"
    assert main(["evaluate", str(trot), "--episodes", "1", "--time-step", "0.005",
                 "--set", "episode.duration=1.0", "--plot", str(plots)]) == 0
    assert "wrote 6 figure(s)" in capsys.readouterr().out
    for name in ("footfall", "cpg", "drive", "base", "contact_forces", "dcm_offset"):
        assert_png(plots / f"{name}.png")
    assert not list(tmp_path.glob("*.npz"))  # the temporary log is gone
    # with --log as well: the same signals are kept
    assert main(["evaluate", str(trot), "--episodes", "1", "--time-step", "0.005",
                 "--set", "episode.duration=1.0", "--plot", str(tmp_path / "p2"),
                 "--log", str(log)]) == 0
    with np.load(log) as z:
        assert z["t"][-1] == pytest.approx(1.0)
    capsys.readouterr()
    assert main(["play", str(trot), "--duration", "1.0", "--time-step", "0.005",
                 "--html", str(tmp_path / "p.html"), "--plot", str(tmp_path / "play")]) == 0
    assert (tmp_path / "p.html").is_file()
    for name in ("footfall", "base", "contact_forces"):
        assert_png(tmp_path / "play" / f"{name}.png")
    # a folder that cannot be made: refused before anything runs
    (tmp_path / "file").write_text("")
    assert main(["evaluate", str(trot), "--plot", str(tmp_path / "file" / "x")]) == 2
    assert capsys.readouterr().err.startswith("error: cannot create output folder")
