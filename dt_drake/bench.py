"""`dt-drake bench`: wall-clock microseconds per 1 ms physics step, median over several runs.

Cases, each simulated for `--seconds` after a fresh Initialize:
  plant      the A1 plant alone (same plant config, ground and in-plant PD) holding the standing pose
  diagram    the full open-loop trot Diagram (CPG + PF + IK + PD + sensors present, nothing pulled)
  sensors    the same, with every sensor port pulled at 100 Hz (as a policy's observation would)
Ratios are against `plant`.  Run on an otherwise idle machine; numbers go to docs/performance.md.
"""

from __future__ import annotations

import json
import statistics
import time

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from dt_drake import robot_state
from dt_drake.diagram import add_a1, build_locomotion_diagram
from dt_drake.scenario import Scenario, load_scenario
from dt_drake.terrain import TerrainMap, add_terrain_to_plant

SENSOR_PORTS = ("contact_forces", "foot_contact", "dcm_offset", "feet_gap_distances",
                "front_feet_gap_distances", "base_gap_distances", "feet_in_gap", "lidar",
                "height_scan")


def plant_alone(scenario: Scenario):
    """The plant with its PD holding the pose the trot diagram starts from."""
    reference = build_locomotion_diagram(scenario, sensors=False)
    x0 = reference.initial_robot_state()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(scenario.plant_config, builder)
    model = add_a1(plant, scenario)
    add_terrain_to_plant(plant, TerrainMap.build(scenario.terrain))
    plant.Finalize()
    desired = np.concatenate([x0[robot_state.JOINT_Q], np.zeros(12)])
    source = builder.AddSystem(ConstantVectorSource(desired))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(model))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    reference_x = np.empty(robot_state.SIZE)
    reference_x[reference.state_permutation] = x0
    plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(context), reference_x)
    return diagram, context


def full_diagram(scenario: Scenario, pull_sensors: bool):
    """The trot diagram; with `pull_sensors`, loggers pull every sensor port at 100 Hz."""
    if pull_sensors:
        d = build_locomotion_diagram(scenario, log_period=0.01, log_ports=SENSOR_PORTS)
    else:
        d = build_locomotion_diagram(scenario)
    return d.diagram, d.diagram.CreateDefaultContext()


def time_case(make, seconds: float, runs: int, dt: float) -> list[float]:
    samples = []
    for _ in range(runs):
        diagram, context = make()
        simulator = Simulator(diagram, context)
        simulator.Initialize()
        start = time.perf_counter()
        simulator.AdvanceTo(seconds)
        samples.append((time.perf_counter() - start) / (seconds / dt) * 1e6)
    return samples


def main(args) -> int:
    scenario = load_scenario(getattr(args, "scenario", None), ["cpg.gait=trot"]) \
        if getattr(args, "scenario", None) else Scenario()
    dt = scenario.plant_config.time_step
    cases = {
        "plant": lambda: plant_alone(scenario),
        "diagram": lambda: full_diagram(scenario, pull_sensors=False),
        "sensors": lambda: full_diagram(scenario, pull_sensors=True),
    }
    results = {}
    for name, make in cases.items():
        samples = time_case(make, args.seconds, args.runs, dt)
        results[name] = {"median_us_per_step": statistics.median(samples), "samples_us": samples}
    base = results["plant"]["median_us_per_step"]
    print(f"{'case':10s} {'us/step':>10s} {'x plant':>8s} {'x realtime':>11s}")
    for name, r in results.items():
        us = r["median_us_per_step"]
        r["ratio_to_plant"] = us / base
        r["realtime_factor"] = dt * 1e6 / us
        print(f"{name:10s} {us:10.1f} {us / base:8.3f} {r['realtime_factor']:11.2f}")
    print(f"(median of {args.runs} runs x {args.seconds} s simulated, {dt * 1e3:g} ms steps)")
    if getattr(args, "json", None):
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 0
