"""The shipped flat-trot policy (models/policies/flat_trot: 400k samples at 2.5 ms) in the Diagram."""

from dt_drake.scenario import load_scenario
from dt_drake.simulate import run_simulation
from tests.conftest import REPO, scenario_file

RUN = REPO / "models" / "policies" / "flat_trot"


def test_trained_policy_trots_in_the_diagram():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), ["duration=3", f"policy={RUN}"])
    result = run_simulation(scenario)
    report = result.report
    # The PolicySystem asks for the middle of the trained range, v_des = 1.5 m/s; the open-loop
    # trot of the same scenario manages 0.25 m/s.  Measured at 1 ms: 4.68 m in 3 s, 11 of 14
    # strides "trot" (trained at 2.5 ms).
    assert result.diagram.extra["policy"].v_des == 1.5
    assert not report["fell"]
    assert report["mean_forward_speed_mps"] > 1.0
    assert report["physics_step_s"] == 0.001
    assert report["gait_per_stride"].count("trot") >= 8
