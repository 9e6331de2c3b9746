"""Run a scenario's Diagram in a Simulator and turn its logged ports into a report."""

from __future__ import annotations

import dataclasses as dc
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from dt_drake import a1, robot_state
from dt_drake.diagram import LocomotionDiagram, build_locomotion_diagram
from dt_drake.scenario import Scenario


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


def collect_logs(d: LocomotionDiagram, context) -> dict[str, np.ndarray]:
    logs = {}
    for name, logger in d.extra["loggers"].items():
        log = logger.FindLog(context)
        logs.setdefault("t", log.sample_times().copy())
        logs[name] = log.data().T.copy()
    return logs


def basic_report(scenario: Scenario, logs: dict, wall_s: float, sim_time: float) -> dict:
    x = logs["robot_state"]
    base = x[:, robot_state.POS]
    min_height = float(base[:, 2].min()) if len(base) else float("nan")
    duration = float(sim_time)
    distance = float(base[-1, 0] - base[0, 0]) if len(base) else 0.0
    return {
        "gait": scenario.cpg.gait,
        "physics_step_s": scenario.plant_config.time_step,
        "duration_s": duration,
        "distance_m": distance,
        "lateral_drift_m": float(base[-1, 1] - base[0, 1]) if len(base) else 0.0,
        "mean_forward_speed_mps": distance / duration if duration > 0 else 0.0,
        "min_base_height_m": min_height,
        "fell": bool(min_height < a1.FALL_HEIGHT),
        "realtime_factor": duration / wall_s if wall_s > 0 else float("inf"),
        "wall_time_s": wall_s,
    }


def run_simulation(scenario: Scenario, *, html: bool = False, drive: str | None = None
                   ) -> SimulationResult:
    """Build, simulate `scenario.duration` seconds, and report.

    The drive is the scenario's policy when `scenario.policy` is set, else its open-loop drive.
    A solver failure inside Drake does not escape as a traceback: the run stops there and the
    report carries `error` with what happened.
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
        simulator.AdvanceTo(scenario.duration)
    except RuntimeError as e:
        error = f"simulation stopped at t = {context.get_time():.3f} s: {e}"
    wall = time.perf_counter() - start
    logs = collect_logs(d, context)
    # d.scenario: with a policy, the CPG it was trained with is the gait that ran.
    report = basic_report(d.scenario, logs, wall, context.get_time())
    from dt_drake.analysis.report import add_metrics

    report.update(add_metrics(d, logs, report))
    if error:
        report["error"] = error
    page = None
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
        page = meshcat.StaticHtml()
    return SimulationResult(report, logs, d, page)


def save_logs(path: str | Path, logs: dict) -> None:
    np.savez_compressed(path, **logs)
