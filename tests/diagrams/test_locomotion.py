"""The locomotion Diagram: exported ports, state layout, PD at 1 kHz, torque limits."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dt_drake.core import a1, robot_state
from dt_drake.core.config import ConfigError
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import load_scenario
from tests.conftest import scenario_file

OUTPUTS = {"cpg_state": 16, "foot_positions": 12, "joint_targets": 24, "ik_reachable": 4,
           "robot_state": 37, "applied_torques": 12, "contact_forces": 4, "foot_contact": 4,
           "trunk_contact_force": 1, "center_of_pressure": 4, "com": 6, "dcm": 2, "cop": 2,
           "dcm_offset": 2, "feet_gap_distances": 8, "front_feet_gap_distances": 4,
           "base_gap_distances": 2, "feet_in_gap": 4, "lidar": 15, "height_scan": 60, "mu": 4,
           "omega": 4, "x_offset": 4}


@pytest.fixture(scope="module")
def trot():
    return build_locomotion_diagram(load_scenario(scenario_file("flat_trot.yaml")))


def test_exported_ports(trot):
    d = trot.diagram
    sizes = {d.get_output_port(i).get_name(): d.get_output_port(i).size()
             for i in range(d.num_output_ports())}
    assert sizes == OUTPUTS
    assert d.num_input_ports() == 0  # open loop: the drive is inside
    external = build_locomotion_diagram(trot.scenario, drive="external", sensors=False).diagram
    assert [external.get_input_port(i).get_name() for i in range(3)] == ["mu", "omega", "x_offset"]
    # An external drive's values are the caller's: not exported again as outputs.
    assert not {"mu", "omega", "x_offset"} & {external.get_output_port(i).get_name()
                                              for i in range(external.num_output_ports())}


def test_the_open_loop_drive_is_an_output(trot):
    d = trot.diagram
    context = d.CreateDefaultContext()
    drive = trot.scenario.drive
    np.testing.assert_array_equal(d.GetOutputPort("x_offset").Eval(context), drive.x_offset)
    np.testing.assert_array_equal(d.GetOutputPort("mu").Eval(context), drive.mu)


def test_robot_state_layout_matches_the_plant(trot):
    context = trot.diagram.CreateDefaultContext()
    plant_context = trot.plant.GetMyContextFromRoot(context)
    x = trot.port("robot_state").Eval(context)
    for i, name in enumerate(a1.JOINT_NAMES):
        joint = trot.plant.GetJointByName(name)
        assert x[7 + i] == trot.plant.GetPositions(plant_context)[joint.position_start()]
    body = trot.plant.GetBodyByName(a1.BASE_LINK)
    pose = trot.plant.EvalBodyPoseInWorld(plant_context, body)
    np.testing.assert_allclose(x[robot_state.POS], pose.translation())
    np.testing.assert_allclose(x[robot_state.QUAT], pose.rotation().ToQuaternion().wxyz())
    # set_robot_state is the inverse of the layout.
    y = x.copy()
    y[robot_state.JOINT_V] = np.arange(12) * 0.1
    y[robot_state.LIN_VEL] = (0.3, -0.2, 0.1)
    trot.set_robot_state(context, y)
    np.testing.assert_allclose(trot.port("robot_state").Eval(context), y)


def test_default_context_stands_on_the_ground(trot):
    context = trot.diagram.CreateDefaultContext()
    x = trot.port("robot_state").Eval(context)
    targets = trot.port("joint_targets").Eval(context)
    np.testing.assert_allclose(x[robot_state.JOINT_Q], targets[:12], atol=1e-12)
    assert 0.30 < x[robot_state.POS][2] < 0.33


def test_pd_tracks_targets_and_torques_stay_limited():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), ["duration=1"])
    d = build_locomotion_diagram(scenario, log_period=0.001,
                                 log_ports=["applied_torques", "joint_targets", "robot_state"])
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    tau = d.extra["loggers"]["applied_torques"].FindLog(context).data().T
    targets = d.extra["loggers"]["joint_targets"].FindLog(context).data().T
    x = d.extra["loggers"]["robot_state"].FindLog(context).data().T
    assert np.abs(tau).max() <= a1.EFFORT_LIMIT + 1e-9
    # The in-plant PD is implicit: the torque of the step from t[k-1] to t[k] uses that step's
    # target (sampled at t[k-1]) and the state at its end, t[k].
    k = np.arange(100, 999)
    expected = 100.0 * (targets[k - 1, :12] - x[k, 7:19]) - 2.0 * x[k, 25:37]
    np.testing.assert_allclose(tau[k], np.clip(expected, -33.5, 33.5), atol=1e-9)
    assert np.abs(tau).max() > 20.0  # the clamp is exercised, not idle
    tracking = np.abs(targets[500:, :12] - x[500:, 7:19]).mean()
    assert tracking < 0.1  # Kp = 100 under load: a few hundredths of a radian


def test_wrong_drive_name():
    with pytest.raises(ConfigError, match="drive"):
        build_locomotion_diagram(load_scenario(None), drive="policy-ish")


def test_unreadable_model_file_names_the_key(tmp_path):
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name='trunk'>")  # truncated XML
    with pytest.raises(ConfigError, match=r"model: cannot load .*broken\.urdf"):
        build_locomotion_diagram(load_scenario(None, [f"model={bad}"]))


def _rollout(scenario, per_tick_cpg, seconds=2.0):
    """cpg_state, joint_targets, robot_state at every 10 ms under a drive redrawn every 10 ms."""
    d = build_locomotion_diagram(scenario, drive="external", sensors=False,
                                 per_tick_cpg=per_tick_cpg)
    simulator = Simulator(d.diagram)
    context = simulator.get_mutable_context()
    rng = np.random.default_rng(5)
    rows = []
    for k in range(int(round(seconds / 0.01))):
        d.diagram.GetInputPort("mu").FixValue(context, rng.uniform(0.5, 3.0, 4))
        d.diagram.GetInputPort("omega").FixValue(context, rng.uniform(5.0, 40.0, 4))
        d.diagram.GetInputPort("x_offset").FixValue(context, rng.uniform(-0.05, 0.05, 4))
        simulator.AdvanceTo((k + 1) * 0.01)
        rows.append([d.port(name).Eval(context).copy()
                     for name in ("cpg_state", "joint_targets", "robot_state")])
    return [np.array(column) for column in zip(*rows)]


@pytest.mark.parametrize("time_step", [0.001, 0.0025, 0.005])
def test_held_drive_mode_repeats_the_per_tick_diagram(time_step):
    """The env / policy Diagram (oscillators and IK once per 10 ms drive period) against the
    per-tick one (1 ms oscillator updates, IK every physics step), 2 s with a changing drive and
    no coupling: the same CPG states and joint targets to 1e-12 and the same robot trajectory."""
    scenario = load_scenario(None, ["cpg.gait=none", "pattern.step_length=0.025",
                                    f"plant_config.time_step={time_step}"])
    (cpg_a, q_a, x_a), (cpg_b, q_b, x_b) = (_rollout(scenario, per_tick)
                                            for per_tick in (True, False))
    phase = np.abs(np.angle(np.exp(1j * (cpg_a[:, 8:12] - cpg_b[:, 8:12]))))
    np.testing.assert_allclose(np.delete(cpg_a, np.s_[8:12], 1), np.delete(cpg_b, np.s_[8:12], 1),
                               rtol=0, atol=1e-12)
    assert phase.max() < 1e-12
    np.testing.assert_allclose(q_a, q_b, rtol=0, atol=1e-12)
    np.testing.assert_allclose(x_a, x_b, rtol=0, atol=1e-8)
    assert abs(x_a[-1, 4]) > 0.1 and x_a[:, 6].min() > 0.15  # it moved and stayed up


@pytest.mark.parametrize("name, overrides", [
    ("flat_trot.yaml", []), ("flat_bound.yaml", []),
    # the scripted trot -> pronk switched at 1 s: drive, coupling and pattern step at a tick
    ("trot_to_pronk.yaml", ["schedule=[{time: 1.0, ramp: 0.2, cpg: {gait: pronk}, drive: "
                            "{mu: [3, 3, 3, 3], omega_swing: [40, 40, 40, 40], omega_stance: "
                            "[35, 35, 35, 35], x_offset: [-0.06, -0.06, -0.06, -0.06]}, "
                            "pattern: {ground_clearance: 0.06}}]"]),
])
def test_open_loop_held_mode_repeats_the_per_tick_diagram(name, overrides):
    """The open-loop drive (omega by phase, trot / bound coupling) with the oscillators picking
    swing or stance omega per sub-step once per 10 ms, against the per-tick Diagram whose drive
    reads cpg_state every 1 ms: pulled at every physics step for 2 s, the same CPG states and
    joint targets to 1e-12 and the same robot trajectory."""
    scenario = load_scenario(scenario_file(name), overrides)
    runs = []
    for per_tick in (True, False):
        d = build_locomotion_diagram(scenario, sensors=False, per_tick_cpg=per_tick)
        assert d.oscillators.substeps == (0 if per_tick else 10)
        simulator = Simulator(d.diagram)
        context = simulator.get_mutable_context()
        rows = []
        for k in range(1, 2001):
            simulator.AdvanceTo(k * 0.001)
            rows.append([d.port(p).Eval(context).copy()
                         for p in ("cpg_state", "joint_targets", "robot_state")])
        runs.append([np.array(column) for column in zip(*rows)])
    (cpg_a, q_a, x_a), (cpg_b, q_b, x_b) = runs
    np.testing.assert_allclose(cpg_a, cpg_b, rtol=0, atol=1e-12)
    np.testing.assert_allclose(q_a, q_b, rtol=0, atol=1e-12)
    np.testing.assert_allclose(x_a, x_b, rtol=0, atol=1e-8)
    assert x_a[-1, 4] > 0.2 and x_a[:, 6].min() > 0.15  # it walked and stayed up


def test_physics_step_must_divide_the_drive_period():
    with pytest.raises(ConfigError, match="plant_config.time_step: must divide the 0.01 s"):
        load_scenario(None, ["plant_config.time_step=0.003"])
