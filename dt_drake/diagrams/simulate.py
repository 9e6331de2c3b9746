"""Run a scenario's Diagram in a Simulator and turn its logged ports into a report."""

from __future__ import annotations

import dataclasses as dc
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from dt_drake.core import robot_state
from dt_drake.analysis import metrics
from dt_drake.diagrams.locomotion import LocomotionDiagram, build_locomotion_diagram
from dt_drake.core.scenario import Scenario


@dc.dataclass
class SimulationResult:
    report: dict
    logs: dict[str, np.ndarray]  # "t" plus one (N, size) array per exported port
    diagram: LocomotionDiagram
    html: str | None = None


def make_meshcat():
    """A Meshcat bound to localhost on a free port (never all interfaces)."""
    from pydrake.geometry import Meshcat, MeshcatParams

    return Meshcat(MeshcatParams(host="localhost", port=None))


# The replay's camera, relative to the robot's base at the start (m, Drake's z-up world): beside
# and a little ahead of the robot, looking at its base (a side view, as the paper's snapshots).
FOLLOW_CAMERA_OFFSET = (0.8, -2.0, 0.6)
# Scene-tree paths `follow_base` moves: every Drake geometry, and the grid.
FOLLOW_PATHS = ("/drake", "/Grid")


def follow_base(meshcat, logs: dict) -> np.ndarray:
    """Keep the robot in view in the recorded replay of `meshcat` (call before StopRecording).

    The static HTML's camera cannot follow the robot: Meshcat's orbit controls re-aim the camera at
    a fixed target on every render, and that target is not part of the scene tree, so no recorded
    animation can move it (moving /Cameras/default only moves the eye, which then turns back to the
    start).  Instead every recorded frame translates the whole scene (all Drake geometry and the
    grid) by minus the base's horizontal position, so the base stays at the world origin under a
    fixed camera, aimed at it from FOLLOW_CAMERA_OFFSET: a camera that follows the base in x and y.
    Orbiting and zooming in the browser still work, around the robot.

    Returns the (frames, 2) horizontal offsets recorded (frame k at k / fps s), empty when there is
    no robot_state log.
    """
    from pydrake.math import RigidTransform

    x, t = logs.get("robot_state"), logs.get("t")
    if x is None or t is None or len(t) == 0:
        return np.zeros((0, 2))
    recording = meshcat.get_mutable_recording()
    fps = recording.frames_per_second()
    base = x[:, robot_state.POS]
    times = np.arange(int(np.floor(t[-1] * fps + 1e-6)) + 1) / fps
    offsets = -np.column_stack([np.interp(times, t, base[:, 0]), np.interp(times, t, base[:, 1])])
    for k, (dx, dy) in enumerate(offsets):
        X = RigidTransform([dx, dy, 0.0])
        for path in FOLLOW_PATHS:
            recording.SetTransform(k, path, X)
    target = np.array([0.0, 0.0, float(base[0, 2])])
    meshcat.SetCameraPose(target + np.asarray(FOLLOW_CAMERA_OFFSET), target)
    return offsets


def collect_logs(d: LocomotionDiagram, context) -> dict[str, np.ndarray]:
    logs = {}
    for name, logger in d.extra["loggers"].items():
        log = logger.FindLog(context)
        logs.setdefault("t", log.sample_times().copy())
        logs[name] = log.data().T.copy()
    return logs


def basic_report(scenario: Scenario, logs: dict, wall_s: float, sim_time: float) -> dict:
    """The run's summary.  A fall (metrics.find_fall: base below a1.FALL_HEIGHT or the trunk on
    the ground) ends the measurement: distance, speed and height are those before it."""
    x, t = logs["robot_state"], logs["t"]
    fall = metrics.find_fall(t, x[:, robot_state.POS][:, 2], logs.get("trunk_contact_force")) \
        if len(t) else None
    measured = slice(None) if fall is None else t < fall[0]
    base = x[measured, robot_state.POS]
    # the metrics' own measure of time: up to the last sample before the fall
    measured_s = (float(sim_time) if fall is None
                  else float(t[measured][-1] - t[0]) if len(base) else 0.0)
    distance = float(base[-1, 0] - base[0, 0]) if len(base) else 0.0
    return {
        "gait": scenario.cpg.gait,
        "physics_step_s": scenario.plant_config.time_step,
        "duration_s": float(sim_time),
        "distance_m": distance,
        "lateral_drift_m": float(base[-1, 1] - base[0, 1]) if len(base) else 0.0,
        "mean_forward_speed_mps": distance / measured_s if measured_s > 0 else 0.0,
        "min_base_height_m": float(base[:, 2].min()) if len(base) else float("nan"),
        "fell": fall is not None,
        "fall_time_s": None if fall is None else fall[0],
        "fall_cause": None if fall is None else fall[1],
        "realtime_factor": float(sim_time) / wall_s if wall_s > 0 else float("inf"),
        "wall_time_s": wall_s,
    }


def fallen(d: LocomotionDiagram, context) -> bool:
    """Whether the robot has fallen now, by metrics.find_fall's test on the ports it logs."""
    z = d.port("robot_state").Eval(context)[robot_state.POS][2:3]
    trunk = (d.port("trunk_contact_force").Eval(context)
             if d.diagram.HasOutputPort("trunk_contact_force") else None)
    return metrics.find_fall([context.get_time()], z, trunk) is not None


def run_simulation(scenario: Scenario, *, html: bool = False, drive: str | None = None,
                   stop_at_fall: bool = True) -> SimulationResult:
    """Build, simulate `scenario.duration` seconds, and report.

    The drive is the scenario's policy when `scenario.policy` is set, else its open-loop drive.
    A fall ends the run at the first logged sample that shows it (checked every
    `scenario.log_period`, the samples the metrics read), unless `stop_at_fall` is False: then
    it simulates on, and the report still measures only the time before the fall.  A solver
    failure inside Drake does not escape as a traceback: the run stops there and the report
    carries `error` with what happened.
    """
    drive = drive or ("policy" if scenario.policy else "open_loop")
    meshcat = make_meshcat() if html else None
    d = build_locomotion_diagram(scenario, drive=drive, meshcat=meshcat,
                                 log_period=scenario.log_period)
    simulator = Simulator(d.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    visualizer = d.extra.get("visualizer")
    if visualizer is not None:
        visualizer.StartRecording()
    error = None
    start = time.perf_counter()
    try:
        simulator.Initialize()
        ticks = int(np.floor(scenario.duration / scenario.log_period + 1e-9))
        for k in range(1, ticks + 1):
            simulator.AdvanceTo(k * scenario.log_period)
            if stop_at_fall and fallen(d, context):
                break
        else:
            simulator.AdvanceTo(scenario.duration)
    except RuntimeError as e:
        error = f"simulation stopped at t = {context.get_time():.3f} s: {e}"
    wall = time.perf_counter() - start
    logs = collect_logs(d, context)
    # d.scenario: with a policy, the CPG it was trained with is the gait that ran.
    report = basic_report(d.scenario, logs, wall, context.get_time())
    from dt_drake.analysis.report import add_metrics, schedule_report, signals_from_logs

    report.update(add_metrics(d, logs, report))
    if "schedule" in logs and "contact_forces" in logs:
        mass = d.plant.CalcTotalMass(d.plant.CreateDefaultContext())
        signals = signals_from_logs(logs, mass)
        if report["fell"]:
            signals = signals.window(-np.inf, report["fall_time_s"])
        report["schedule"] = schedule_report(signals, logs["schedule"])
    if error:
        report["error"] = error
    page = None
    if visualizer is not None:
        follow_base(meshcat, logs)
        visualizer.StopRecording()
        visualizer.PublishRecording()
        page = meshcat.StaticHtml()
    return SimulationResult(report, logs, d, page)


def save_logs(path: str | Path, logs: dict, gaps=None, fall=None) -> None:
    """The logs as an .npz; with `gaps` (the terrain's (x_start, x_end) list, [] on flat ground)
    also a (k, 2) `gaps` array, so the log alone can shade them (dt-drake plot); with `fall`
    ((time, cause) of the report's fall) `fall_time_s` (1,) and `fall_cause` (1,) arrays, so
    the figures mark where the measurement stopped."""
    arrays = dict(logs)
    if gaps is not None:
        arrays["gaps"] = np.asarray(gaps, dtype=float).reshape(-1, 2)
    if fall is not None:
        arrays["fall_time_s"] = np.array([float(fall[0])])
        arrays["fall_cause"] = np.array([str(fall[1])])
    np.savez_compressed(path, **arrays)
