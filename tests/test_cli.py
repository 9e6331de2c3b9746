"""`dt-drake simulate` and `dt-drake plot`: outputs, the report's keys, the replay's follow camera,
figures whose strides match the report, and bad input stopped before any simulation."""

import base64
import json
import re
import shutil
import subprocess

import msgpack  # Meshcat's wire format (a dependency of ray, declared)
import numpy as np
import pytest

from dt_drake.analysis.plots import plot_run
from dt_drake.cli import main
from dt_drake.apps.plot_cli import load_log
from dt_drake.core.scenario import load_scenario
from tests.conftest import REPO, scenario_file

REPORT_KEYS = {"duration_s", "distance_m", "mean_forward_speed_mps", "min_base_height_m", "fell",
               "realtime_factor", "gait", "cot", "cv_stride_duration", "cv_stride_length",
               "mean_angular_velocity", "peak_force_n", "mean_force_excess_n",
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


def meshcat_commands(page: str) -> list[dict]:
    """The Meshcat commands a static replay embeds (msgpack, base64 in data: URLs)."""
    return [msgpack.unpackb(base64.b64decode(b), strict_map_key=False) for b in
            re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)]


SIM_FIGURES = {"footfall.png", "cpg.png", "drive.png", "base.png", "contact_forces.png",
               "dcm_offset.png"}


def test_replay_camera_follows_the_base(tmp_path):
    html, log = tmp_path / "r.html", tmp_path / "r.npz"
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "1.5",
                 "--html", str(html), "--log", str(log)]) == 0
    logs = np.load(log)
    base_end = logs["robot_state"][-1, 4:6]
    assert base_end[0] > 0.1  # it walked, so following matters
    # Every 50 Hz frame moves the scene (and the grid) by minus the base's horizontal position,
    # and the camera aims at the base's start.
    commands = meshcat_commands(html.read_text())
    tracks = {a["path"]: a["clip"]["tracks"] for c in commands if c["type"] == "set_animation"
              for a in c["animations"]}
    for path in ("/drake", "/Grid"):
        keys = next(tr["keys"] for tr in tracks[path] if tr["name"] == ".position")
        assert [k["time"] for k in keys] == list(range(76))  # 1.5 s at 50 frames/s
        np.testing.assert_allclose(keys[0]["value"], [0.0, 0.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(keys[-1]["value"], [*-base_end, 0.0], atol=1e-9)
    target = [c["value"] for c in commands if c["type"] == "set_target"][-1]  # three.js: y up
    np.testing.assert_allclose(target, [0.0, logs["robot_state"][0, 6], 0.0], atol=1e-9)


def test_plot_of_a_simulate_log_matches_the_report(tmp_path, capsys):
    report_path, log = tmp_path / "trot.json", tmp_path / "trot.npz"
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "3",
                 "--json", str(report_path), "--log", str(log),
                 "--plot", str(tmp_path / "sim_figs")]) == 0
    assert {p.name for p in (tmp_path / "sim_figs").iterdir()} == SIM_FIGURES
    assert np.load(log)["gaps"].shape == (0, 2)  # flat ground: no gaps, and the log says so
    capsys.readouterr()
    assert main(["plot", str(log)]) == 0  # default folder: beside the log
    out = capsys.readouterr().out
    assert f"wrote 6 figure(s) to {tmp_path / 'trot_plots'}" in out
    assert "skipped" not in out  # the open-loop drive is logged as well
    drive = np.load(log)
    np.testing.assert_array_equal(drive["mu"], np.tile(load_scenario(
        scenario_file("flat_trot.yaml")).drive.mu, (len(drive["t"]), 1)))
    assert {p.name for p in (tmp_path / "trot_plots").iterdir()} == SIM_FIGURES
    # The footfall figure's strides are the report's gait_per_stride, stride for stride.
    report = json.loads(report_path.read_text())
    strides = plot_run(load_log(log), tmp_path / "again").strides
    assert [s.label for s in strides] == report["gait_per_stride"]
    assert len(strides) >= 6 and [s.label for s in strides[-4:]] == ["trot"] * 4
    for a, b in zip(strides, strides[1:]):
        assert a.end == b.start  # consecutive FR strides tile the run
    durations = np.array([s.end - s.start for s in strides[-4:]])
    np.testing.assert_allclose(durations, 0.4, atol=0.03)  # the drive's 2.5 Hz stride


def test_plot_bad_input_stops_with_exit_2(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "none.npz")]) == 2
    assert "error: log file not found" in capsys.readouterr().err
    np.savez(tmp_path / "no_state.npz", t=np.arange(3.0), contact_forces=np.zeros((3, 4)))
    assert main(["plot", str(tmp_path / "no_state.npz")]) == 2
    assert "no 'robot_state' array in the log (keys: contact_forces, t)" in capsys.readouterr().err
    (tmp_path / "text.npz").write_text("not a zip archive")
    assert main(["plot", str(tmp_path / "text.npz")]) == 2
    assert "not a readable .npz log" in capsys.readouterr().err
    np.savez(tmp_path / "ok.npz", t=np.arange(3.0), robot_state=np.zeros((3, 37)))
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["plot", str(tmp_path / "ok.npz"), "--out", str(blocker / "figs")]) == 2
    assert "error: cannot create output folder" in capsys.readouterr().err
    report = tmp_path / "r.json"
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--json", str(report),
                 "--plot", str(blocker / "figs")]) == 2
    assert "error: cannot create output folder" in capsys.readouterr().err
    assert not report.exists()


def test_gap_course_open_loop_falls_and_the_measurement_stops_there(tmp_path):
    """The open-loop trot falls into a gap; simulated on, its report still measures only the
    time before the fall: CoT and strides are those of the log cut there, the figures mark it."""
    from dt_drake.core import a1
    from dt_drake.analysis import metrics
    from dt_drake.analysis.report import metrics_from_logs, signals_from_logs

    report_path, log = tmp_path / "gaps.json", tmp_path / "gaps.npz"
    assert main(["simulate", str(scenario_file("gaps_open_loop.yaml")), "--duration", "7",
                 "--continue-after-fall", "--json", str(report_path), "--log", str(log)]) == 0
    report = json.loads(report_path.read_text())
    assert report["fell"] is True and report["fall_cause"] == "base_height"
    assert 5.0 < report["fall_time_s"] < 6.5 and report["duration_s"] == pytest.approx(7.0)
    assert report["gaps_total"] == 4
    assert report["gaps_crossed"] < 4 and report["success_rate"] == report["gaps_crossed"] / 4
    logs = load_log(log)
    assert logs["fall_time_s"][0] == report["fall_time_s"] and logs["t"][-1] > 6.9
    before = {k: v[logs["t"] < report["fall_time_s"]] for k, v in logs.items()
              if k not in ("gaps", "fall_time_s", "fall_cause")}
    assert before["robot_state"][:, 6].min() >= a1.FALL_HEIGHT
    cut = metrics_from_logs(before, a1.TOTAL_MASS, [tuple(g) for g in logs["gaps"]])
    assert report["cot"] == pytest.approx(cut["cot"], rel=1e-3)  # the plant's mass, to rounding
    assert report["gait_per_stride"] == cut["gait_per_stride"]
    assert report["distance_m"] == pytest.approx(cut["distance_m"])
    # the whole log, the fall ignored, measures something else: the cut is what matters
    everything = metrics.episode_metrics(signals_from_logs(logs, a1.TOTAL_MASS),
                                         fall_height=-1.0, trunk_threshold=-1.0)
    assert everything["cot"] != pytest.approx(report["cot"], rel=0.05)
    result = plot_run(logs, tmp_path / "figs")
    assert result.fall == (report["fall_time_s"], "base_height")
    assert result.strides[-1].end <= report["fall_time_s"]


def test_a_fall_ends_the_run(tmp_path, capsys):
    report_path = tmp_path / "limp.json"
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "3",
                 "--set", "pd.kp=0", "--set", "pd.kd=0.5", "--json", str(report_path)]) == 0
    report = json.loads(report_path.read_text())
    assert report["fell"] is True and report["duration_s"] == report["fall_time_s"] < 1.5
    assert f"FELL at {report['fall_time_s']:.2f} s" in capsys.readouterr().out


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
    assert all(flag in result.stdout for flag in ("--duration", "--graph", "--plot"))
    result = subprocess.run([exe, "plot", "--help"], capture_output=True, text=True, check=True)
    assert "--out" in result.stdout


@pytest.mark.parametrize("args, message", [
    (["bench", "--runs", "0"], "--runs: expected a whole number >= 1, got '0'"),
    (["evaluate", str(REPO / "models/policies/flat_trot"), "--episodes", "0"], "whole number >= 1"),
    (["train", str(REPO / "training/configs/flat_trot.yaml"), "--n-envs", "0"],
     "whole number >= 1"),
])
def test_bad_counts_are_argument_errors(capsys, args, message):
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2 and message in capsys.readouterr().err


def test_play_checks_its_output_folder_before_simulating(capsys, monkeypatch):
    import dt_drake.diagrams.simulate

    def no_simulation(*args, **kwargs):
        raise AssertionError("play simulated before checking --html")

    monkeypatch.setattr(dt_drake.diagrams.simulate, "run_simulation", no_simulation)
    policy = str(REPO / "models/policies/flat_trot")
    assert main(["play", policy, "--html", "/nonexistent/replay.html"]) == 2
    assert "--html: output folder does not exist: /nonexistent" in capsys.readouterr().err


def _subcommands():
    import argparse

    from dt_drake.cli import build_parser

    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


def test_every_option_has_help_and_the_readme_synopses_list_them():
    from tests.test_readme import README

    commands = _subcommands()
    for name, parser in commands.items():
        for action in parser._actions:
            assert not action.option_strings or action.help, (name, action.option_strings)
    synopses = {line.split()[1]: line for line in README.read_text().splitlines()
                if line.startswith("dt-drake ") and " [--" in line}
    for name in ("simulate", "train", "experiment"):
        options = [a.option_strings[-1] for a in commands[name]._actions
                   if a.option_strings and a.option_strings[-1] != "--help"]
        missing = [o for o in options if f"[{o}" not in synopses[name]]
        assert not missing, (name, missing)


def test_simulate_takes_a_time_step_and_a_seed(capsys):
    from dt_drake.cli import build_parser
    from dt_drake.apps.cli_args import load_scenario_args

    args = build_parser().parse_args(["simulate", str(scenario_file("gaps_open_loop.yaml")),
                                      "--time-step", "0.005", "--seed", "3"])
    scenario = load_scenario_args(args)
    assert scenario.plant_config.time_step == 0.005
    assert scenario.terrain.seed == 3 and scenario.cpg.seed == 3
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--time-step", "0.003"]) == 2
    assert "plant_config.time_step: must divide the 0.01 s" in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["simulate", "diagrams/flat_trot.yaml", "--duration", "1e400"],
     "--duration: must be a finite number, got 1e400"),
    (["play", "models/policies/flat_trot", "--html", "r.html", "--duration", "inf"],
     "--duration: must be a finite number"),
])
def test_infinite_durations_are_refused(capsys, args, message):
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2 and message in capsys.readouterr().err


def test_version_and_a_missing_training_config(tmp_path, capsys):
    import dt_drake

    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out == f"dt-drake {dt_drake.__version__}\n"
    assert main(["train", str(tmp_path / "nope.yaml")]) == 2
    assert f"error: training config not found: {tmp_path / 'nope.yaml'}" in \
        capsys.readouterr().err


def test_plot_of_a_text_file_gives_no_advice_to_load_it_unsafely(tmp_path, capsys):
    (tmp_path / "text.npz").write_text("not a log\n")
    (tmp_path / "text.npy").write_text("not an array\n")
    for name in ("text.npz", "text.npy"):
        assert main(["plot", str(tmp_path / name)]) == 2
        err = capsys.readouterr().err
        assert "not a readable .npz log" in err and "pickle" not in err, err
