"""`dt-drake simulate`: outputs, the report's keys, and bad input stopped before any simulation."""

import json
import shutil
import subprocess

import numpy as np
import pytest

from dt_drake.cli import main
from tests.conftest import scenario_file

REPORT_KEYS = {"duration_s", "distance_m", "mean_forward_speed_mps", "min_base_height_m", "fell",
               "realtime_factor", "gait", "cot", "cv_stride_duration", "cv_stride_length",
               "mean_angular_velocity", "peak_force_n", "peak_force_excess_n",
               "mean_abs_dcm_offset_y", "gaps_total", "gaps_crossed", "success_rate",
               "gait_per_stride", "transitions"}


def test_simulate_writes_json_html_log_and_graph(tmp_path):
    out = {k: tmp_path / f"r.{k}" for k in ("json", "html", "npz", "dot")}
    code = main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "1.5",
                 "--json", str(out["json"]), "--html", str(out["html"]), "--log", str(out["npz"]),
                 "--graph", str(out["dot"])])
    assert code == 0
    report = json.loads(out["json"].read_text())
    assert REPORT_KEYS <= set(report)
    assert report["duration_s"] == pytest.approx(1.5)
    assert report["gait"] == "trot" and report["fell"] is False
    assert report["gaps_total"] == 0 and report["success_rate"] is None
    assert 0.0 < report["distance_m"] < 1.0
    logs = np.load(out["npz"])
    assert logs["robot_state"].shape == (len(logs["t"]), 37) and len(logs["t"]) >= 150
    assert logs["contact_forces"].shape[1] == 4 and logs["dcm_offset"].shape[1] == 2
    np.testing.assert_allclose(logs["robot_state"][-1, 4] - logs["robot_state"][0, 4],
                               report["distance_m"])
    page = out["html"].read_text()
    assert page.startswith("<!DOCTYPE html>") or "<html" in page[:200]
    assert "meshcat" in page.lower() and len(page) > 100_000
    graph = out["dot"].read_text()
    assert graph.startswith("digraph") and "oscillator_network" in graph


def test_gap_course_open_loop_falls_and_says_so(tmp_path):
    report_path = tmp_path / "gaps.json"
    main(["simulate", str(scenario_file("gaps_open_loop.yaml")), "--json", str(report_path)])
    report = json.loads(report_path.read_text())
    assert report["fell"] is True
    assert report["gaps_total"] == 4
    assert report["gaps_crossed"] < 4 and report["success_rate"] == report["gaps_crossed"] / 4


@pytest.mark.parametrize("args, message", [
    (["--set", "cpg.bogus=1"], "cpg.bogus: unknown key"),
    (["--set", "cpg.gait=gallop"], "unknown gait 'gallop'"),
    (["--set", "duration=-2"], "duration: must be > 0"),
    (["--set", "pd.kp=fast"], "pd.kp: expected a finite number"),
    (["--set", "model=missing/a1.urdf"], "model: model file not found"),
])
def test_bad_input_stops_before_simulating(tmp_path, capsys, args, message):
    report = tmp_path / "r.json"
    code = main(["simulate", str(scenario_file("flat_trot.yaml")), "--json", str(report), *args])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not report.exists()


def test_negative_duration_and_missing_scenario(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "-1"])
    assert e.value.code == 2 and "must be > 0" in capsys.readouterr().err
    assert main(["simulate", str(tmp_path / "none.yaml")]) == 2
    assert "scenario file not found" in capsys.readouterr().err
    assert main(["simulate", str(scenario_file("flat_trot.yaml")),
                 "--json", str(tmp_path / "no" / "dir" / "r.json")]) == 2
    assert "output folder does not exist" in capsys.readouterr().err


def test_console_script_is_installed():
    exe = shutil.which("dt-drake")
    assert exe is not None
    result = subprocess.run([exe, "simulate", "--help"], capture_output=True, text=True, check=True)
    assert "--duration" in result.stdout and "--graph" in result.stdout
