"""`dt-drake bench`: wall-clock microseconds per 1 ms physics step, median over several runs.

Cases, each simulated for `--seconds` after a fresh Initialize:
  plant        the A1 plant alone (same plant config, ground and in-plant PD)
               holding the standing pose
  plant_trot   the plant alone replaying the trot diagram's joint targets (a C++ trajectory source):
               the physics cost of the same stepping, without any of our systems
  diagram      the full open-loop trot Diagram
               (CPG + PF + IK + PD + sensors present, nothing pulled)
               in the held-drive mode (oscillators and IK once per 10 ms, one call per step)
  per_tick     the same Diagram with the oscillators, the drive's omega and the IK every 1 ms
               (`per_tick_cpg`, the reference the held mode is tested against)
  sensors      the same, with every sensor port (or those of --ports) pulled at 100 Hz by one
               consumer (as a policy's observation would be)
Runs are interleaved (case A, B, C, D, A, B, ...) so drifting machine load hits every case alike;
medians are reported, with ratios against `plant` and `plant_trot`.  What the sensors add to the
diagram is also measured from paired 0.5 s chunks (`sensor_overhead`), because whole-run ratios
drift with the machine's load.
"""

from __future__ import annotations

import json
import statistics
import time

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (ConstantVectorSource, LogVectorOutput, Multiplexer,
                                         TrajectorySource)
from pydrake.trajectories import PiecewisePolynomial

from dt_drake.core import robot_state
from dt_drake.core.config import CpgConfig, open_loop_trot, require
from dt_drake.builders.plant import add_a1, add_terrain_to_plant
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import Scenario, load_scenario
from dt_drake.core.terrain import TerrainConfig, TerrainMap


SENSOR_PORTS = ("contact_forces", "foot_contact", "dcm_offset", "feet_gap_distances",
                "front_feet_gap_distances", "base_gap_distances", "feet_in_gap", "lidar",
                "height_scan")


def trot_scenario() -> Scenario:
    """The open-loop trot on flat ground (`dt_drake.core.config.open_loop_trot`, the drive of
    diagrams/flat_trot.yaml), so the bench needs no file."""
    scenario = Scenario(cpg=CpgConfig(gait="trot"), drive=open_loop_trot(),
                        terrain=TerrainConfig(kind="flat"))
    scenario.validate()
    return scenario


def trot_targets(scenario: Scenario, seconds: float) -> PiecewisePolynomial:
    """The joint targets the trot diagram sends to the PD, sampled at every physics step."""
    d = build_locomotion_diagram(scenario, sensors=False,
                                 log_period=scenario.plant_config.time_step,
                                 log_ports=["joint_targets"])
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(seconds)
    log = d.extra["loggers"]["joint_targets"].FindLog(simulator.get_context())
    return PiecewisePolynomial.ZeroOrderHold(log.sample_times(), log.data())


def plant_alone(scenario: Scenario, targets: PiecewisePolynomial | None = None):
    """The plant with its PD holding the trot's start pose (or replaying `targets`)."""
    reference = build_locomotion_diagram(scenario, sensors=False)
    x0 = reference.initial_robot_state()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(scenario.plant_config, builder)
    model = add_a1(plant, scenario)
    add_terrain_to_plant(plant, TerrainMap.build(scenario.terrain))
    plant.Finalize()
    if targets is None:
        desired = np.concatenate([x0[robot_state.JOINT_Q], np.zeros(12)])
        source = builder.AddSystem(ConstantVectorSource(desired))
    else:
        source = builder.AddSystem(TrajectorySource(targets))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(model))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    reference_x = np.empty(robot_state.SIZE)
    reference_x[reference.state_permutation] = x0
    plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(context), reference_x)
    return diagram, context


def full_diagram(scenario: Scenario, pulled=(), per_tick: bool = False):
    """The trot diagram; with `pulled` port names, one consumer pulls those ports at 100 Hz.

    The consumer is a Multiplexer of the ports feeding one VectorLogSink, i.e. one reader of the
    whole observation as a policy is (nine loggers would add nine periodic events, about 1 us per
    event per physics step, to what is measured)."""
    d = build_locomotion_diagram(scenario, per_tick_cpg=per_tick)
    if not pulled:
        return d.diagram, d.diagram.CreateDefaultContext()
    unknown = [name for name in pulled if not d.diagram.HasOutputPort(name)]
    require(not unknown, "--ports", f"unknown port(s) {', '.join(unknown)}; sensor ports: "
            f"{', '.join(SENSOR_PORTS)}")
    builder = DiagramBuilder()
    locomotion = builder.AddSystem(d.diagram)
    ports = [locomotion.GetOutputPort(name) for name in pulled]
    mux = builder.AddSystem(Multiplexer([port.size() for port in ports]))
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    LogVectorOutput(mux.get_output_port(), builder, 0.01)
    diagram = builder.Build()
    return diagram, diagram.CreateDefaultContext()


def time_once(make, seconds: float, dt: float) -> float:
    diagram, context = make()
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(seconds)
    return (time.perf_counter() - start) / (seconds / dt) * 1e6


def sensor_overhead(scenario: Scenario, seconds: float, pulled=SENSOR_PORTS,
                    chunk: float = 0.5) -> dict:
    """What pulling the sensors adds to the diagram's step, from paired chunks.

    The `diagram` and `sensors` simulations advance side by side in chunks of `chunk` simulated
    seconds, alternating which goes first (ABBA), so both see the same machine load within a
    second; whole-run ratios on this VM drift by +-10 % from run to run.  Both follow the same
    open-loop trajectory (the sensors feed nothing back), so each pair of chunks steps through the
    same physics.  Each switch restarts a simulation with cold caches, which costs the larger
    sensors diagram more: 50 ms chunks read 2-4 points higher than 0.5 s chunks, hence 0.5 s."""
    simulators = []
    for ports in ((), pulled):
        simulator = Simulator(*full_diagram(scenario, ports))
        simulator.Initialize()
        simulators.append(simulator)
    spent = [[], []]
    n = max(int(round(seconds / chunk)), 2)
    for k in range(n):
        t = (k + 1) * chunk
        for i in ((0, 1) if k % 2 == 0 else (1, 0)):
            start = time.perf_counter()
            simulators[i].AdvanceTo(t)
            spent[i].append(time.perf_counter() - start)
    ratios = sorted(s / d - 1.0 for d, s in zip(*spent))
    return {"added": sum(spent[1]) / sum(spent[0]) - 1.0, "chunks": n, "chunk_s": chunk,
            "seconds": n * chunk, "quartiles": (ratios[n // 4], ratios[(3 * n) // 4])}


def pull_breakdown(scenario: Scenario, seconds: float, pulled=SENSOR_PORTS) -> dict:
    """Median microseconds inside each sensor computation, timed in the `sensors` run itself
    (pulled at 100 Hz between physics steps, so with the caches as the real run leaves them).

    Wraps the computations of the sensor LeafSystems with timers for one run, then restores
    them; the time outside them (the simulator's calls into Python, the C++ slices) is not
    included."""
    from dt_drake.systems import contact_sensor, dcm_estimator, gap_sensor
    targets = [(contact_sensor._ContactReadings, "_calc_readings", "contact"),
               (dcm_estimator._DcmEstimate, "_calc", "dcm"),
               (gap_sensor._GapFeatures, "_calc_distances_and_flags", "gap distances and flags"),
               (gap_sensor._GapFeatures, "_calc_lidar", "lidar"),
               (gap_sensor._GapFeatures, "_calc_height_scan", "height_scan")]
    times = {label: [] for _, _, label in targets}

    def timed(fn, label):
        def wrapper(*args):
            start = time.perf_counter()
            fn(*args)
            times[label].append(time.perf_counter() - start)
        return wrapper

    originals = [(cls, name, getattr(cls, name)) for cls, name, _ in targets]
    try:
        for (cls, name, label), (_, _, fn) in zip(targets, originals):
            setattr(cls, name, timed(fn, label))
        time_once(lambda: full_diagram(scenario, pulled), seconds,
                  scenario.plant_config.time_step)
    finally:
        for cls, name, fn in originals:
            setattr(cls, name, fn)
    medians = {label: statistics.median(v) * 1e6 for label, v in times.items() if v}
    print("inside each sensor computation, us per pull (median): " +
          ", ".join(f"{label} {us:.0f}" for label, us in medians.items()) +
          f"; sum {sum(medians.values()):.0f}")
    return medians


def main(args) -> int:
    scenario = load_scenario(args.scenario) if getattr(args, "scenario", None) else \
        trot_scenario()
    dt = scenario.plant_config.time_step
    pulled = tuple(args.ports.split(",")) if getattr(args, "ports", None) else SENSOR_PORTS
    full_diagram(scenario, pulled)  # a bad --ports fails here, before any timing
    targets = trot_targets(scenario, args.seconds)
    cases = {
        "plant": lambda: plant_alone(scenario),
        "plant_trot": lambda: plant_alone(scenario, targets),
        "diagram": lambda: full_diagram(scenario),
        "per_tick": lambda: full_diagram(scenario, per_tick=True),
        "sensors": lambda: full_diagram(scenario, pulled),
    }
    samples = {name: [] for name in cases}
    for _ in range(args.runs):
        for name, make in cases.items():
            samples[name].append(time_once(make, args.seconds, dt))
    results = {name: {"median_us_per_step": statistics.median(v), "samples_us": v}
               for name, v in samples.items()}
    plant, trot = (results[k]["median_us_per_step"] for k in ("plant", "plant_trot"))
    print(f"{'case':12s} {'us/step':>9s} {'x plant':>8s} {'x plant_trot':>13s} {'x realtime':>11s}")
    for name, r in results.items():
        us = r["median_us_per_step"]
        r.update(ratio_to_plant=us / plant, ratio_to_plant_trot=us / trot,
                 realtime_factor=dt * 1e6 / us)
        print(f"{name:12s} {us:9.1f} {us / plant:8.3f} {us / trot:13.3f} "
              f"{r['realtime_factor']:11.2f}")
    overhead = sensor_overhead(scenario, args.runs * args.seconds, pulled)
    results["sensor_overhead"] = overhead
    print(f"sensors add {overhead['added']:+.1%} to the diagram's step ({overhead['chunks']} "
          f"paired {overhead['chunk_s'] * 1e3:g} ms chunks over {overhead['seconds']:g} s; "
          f"the middle half of the chunks' ratios lies in {overhead['quartiles'][0]:+.1%} to "
          f"{overhead['quartiles'][1]:+.1%})")
    print(f"(median of {args.runs} interleaved runs x {args.seconds} s simulated, "
          f"{dt * 1e3:g} ms steps, open-loop trot of diagrams/flat_trot.yaml's drive)")
    if getattr(args, "breakdown", False):
        results["pull_breakdown_us"] = pull_breakdown(scenario, args.seconds, pulled)
    if getattr(args, "json", None):
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 0
