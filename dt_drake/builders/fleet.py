"""The batched engine's Diagram: N A1s in one MultibodyPlant, each on its own terrain lane, driven
by the locomotion systems sized for N robots.

    mu, omega (4 N) ──> OscillatorNetwork(N) ──cpg_trajectory──> PatternFormation(N) ──joint_targets
    x_offset (4 N) ───────────────────────────────────────────────┘            (24 N) │
        Demultiplexer ──24 each──> plant desired state of robot 0 .. N-1 <────────────┘
    plant state ──> RobotStates ──robot_state (37 N)──> LaneGapSensor (gap terrains)
    contact results ──> ContactSensor(models) ──contact_forces (4 N), trunk_contact_force (N)

Why: one robot per Diagram pays the Python around the plant (the period's CPG, pattern formation
and IK, the per-physics-step target pick, sensors) once per robot; here each of those is one
call for all N robots, and the plant's cost per robot does not grow with N (docs/performance.md).
The field's engines are built this way (many robots in one simulation).

Lanes: the terrain is a pool of lanes, each a `TerrainMap` of its own seed (and gap widths)
placed side by side along y, `lane_spacing` apart, with one floor (or flat ground) for all.
More lanes than robots: a reset puts a robot on a free lane by setting its state and the gap
sensor's lane parameter in the context, so nothing is rebuilt during training.  Robot-robot
contact is filtered out; robots start on their lanes' run-ups, `lane_spacing` apart.

Exported ports: inputs mu, omega, x_offset (4 N each); outputs cpg_state (16 N), joint_targets
(24 N), robot_state (37 N), applied_torques (12 N), contact_forces (4 N), foot_contact (4 N),
trunk_contact_force (N), and on gap terrain feet_gap_distances (8 N), feet_in_gap (4 N),
base_gap_distances (2 N), front_feet_gap_distances (4 N).  The held-drive mode only (the drive
changes every 10 ms), the physics step of the scenario's plant config.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput

from dt_drake.core import a1, rates, robot_state
from dt_drake.builders.plant import add_a1, add_terrain_to_plant, initial_robot_state, \
    robot_state_permutation
from dt_drake.core.scenario import Scenario
from dt_drake.systems.contact_sensor import ContactSensor
from dt_drake.systems.lane_gap_sensor import LaneGapSensor
from dt_drake.systems.oscillator_network import OscillatorNetwork
from dt_drake.systems.pattern_formation import PatternFormation
from dt_drake.systems.robot_states import RobotStates
from dt_drake.core.terrain import TerrainMap

# Lanes of a flat fleet: far enough apart that a robot drifting sideways meets no other.
FLAT_LANE_SPACING = 3.0
# Between two gap lanes: the platforms' lateral width plus this much floor.
GAP_LANE_MARGIN = 0.5


def lane_spacing(scenario: Scenario) -> float:
    return lane_spacing_of(scenario.terrain)


def lane_spacing_of(terrain) -> float:
    """Centre-to-centre distance of two lanes of this terrain config."""
    return FLAT_LANE_SPACING if terrain.kind == "flat" else terrain.lateral_width + GAP_LANE_MARGIN


@dc.dataclass
class Fleet:
    """The built batched Diagram and handles to its parts."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: object
    models: list  # the A1 model instances, robot order
    oscillators: OscillatorNetwork
    pattern: PatternFormation
    contact: ContactSensor
    gaps: LaneGapSensor | None  # None on flat terrain
    lanes: list[TerrainMap]
    lane_y: np.ndarray  # (lanes,) y of each lane's centre line
    state_index: np.ndarray  # (N, 37) plant state index of each robot's robot_state entries
    scenario: Scenario
    loggers: dict = dc.field(default_factory=dict)  # port name -> VectorLogSink (log_period)

    @property
    def num_robots(self) -> int:
        return len(self.models)

    def port(self, name: str):
        return self.diagram.GetOutputPort(name)

    def lane_state(self, x: np.ndarray, lane: int) -> np.ndarray:
        """A robot_state (world) moved from lane 0's frame (y = 0) onto `lane`."""
        x = np.array(x, dtype=float)
        x[robot_state.POS.start + 1] += self.lane_y[lane]
        return x

    def set_robot_state(self, context, robot: int, x: np.ndarray) -> None:
        """Write robot `robot`'s robot_state (37, world) into the plant state in `context`."""
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        q = self.plant.GetPositionsAndVelocities(plant_context)
        q[self.state_index[robot]] = x
        self.plant.SetPositionsAndVelocities(plant_context, q)

    def set_cpg_state(self, context, robot: int, cpg_state: np.ndarray) -> None:
        self.oscillators.set_state(self.oscillators.GetMyMutableContextFromRoot(context),
                                   cpg_state, robot=robot)

    def set_lane(self, context, robot: int, lane: int) -> None:
        if self.gaps is not None:
            self.gaps.set_lane(context, robot, lane)


def build_fleet(scenario: Scenario, num_robots: int, lanes: list[TerrainMap] | None = None,
                log_period: float | None = None) -> Fleet:
    """The batched Diagram of `num_robots` A1s on `lanes` (gap terrain: at least one TerrainMap
    per robot, all of the scenario's terrain kind; flat terrain: None, one lane per robot).
    With `log_period`, joint_targets and robot_state get VectorLogSinks (`Fleet.loggers`)."""
    scenario.validate()
    if num_robots < 1:
        raise ValueError(f"num_robots must be >= 1, got {num_robots}")
    flat = scenario.terrain.kind == "flat"
    if flat:
        lanes = [TerrainMap.build(scenario.terrain)] * num_robots
    elif not lanes or len(lanes) < num_robots:
        raise ValueError(f"a gap fleet of {num_robots} robots needs at least as many lanes, got "
                         f"{len(lanes or [])}")
    builder = DiagramBuilder()
    plant, scene_graph, models, lane_y = add_fleet_plant(builder, scenario, num_robots, lanes)
    index = np.stack([robot_state_permutation(plant, m) for m in models])

    states = builder.AddNamedSystem("robot_states", RobotStates(
        index, plant.num_multibody_states()))
    builder.Connect(plant.get_state_output_port(), states.get_input_port())
    osc = builder.AddNamedSystem("oscillator_network", OscillatorNetwork(
        scenario.cpg, drive_period=rates.CONTROL_DT, num_robots=num_robots))
    pattern = builder.AddNamedSystem("pattern_formation", PatternFormation(
        scenario.pattern, osc, scenario.plant_config.time_step))
    builder.Connect(osc.GetOutputPort("cpg_trajectory"), pattern.GetInputPort("cpg_trajectory"))
    split = builder.AddNamedSystem("joint_targets_per_robot", Demultiplexer(24 * num_robots, 24))
    builder.Connect(pattern.GetOutputPort("joint_targets"), split.get_input_port(0))
    for k, model in enumerate(models):
        builder.Connect(split.get_output_port(k), plant.get_desired_state_input_port(model))
    contact = builder.AddNamedSystem("contact_sensor", ContactSensor(plant, models=models))
    builder.Connect(plant.get_contact_results_output_port(),
                    contact.GetInputPort("contact_results"))
    gaps = None
    outputs = {"cpg_state": osc.GetOutputPort("cpg_state"),
               "joint_targets": pattern.GetOutputPort("joint_targets"),
               "robot_state": states.get_output_port(),
               "applied_torques": plant.get_net_actuation_output_port()}
    for name in ("contact_forces", "foot_contact", "trunk_contact_force"):
        outputs[name] = contact.GetOutputPort(name)
    if not flat:
        gaps = builder.AddNamedSystem("gap_sensor", LaneGapSensor(lanes, lane_y, num_robots))
        builder.Connect(states.get_output_port(), gaps.GetInputPort("robot_state"))
        for i in range(gaps.num_output_ports()):
            port = gaps.get_output_port(i)
            outputs[port.get_name()] = port
    builder.ExportInput(osc.GetInputPort("mu"), "mu")
    builder.ExportInput(osc.GetInputPort("omega"), "omega")
    builder.ExportInput(pattern.GetInputPort("x_offset"), "x_offset")
    for name, port in outputs.items():
        builder.ExportOutput(port, name)
    loggers = {name: LogVectorOutput(outputs[name], builder, log_period)
               for name in ("joint_targets", "robot_state")} if log_period else {}
    diagram = builder.Build()
    diagram.set_name("dt_drake_fleet")
    fleet = Fleet(diagram, plant, scene_graph, models, osc, pattern, contact, gaps, list(lanes),
                  lane_y, index, scenario, loggers)
    # Default pose: each robot standing on the run-up of lane k (the env resets them anyway).
    x0 = initial_robot_state(scenario, osc.default_state)
    for k, model in enumerate(models):
        x = fleet.lane_state(x0, k)
        plant.SetDefaultFloatingBaseBodyPose(plant.GetBodyByName(a1.BASE_LINK, model),
                                             RigidTransform(x[robot_state.POS]))
        for name, q in zip(a1.JOINT_NAMES, x[robot_state.JOINT_Q]):
            plant.GetJointByName(name, model).set_default_angle(q)
    return fleet


def add_fleet_plant(builder, scenario: Scenario, num_robots: int, lanes: list[TerrainMap]):
    """(plant, scene_graph, models, lane_y): the scenario's plant with `num_robots` A1s (in-plant
    PD) and the lanes side by side (flat: one ground), finalised, robot-robot contact filtered."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    models = [add_a1(plant, scenario, prefix=f"robot{k}") for k in range(num_robots)]
    lane_y = np.arange(len(lanes)) * lane_spacing(scenario)
    if scenario.terrain.kind == "flat":
        add_terrain_to_plant(plant, lanes[0])
    else:
        for j, (lane, y) in enumerate(zip(lanes, lane_y)):
            add_terrain_to_plant(plant, lane, lane=j, y=float(y))
        _add_floor_box(plant, lanes, lane_y)
    plant.Finalize()
    _filter_robot_robot_contact(plant, scene_graph, models)
    return plant, scene_graph, models, lane_y


def _add_floor_box(plant, lanes, lane_y) -> None:
    """The gaps' floor under every lane, as one box whose top is the floor (z = -depth).  Not a
    half-space as in the single-robot plant: a half-space's unbounded box among many anchored
    boxes crashed Drake's proximity engine when it copied its broad phase (a segfault in
    CreateDefaultContext with 32 lanes of 4 gaps; 16 lanes built); the top face is the same
    contact."""
    from pydrake.geometry import Box as DrakeBox
    from pydrake.multibody.plant import CoulombFriction

    mu = lanes[0].config.friction
    x0 = min(lane.x_min for lane in lanes) - 5.0
    x1 = max(lane.x_max for lane in lanes) + 5.0
    width = float(lane_y[-1] - lane_y[0]) + 2 * lane_spacing_of(lanes[0].config)
    size = (x1 - x0, width, 1.0)
    X = RigidTransform([(x0 + x1) / 2, float(lane_y[-1] + lane_y[0]) / 2,
                        lanes[0].floor_z - size[2] / 2])
    plant.RegisterCollisionGeometry(plant.world_body(), X, DrakeBox(*size), "terrain_floor",
                                    CoulombFriction(mu, mu))
    plant.RegisterVisualGeometry(plant.world_body(), X, DrakeBox(*size), "terrain_floor_visual",
                                 np.array([0.25, 0.25, 0.28, 1.0]))


def _filter_robot_robot_contact(plant, scene_graph, models) -> None:
    """No contact between two robots (each keeps its own contacts with the terrain)."""
    sets = [plant.CollectRegisteredGeometries([plant.get_body(b)
                                               for b in plant.GetBodyIndices(m)])
            for m in models]
    declaration = CollisionFilterDeclaration()
    for i in range(len(sets)):
        for j in range(i + 1, len(sets)):
            declaration.ExcludeBetween(sets[i], sets[j])
    scene_graph.collision_filter_manager().Apply(declaration)
