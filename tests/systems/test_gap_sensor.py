"""GapSensor: the gap features as a LeafSystem, computed only when pulled."""

import numpy as np

from dt_drake.core import a1, kinematics, robot_state
from dt_drake.core import gap_features as gf
from dt_drake.systems import gap_sensor as gap_sensor_module
from dt_drake.systems.gap_sensor import GapSensor
from dt_drake.core.terrain import TerrainConfig, TerrainMap

TM = TerrainMap(TerrainConfig(widths=[0.30, 0.21, 0.18, 0.14]))
PORTS = {
    "feet_gap_distances": 8,
    "front_feet_gap_distances": 4,
    "base_gap_distances": 2,
    "feet_in_gap": 4,
    "lidar": 15,
    "height_scan": 60,
}


def quat_from_rpy(roll, pitch, yaw):
    from pydrake.math import RollPitchYaw

    return RollPitchYaw(roll, pitch, yaw).ToQuaternion().wxyz()


def a_state(x=2.85, y=0.02, z=0.31, rpy=(0.03, -0.05, 0.1)):
    s = robot_state.standing_state(z, a1.STANDING_Q + 0.05 * np.sin(np.arange(12)))
    s[robot_state.POS] = (x, y, z)
    s[robot_state.QUAT] = quat_from_rpy(*rpy)
    s[robot_state.ANG_VEL] = (0.1, -0.2, 0.3)
    s[robot_state.LIN_VEL] = (1.2, 0.0, -0.1)
    return s


def sensor_and_context(state, **kw):
    sensor = GapSensor(TM, **kw)
    context = sensor.CreateDefaultContext()
    sensor.get_input_port(0).FixValue(context, state)
    return sensor, context


def expected_outputs(state, config=None):
    config = config or gf.GapFeaturesConfig()
    clip = tuple(config.distance_clip)
    pos, quat = state[robot_state.POS], state[robot_state.QUAT]
    feet = kinematics.feet_in_world(pos, quat, state[robot_state.JOINT_Q])
    R = robot_state.quat_to_rotation(quat)
    yaw = robot_state.roll_pitch_yaw(quat)[2]
    return {
        "feet_gap_distances": gf.feet_gap_distances(feet, TM, clip).ravel(),
        "front_feet_gap_distances": gf.front_feet_gap_distances(feet, TM, clip).ravel(),
        "base_gap_distances": gf.base_gap_distances(pos, TM, clip),
        "feet_in_gap": gf.feet_in_gap(feet, TM, config.in_gap_margin).astype(float),
        "lidar": gf.lidar(pos, R, TM, config.lidar),
        "height_scan": gf.height_scan(pos, yaw, TM, config.height_scan),
    }


def test_ports():
    sensor = GapSensor(TM)
    assert sensor.num_input_ports() == 1
    assert sensor.get_input_port(0).get_name() == "robot_state"
    assert sensor.get_input_port(0).size() == robot_state.SIZE
    names = [sensor.get_output_port(i).get_name() for i in range(sensor.num_output_ports())]
    assert names == list(PORTS)
    for name, size in PORTS.items():
        assert sensor.GetOutputPort(name).size() == size
    assert "@system" in GapSensor.__doc__ and "@endsystem" in GapSensor.__doc__
    for name in PORTS:
        assert f"- {name}" in GapSensor.__doc__


def test_outputs_equal_the_functions():
    state = a_state()
    sensor, context = sensor_and_context(state)
    expected = expected_outputs(state)
    for name in PORTS:
        np.testing.assert_allclose(sensor.GetOutputPort(name).Eval(context), expected[name],
                                   rtol=0, atol=1e-12, err_msg=name)
    # The pose is near gap 0, so the distances are not all saturated.
    assert np.all(sensor.GetOutputPort("feet_gap_distances").Eval(context)[:4] < 1.0)


def test_custom_config():
    config = gf.GapFeaturesConfig(distance_clip=[-0.5, 3.0],
                                  lidar=gf.LidarConfig(pitch_deg=[20.0], yaw_deg=[-5.0, 5.0]),
                                  height_scan=gf.HeightScanConfig(nx=3, ny=2))
    state = a_state(x=0.5)
    sensor, context = sensor_and_context(state, config=config)
    assert sensor.GetOutputPort("lidar").size() == 2
    assert sensor.GetOutputPort("height_scan").size() == 6
    expected = expected_outputs(state, config)
    for name in PORTS:
        np.testing.assert_allclose(sensor.GetOutputPort(name).Eval(context), expected[name],
                                   rtol=0, atol=1e-12, err_msg=name)
    assert np.all(sensor.GetOutputPort("feet_gap_distances").Eval(context) > 1.0)  # clip 3.0


def test_front_feet_hanging_into_gap():
    # Level base; front feet centred over x = 3.15 (gap 0) and 5 cm below the platform level.
    q = a1.STANDING_Q
    feet_b = kinematics.foot_positions_in_base(q)
    base_x = 3.15 - feet_b[0, 0]
    base_z = -0.05 - feet_b[0, 2]
    state = robot_state.standing_state(base_z, q)
    state[robot_state.POS] = (base_x, 0.0, base_z)
    sensor, context = sensor_and_context(state)
    np.testing.assert_array_equal(sensor.GetOutputPort("feet_in_gap").Eval(context),
                                  [1.0, 1.0, 0.0, 0.0])
    front = sensor.GetOutputPort("front_feet_gap_distances").Eval(context)
    np.testing.assert_allclose(front, [-0.15, 0.15, -0.15, 0.15], atol=1e-12)


def test_outputs_depend_on_robot_state_only(monkeypatch):
    calls = {}

    def counting(name, fn):
        def wrapped(*args, **kwargs):
            calls[name] = calls.get(name, 0) + 1
            return fn(*args, **kwargs)
        return wrapped

    for name in ("edge_distances", "in_gap", "lidar", "height_scan"):
        monkeypatch.setattr(gap_sensor_module.gf, name, counting(name, getattr(gf, name)))
    monkeypatch.setattr(gap_sensor_module.kinematics, "feet_in_world_rows",
                        counting("fk", kinematics.feet_in_world_rows))

    state = a_state()
    sensor, context = sensor_and_context(state)
    assert calls == {}  # nothing computed until pulled
    first = {name: sensor.GetOutputPort(name).Eval(context).copy() for name in PORTS}
    # One pass serves the four distance / in-gap ports: FK once, a distance pair for each foot
    # and the base, an in-gap flag for each foot.
    once = {"fk": 1, "edge_distances": 5, "in_gap": 4, "lidar": 1, "height_scan": 1}
    assert calls == once
    # Time changes invalidate nothing: the outputs are served from the cache.
    context.SetTime(12.5)
    for name in PORTS:
        np.testing.assert_array_equal(sensor.GetOutputPort(name).Eval(context), first[name])
    assert calls == once
    # A new robot_state recomputes.
    sensor.get_input_port(0).FixValue(context, a_state(x=3.0))
    for name in PORTS:
        sensor.GetOutputPort(name).Eval(context)
    assert calls == {name: 2 * n for name, n in once.items()}
    for name in PORTS:
        assert sensor.HasDirectFeedthrough(0, sensor.GetOutputPort(name).get_index())


def test_in_a_diagram_with_a_constant_source():
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    state = a_state(x=3.2, rpy=(0.0, 0.0, 0.0))
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource(state))
    sensor = builder.AddSystem(GapSensor(TM))
    builder.Connect(src.get_output_port(), sensor.get_input_port(0))
    for name in PORTS:
        builder.ExportOutput(sensor.GetOutputPort(name), name)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    expected = expected_outputs(state)
    for name in PORTS:
        np.testing.assert_allclose(diagram.GetOutputPort(name).Eval(context), expected[name],
                                   atol=1e-12)
    # Base origin at x = 3.2 over gap 0: base distances (-0.2, 0.1).
    np.testing.assert_allclose(diagram.GetOutputPort("base_gap_distances").Eval(context),
                               [-0.2, 0.1], atol=1e-12)
