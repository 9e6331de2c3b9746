"""The generated A1 URDF, as Drake sees it: mass, joints, actuators, kinematics, collision,
packaging."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
from pydrake.multibody.tree import JointActuatorIndex, JointIndex
from pydrake.systems.framework import DiagramBuilder

from dt_drake.core import a1
from dt_drake.core.a1_urdf import FILES, MODELS_DIR, a1_urdf_text
from dt_drake.core.kinematics import foot_positions_in_base

REPO_ROOT = Path(__file__).resolve().parents[2]


def load(path: Path | str | None = None, *, ground: bool = False):
    """Strictly parse (warnings are errors) into a 1 kHz discrete plant; returns plant, scene graph,
    ground id."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 1e-3)
    parser = Parser(plant)
    parser.SetStrictParsing()
    (model,) = parser.AddModels(str(path or a1.model_path()))
    ground_id = None
    if ground:
        ground_id = plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform(), HalfSpace(), "ground", CoulombFriction(0.8, 0.8)
        )
    plant.Finalize()
    return plant, scene_graph, model, ground_id


@pytest.fixture(scope="module")
def minimal():
    return load()


def test_model_path_is_the_generated_file():
    assert a1.model_path() == MODELS_DIR / FILES["minimal"]
    assert MODELS_DIR == REPO_ROOT / "models" / "a1"


def test_total_mass(minimal):
    plant, _, _, _ = minimal
    mass = plant.CalcTotalMass(plant.CreateDefaultContext())
    assert abs(mass - 12.45) < 0.3
    assert mass == pytest.approx(a1.TOTAL_MASS, abs=1e-9)
    assert plant.GetBodyByName(a1.BASE_LINK).default_mass() == pytest.approx(
        a1.TRUNK_MASS, abs=1e-12)
    # The free-floating base is the trunk.
    assert plant.GetBodyByName(a1.BASE_LINK).is_floating_base_body()
    assert plant.num_positions() == 19 and plant.num_velocities() == 18


def test_joints_and_limits(minimal):
    plant, _, _, _ = minimal
    revolute = [
        plant.get_joint(JointIndex(i))
        for i in range(plant.num_joints())
        if plant.get_joint(JointIndex(i)).type_name() == "revolute"
    ]
    assert tuple(j.name() for j in revolute) == a1.JOINT_NAMES  # declared in A1 order
    axes = {"hip": [1, 0, 0], "thigh": [0, 1, 0], "calf": [0, 1, 0]}
    for k, name in enumerate(a1.JOINT_NAMES):
        joint = plant.GetJointByName(name)
        assert joint.position_lower_limits()[0] == a1.Q_MIN[k]
        assert joint.position_upper_limits()[0] == a1.Q_MAX[k]
        assert joint.velocity_upper_limits()[0] == a1.VELOCITY_LIMIT
        assert joint.velocity_lower_limits()[0] == -a1.VELOCITY_LIMIT
        np.testing.assert_array_equal(joint.revolute_axis(), axes[name.split("_")[1]])
    for leg in a1.LEG_NAMES:
        fixed = plant.GetJointByName(f"{leg}_foot_fixed")
        assert fixed.type_name() == "weld"
        assert (fixed.parent_body().name() == f"{leg}_calf"
                and fixed.child_body().name() == f"{leg}_foot")


def test_actuators(minimal):
    plant, _, _, _ = minimal
    assert plant.num_actuators() == 12
    actuators = [plant.get_joint_actuator(JointActuatorIndex(i))
                 for i in range(plant.num_actuators())]
    assert [a.name() for a in actuators] == [f"{j}_motor" for j in a1.JOINT_NAMES]
    assert [a.joint().name() for a in actuators] == list(a1.JOINT_NAMES)
    assert all(a.effort_limit() == 33.5 == a1.EFFORT_LIMIT for a in actuators)
    # No PD gains in the file: the diagram sets them from config.
    assert all(not a.has_controller() for a in actuators)
    text = a1_urdf_text()
    assert "controller_gains" not in text and "kp" not in text.lower()


def test_fk_matches_drake(minimal):
    plant, _, _, _ = minimal
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(2024)
    feet = [plant.GetBodyByName(name) for name in a1.FOOT_NAMES]
    starts = [plant.GetJointByName(name).position_start() for name in a1.JOINT_NAMES]
    for _ in range(20):
        q12 = rng.uniform(a1.Q_MIN, a1.Q_MAX)
        q = plant.GetPositions(context).copy()  # default: base at the identity pose
        np.testing.assert_array_equal(q[:7], [1, 0, 0, 0, 0, 0, 0])
        q[starts] = q12
        plant.SetPositions(context, q)
        drake_feet = np.array([plant.EvalBodyPoseInWorld(context, foot).translation()
                               for foot in feet])
        np.testing.assert_allclose(drake_feet, foot_positions_in_base(q12), rtol=0, atol=1e-9)


def test_committed_files_match_generator():
    for collision, filename in FILES.items():
        assert (MODELS_DIR / filename).read_text() == a1_urdf_text(collision), (
            f"{filename} is stale: run `python -m dt_drake.core.a1_urdf`"
        )
    with pytest.raises(ValueError):
        a1_urdf_text("none")


def test_collision_geometry_friction_and_self_filter():
    counts = {}
    for collision, filename in FILES.items():
        plant, scene_graph, _, ground = load(MODELS_DIR / filename, ground=True)
        inspector = scene_graph.model_inspector()
        robot = [
            g
            for g in inspector.GetAllGeometryIds()
            if inspector.GetProximityProperties(g) is not None and g != ground
        ]
        counts[collision] = len(robot)
        bodies = [plant.GetBodyFromFrameId(inspector.GetFrameId(g)).name() for g in robot]
        for g in robot:
            friction = inspector.GetProximityProperties(g).GetProperty("material",
                                                                       "coulomb_friction")
            assert friction.static_friction() == a1.CONTACT_FRICTION == friction.dynamic_friction()
            # Never self-colliding; always colliding with the ground.
            assert not inspector.CollisionFiltered(g, ground)
            for other in robot:
                if other != g:
                    assert inspector.CollisionFiltered(g, other)
        # The feet are 0.02 m spheres centred on the foot frames.
        for leg in a1.LEG_NAMES:
            (g,) = [g for g, b in zip(robot, bodies) if b == f"{leg}_foot"]
            shape = inspector.GetShape(g)
            assert isinstance(shape, Sphere) and shape.radius() == a1.FOOT_RADIUS
            np.testing.assert_array_equal(inspector.GetPoseInFrame(g).translation(), [0, 0, 0])
        assert bodies.count(a1.BASE_LINK) == 1
        if collision == "minimal":
            assert sorted(bodies) == sorted([a1.BASE_LINK, *a1.FOOT_NAMES])
    assert counts == {"minimal": 5, "full": 5 + 3 * 4}


def test_standing_pose_feet_touch_the_ground():
    """At the nominal standing pose the foot spheres' bottoms sit about STANDING_BASE_HEIGHT below
    the base."""
    feet_z = foot_positions_in_base(a1.STANDING_Q)[:, 2] - a1.FOOT_RADIUS
    assert np.all(np.abs(feet_z + a1.STANDING_BASE_HEIGHT) < 0.01)


def test_model_loads_from_built_wheel(tmp_path):
    # Build from a copy of the package sources, so the test never writes build/ or *.egg-info into
    # the checkout (and concurrent runs cannot collide there).
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "setup.py", "setup.cfg", "MANIFEST.in", "LICENSE"):
        if (REPO_ROOT / name).exists():
            shutil.copy2(REPO_ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    # The package, the model and the data folders pyproject.toml maps into dt_drake.data.
    for name in ("dt_drake", "models", "diagrams", "training/configs", "training/sweeps"):
        shutil.copytree(REPO_ROOT / name, src / name, ignore=ignore)
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
         str(wheels), str(src)],
        check=True,
        cwd=tmp_path,
        capture_output=True,
        timeout=300,
    )
    (wheel,) = wheels.glob("dt_drake-*.whl")
    unzipped = tmp_path / "unzipped"
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        zf.extractall(unzipped)
    assert ("dt_drake/models/a1/a1.urdf" in names
            and "dt_drake/models/a1/a1_full_collision.urdf" in names)

    script = textwrap.dedent(
        """
        import dt_drake, dt_drake.core.a1 as a
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant
        assert "site-packages" not in dt_drake.__file__, dt_drake.__file__
        path = a.model_path()
        plant = MultibodyPlant(1e-3)
        parser = Parser(plant)
        parser.SetStrictParsing()
        parser.AddModels(str(path))
        plant.Finalize()
        print(dt_drake.__file__)
        print(path)
        print(plant.num_actuators())
        """
    )
    env = dict(os.environ, PYTHONPATH=str(unzipped))
    out = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=120
    )
    assert out.returncode == 0, out.stderr
    module_file, model, n_actuators = out.stdout.split()
    assert Path(module_file).is_relative_to(unzipped)
    assert Path(model).is_relative_to(unzipped) and Path(model).is_file()
    assert Path(model).read_text() == a1_urdf_text()
    assert n_actuators == "12"


def test_the_plants_gravity_is_a1_gravity():
    """a1.GRAVITY (the LIPM, the CoT, the IMU's specific force, the estimator) is the g the
    simulated A1 falls with: the scenario's plant, built as every Diagram builds it."""
    from dt_drake.builders.plant import add_a1_plant
    from dt_drake.core.scenario import Scenario

    plant = add_a1_plant(DiagramBuilder(), Scenario()).plant
    np.testing.assert_array_equal(plant.gravity_field().gravity_vector(), [0.0, 0.0, -a1.GRAVITY])
