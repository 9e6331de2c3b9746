"""The committed flat-trot policy (400k PPO steps, training/results/flat_trot_400k) in the Diagram."""

from dt_drake.scenario import load_scenario
from dt_drake.simulate import run_simulation
from tests.conftest import REPO, scenario_file

RUN = REPO / "training" / "results" / "flat_trot_400k"


def test_trained_policy_trots_in_the_diagram():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), ["duration=3", f"policy={RUN}"])
    result = run_simulation(scenario)
    report = result.report
    # The PolicySystem asks for the middle of the trained range, v_des = 1.5 m/s; the open-loop
    # trot of the same scenario manages 0.25 m/s.  Measured: 4.61 m in 3 s.
    assert result.diagram.extra["policy"].v_des == 1.5
    assert not report["fell"]
    assert report["mean_forward_speed_mps"] > 1.0
    assert report["gait_per_stride"].count("trot") >= 4
