"""The A1 plant of every Diagram: the model, the terrain, the robot_state layout, the start pose.

`add_a1_plant` adds a MultibodyPlant (the scenario's plant config) with the A1 (`add_a1`: the
scenario's model, in-plant PD gains or none) and the terrain (`add_terrain_to_plant`), finalised,
plus a C++ MatrixGain that permutes the plant state into `dt_drake.core.robot_state`'s layout.  The
simulation Diagram (`dt_drake.diagrams.locomotion`), the simulated robot (`dt_drake.diagrams.sim_robot`) and the bench
build their plants with it.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.primitives import MatrixGain

from dt_drake.core import a1, cpg, kinematics, robot_state
from dt_drake.core.config import ConfigError
from dt_drake.core.scenario import Scenario
from dt_drake.core.terrain import TerrainMap


@dc.dataclass
class A1Plant:
    """Handles to the plant `add_a1_plant` added."""

    plant: MultibodyPlant
    scene_graph: object
    model: object  # the A1's model instance
    terrain: TerrainMap
    state_permutation: np.ndarray  # plant state index of each robot_state entry
    robot_state: object  # the layout MatrixGain's output port (37, dt_drake.core.robot_state)


def add_a1_plant(builder, scenario, *, pd_gains: bool = True, plant_name: str | None = None,
                 layout_name: str = "robot_state_layout") -> A1Plant:
    """The scenario's plant with the A1 (`add_a1`) and its terrain, finalised, and the
    robot_state layout (a MatrixGain named `layout_name`)."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    if plant_name:
        plant.set_name(plant_name)
    model = add_a1(plant, scenario, pd_gains=pd_gains)
    terrain = TerrainMap.build(scenario.terrain)
    add_terrain_to_plant(plant, terrain)
    plant.Finalize()
    perm = robot_state_permutation(plant)
    layout = builder.AddNamedSystem(layout_name, MatrixGain(np.eye(robot_state.SIZE)[perm]))
    builder.Connect(plant.get_state_output_port(), layout.get_input_port())
    return A1Plant(plant, scene_graph, model, terrain, perm, layout.get_output_port())


def robot_state_permutation(plant: MultibodyPlant, model=None) -> np.ndarray:
    """perm[i] = plant state index of robot_state entry i (of the A1 `model` when the plant
    holds several, the batched engine's)."""
    def named(get, name):
        return get(name) if model is None else get(name, model)

    trunk = named(plant.GetBodyByName, a1.BASE_LINK)
    if not trunk.is_floating_base_body():
        raise ConfigError(f"model: body {a1.BASE_LINK!r} must be a free (floating) body")
    nq = plant.num_positions()
    q0, v0 = trunk.floating_positions_start(), nq + trunk.floating_velocities_start_in_v()
    perm = list(range(q0, q0 + 7)) + [0] * 12 + list(range(v0, v0 + 6)) + [0] * 12
    for i, name in enumerate(a1.JOINT_NAMES):
        joint = named(plant.GetJointByName, name)
        perm[7 + i] = joint.position_start()
        perm[25 + i] = nq + joint.velocity_start()
    perm = np.array(perm)
    if model is not None:
        return perm
    if plant.num_multibody_states() != robot_state.SIZE or len(set(perm)) != robot_state.SIZE:
        raise ConfigError("model: expected a floating base plus the 12 A1 joints "
                          f"({robot_state.SIZE} states), got {plant.num_multibody_states()}")
    return perm


def _actuators(plant: MultibodyPlant, model) -> list:
    """The joint actuators of `model` (GetJointActuatorIndices(model) needs a finalised plant)."""
    return [i for i in plant.GetJointActuatorIndices()
            if plant.get_joint_actuator(i).model_instance() == model]


def _actuator_order(plant: MultibodyPlant, model) -> list[str]:
    return [plant.get_joint_actuator(i).joint().name() for i in _actuators(plant, model)]


def add_a1(plant: MultibodyPlant, scenario: Scenario, pd_gains: bool = True, prefix: str = ""):
    """Parse the A1 and, with `pd_gains`, give every actuator the scenario's in-plant PD gains;
    returns the model instance.  Without gains the actuation input drives the joints (Drake
    ignores it for PD-controlled actuators whose desired-state port is unconnected).  `prefix`
    scopes the model's name (several A1s in one plant: the batched engine)."""
    path = scenario.model or str(a1.model_path())
    try:
        (model,) = Parser(plant, model_name_prefix=prefix).AddModels(path)
    except (RuntimeError, ValueError) as e:
        raise ConfigError(f"model: cannot load {path}: {e}") from None
    order = _actuator_order(plant, model)
    if order != list(a1.JOINT_NAMES):
        raise ConfigError(f"model: actuators must drive {list(a1.JOINT_NAMES)} in this order, "
                          f"got {order}")
    if not pd_gains:
        return model
    gains = PdControllerGains(p=scenario.pd.kp, d=scenario.pd.kd)
    for i in _actuators(plant, model):
        plant.get_mutable_joint_actuator(i).set_controller_gains(gains)
    return model


def initial_robot_state(scenario, cpg_state: np.ndarray, joint_q=None,
                        base_height: float = 0.0) -> np.ndarray:
    """Standing at the IK of the pattern's first foot targets for `cpg_state` (or at `joint_q`),
    the feet (sphere bottoms) 2 mm above the ground unless `base_height` is given."""
    if joint_q is not None and len(joint_q):
        q = np.asarray(joint_q, dtype=float)
    else:
        p = scenario.pattern
        feet = cpg.foot_targets(cpg_state, np.asarray(scenario.drive.x_offset, float),
                                step_length=p.step_length, height=p.height,
                                clearance=p.ground_clearance, penetration=p.ground_penetration)
        q = kinematics.leg_ik(feet)[0].ravel()
    height = base_height or (-kinematics.leg_fk(q)[:, 2].min() + a1.FOOT_RADIUS + 0.002)
    return robot_state.standing_state(height, q)


def set_default_pose(plant: MultibodyPlant, x: np.ndarray) -> None:
    """Make robot_state `x`'s base position and joint angles the plant's default pose."""
    plant.SetDefaultFloatingBaseBodyPose(plant.GetBodyByName(a1.BASE_LINK),
                                         RigidTransform(x[robot_state.POS]))
    for name, q in zip(a1.JOINT_NAMES, x[robot_state.JOINT_Q]):
        plant.GetJointByName(name).set_default_angle(q)


def add_terrain_to_plant(plant, terrain_map: TerrainMap, *, lane: int | None = None,
                         y: float = 0.0) -> dict:
    """Registers the terrain's collision and visual geometry on the plant's world body.

    Call before plant.Finalize().  Flat: a half-space at z = 0.  Gaps / stepping stones: one box per
    `terrain_map.platforms` entry (top at z = 0) and a floor half-space at z = -depth.  All surfaces
    get CoulombFriction(friction, friction).  Returns {"collision": [GeometryId], "visual": [...],
    "names": [str]} in registration order (platforms first, then the floor / ground).
    A `lane` (the batched engine's lane pool) puts the platforms at y offset `y`, prefixes their
    names with the lane and registers no floor (the pool's caller adds one for all lanes).
    """
    from pydrake.geometry import Box as DrakeBox, HalfSpace
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import CoulombFriction

    mu = terrain_map.config.friction
    friction = CoulombFriction(mu, mu)
    world = plant.world_body()
    platform_color = np.array([0.55, 0.50, 0.42, 1.0])
    floor_color = np.array([0.25, 0.25, 0.28, 1.0])
    out = {"collision": [], "visual": [], "names": []}

    def register(X, shape, name, color, X_visual=None, visual=None):
        out["collision"].append(plant.RegisterCollisionGeometry(world, X, shape, name, friction))
        out["visual"].append(plant.RegisterVisualGeometry(
            world, X_visual or X, visual or shape, name + "_visual", color))
        out["names"].append(name)

    def register_plane(z, name, color):
        # Meshcat does not draw half-spaces: show a large thin slab whose top is the plane.
        slab = RigidTransform([_SLAB_CENTER_X, 0.0, z - _SLAB_SIZE[2] / 2])
        register(RigidTransform([0.0, 0.0, z]), HalfSpace(), name, color, slab,
                 DrakeBox(*_SLAB_SIZE))

    prefix = "" if lane is None else f"lane{lane}_"
    for i, box in enumerate(terrain_map.platforms):
        register(RigidTransform(np.asarray(box.center) + [0.0, y, 0.0]), DrakeBox(*box.size),
                 f"{prefix}terrain_platform_{i}", platform_color)
    if lane is not None:
        return out
    if terrain_map.kind == "flat":
        register_plane(0.0, "ground", platform_color)
    else:
        register_plane(terrain_map.floor_z, "terrain_floor", floor_color)
    return out


# Visual stand-in for a half-space: 100 m x 20 m, from 10 m behind the start.
_SLAB_SIZE = (100.0, 20.0, 0.02)
_SLAB_CENTER_X = 40.0
