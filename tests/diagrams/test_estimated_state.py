"""scenario.state_source = "estimated": the hardware StateEstimator on the simulated IMU, encoders
and foot forces, exported as `estimated_*` ports and read by the policy under the plain names."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dt_drake.core import robot_state
from dt_drake.cli import main
from dt_drake.core.config import ConfigError
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import load_scenario
from tests.conftest import STANDING, scenario_file

ESTIMATED = {"estimated_robot_state": 37, "estimated_contact_forces": 4,
             "estimated_foot_contact": 4, "estimated_feet_gap_distances": 8,
             "estimated_front_feet_gap_distances": 4, "estimated_base_gap_distances": 2,
             "estimated_feet_in_gap": 4, "estimated_lidar": 15, "estimated_height_scan": 60}
LOGGED = ["robot_state", "estimated_robot_state", "contact_forces", "estimated_contact_forces"]


def run(scenario):
    d = build_locomotion_diagram(scenario, log_period=0.01, log_ports=LOGGED)
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(scenario.duration)
    context = simulator.get_context()
    logs = {k: v.FindLog(context).data().T for k, v in d.extra["loggers"].items()}
    logs["t"] = d.extra["loggers"]["robot_state"].FindLog(context).sample_times()
    return d, context, logs


def output_sizes(diagram):
    return {diagram.get_output_port(i).get_name(): diagram.get_output_port(i).size()
            for i in range(diagram.num_output_ports())}


@pytest.fixture(scope="module")
def standing():
    return run(load_scenario(None, STANDING + ["duration=1.0", "state_source=estimated"]))


def test_standing_estimate_matches_the_true_state(standing):
    d, context, logs = standing
    assert ESTIMATED.items() <= output_sizes(d.diagram).items()
    # From 0.1 s on: the feet have landed (2 mm drop) and the estimator (initialised from the
    # first LowState at t = 1 ms) has settled; the measurement lags the plant by one 1 ms step.
    k = logs["t"] >= 0.1 - 1e-9
    x, e = logs["robot_state"][k], logs["estimated_robot_state"][k]
    assert np.abs(e[:, 6] - x[:, 6]).max() < 0.01  # base height, m
    rpy_x = np.array([robot_state.roll_pitch_yaw(q)[:2] for q in x[:, robot_state.QUAT]])
    rpy_e = np.array([robot_state.roll_pitch_yaw(q)[:2] for q in e[:, robot_state.QUAT]])
    assert np.abs(rpy_e - rpy_x).max() < 0.01  # roll, pitch, rad
    assert np.abs(e[:, robot_state.LIN_VEL] - x[:, robot_state.LIN_VEL]).max() < 0.05  # m/s
    assert np.abs(e[:, robot_state.JOINT_Q] - x[:, robot_state.JOINT_Q]).max() < 1e-3  # rad
    # The simulated feet report newtons (int16), so the estimate carries the weight.
    weight = d.plant.CalcTotalMass(d.plant.GetMyContextFromRoot(context)) * 9.81
    forces = logs["estimated_contact_forces"][k]
    np.testing.assert_allclose(forces.sum(axis=1), weight, rtol=0.10)
    # Whole newtons, 1 ms old.
    np.testing.assert_allclose(forces, logs["contact_forces"][k], atol=1.0)


def test_trot_odometry_tracks_the_forward_displacement():
    scenario = load_scenario(scenario_file("flat_trot.yaml"),
                             ["duration=2.0", "state_source=estimated"])
    _, _, logs = run(scenario)
    x, e = logs["robot_state"], logs["estimated_robot_state"]
    true_dx = x[-1, 4] - x[0, 4]
    estimated_dx = e[-1, 4]  # odometry frame: origin below the start position
    assert true_dx > 0.2  # it really walks
    assert abs(estimated_dx - true_dx) < 0.10 * true_dx


def test_bad_state_source_names_the_key():
    with pytest.raises(ConfigError, match="state_source"):
        load_scenario(None, ["state_source=magic"])


def test_ground_truth_adds_nothing():
    d = build_locomotion_diagram(load_scenario(None, STANDING))
    assert not [n for n in output_sizes(d.diagram) if n.startswith("estimated_")]
    assert "state_estimator" not in d.extra
    names = {d.diagram.GetSystems()[i].get_name() for i in range(len(d.diagram.GetSystems()))}
    assert not names & {"low_state_sender", "low_state_decoder", "state_estimator"}


def test_policy_reads_the_estimated_ports(tmp_path, monkeypatch):
    """drive="policy" with state_source=estimated: every PolicySystem input is wired to the
    estimator (or its GapSensor), cpg_state to the CPG; a constant-output network keeps it cheap."""
    import dt_drake.builders.policy
    from dt_drake.task import observations as groups
    from dt_drake.task.actions import ActionMap
    from dt_drake.task.config import EnvConfig
    from dt_drake.builders.policy import LoadedPolicy

    cfg = EnvConfig()
    sizes = {"robot_state": 37, "contact_forces": 4, "cpg_state": 16, "feet_gap_distances": 8}
    n_a = ActionMap(cfg.action).size
    n = groups.observation_size(groups.resolve_groups(cfg.observation.groups), n_a, sizes)
    loaded = LoadedPolicy("test", cfg, [(np.zeros((8, n)), np.zeros(8))], np.tanh,
                          (np.zeros((n_a, 8)), np.zeros(n_a)))
    monkeypatch.setattr(dt_drake.builders.policy, "load_policy", lambda path: loaded)
    (tmp_path / "policy.zip").write_bytes(b"")
    scenario = load_scenario(None, STANDING + ["duration=0.05", "state_source=estimated",
                                               f"policy={tmp_path / 'policy.zip'}"])
    d = build_locomotion_diagram(scenario, drive="policy")
    system = d.extra["policy"]
    assert set(system.port_names) == set(sizes)
    wired = {(dst.get_name(), int(i)): (src, int(j))
             for (dst, i), (src, j) in d.diagram.connection_map().items()}
    source = {}
    for i in range(system.num_input_ports()):
        src, j = wired[(system.get_name(), i)]
        source[system.get_input_port(i).get_name()] = (src.get_name(),
                                                       src.get_output_port(j).get_name())
    assert source == {"robot_state": ("state_estimator", "robot_state"),
                      "contact_forces": ("state_estimator", "contact_forces"),
                      "feet_gap_distances": ("estimated_gap_sensor", "feet_gap_distances"),
                      "cpg_state": ("oscillator_network", "cpg_state")}
    simulator = Simulator(d.diagram)
    simulator.AdvanceTo(0.05)
    context = simulator.get_context()
    sctx = system.GetMyContextFromRoot(context)
    np.testing.assert_array_equal(system.GetInputPort("robot_state").Eval(sctx),
                                  d.port("estimated_robot_state").Eval(context))


def test_simulate_cli_accepts_state_source(tmp_path):
    log = tmp_path / "log.npz"
    assert main(["simulate", str(scenario_file("flat_trot.yaml")), "--duration", "0.2",
                 "--set", "state_source=estimated", "--log", str(log)]) == 0
    logs = np.load(log)
    assert logs["estimated_robot_state"].shape == logs["robot_state"].shape
    assert abs(logs["estimated_robot_state"][-1, 6] - logs["robot_state"][-1, 6]) < 0.01
