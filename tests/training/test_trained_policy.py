"""The shipped flat-trot and gap policies (models/policies/, trained at 2.5 ms) in the Diagram."""

from dt_drake.core.scenario import load_scenario
from dt_drake.diagrams.simulate import run_simulation
from tests.conftest import REPO, scenario_file

RUN = REPO / "models" / "policies" / "flat_trot"


def test_trained_policy_trots_in_the_diagram():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), ["duration=3", f"policy={RUN}"])
    result = run_simulation(scenario)
    report = result.report
    # The PolicySystem asks for the middle of the trained range, v_des = 1.5 m/s; the open-loop
    # trot of the same scenario manages 0.25 m/s.  Measured at 1 ms (803k samples, trained at
    # 2.5 ms): 4.46 m in 3 s, 11 of 11 strides "trot".
    assert result.diagram.extra["policy"].v_des == 1.5
    assert not report["fell"]
    assert report["mean_forward_speed_mps"] > 1.0
    assert report["physics_step_s"] == 0.001
    assert report["gait_per_stride"].count("trot") >= 8


GAP_RUN = REPO / "models" / "policies" / "gap_crossing"
# A 4-gap course (diagrams/gaps_policy.yaml, widths U[0.14, 0.20] m) that no training run saw
# (training pools draw terrain seeds 0-799) and the shipped gap policy crosses in the Diagram at
# 1 ms.  Measured with the 6.2M policy: all four gaps of each of seeds 1000-1009, no fall in
# 10 s (11.4-11.6 m) on the 10 m wide course (models/policies/gap_crossing/README.md).
GAP_SEED = 1001


def test_shipped_gap_policy_crosses_a_four_gap_course_in_the_diagram():
    scenario = load_scenario(scenario_file("gaps_policy.yaml"),
                             ["duration=4", f"policy={GAP_RUN}", f"terrain.seed={GAP_SEED}"])
    result = run_simulation(scenario)
    report = result.report
    assert report["physics_step_s"] == 0.001
    assert scenario.terrain.num_gaps == 4 and report["gaps_total"] == 4
    assert report["gaps_crossed"] == 4
    # past the last gap's far edge, at about the commanded 1 m/s
    assert report["distance_m"] > result.diagram.terrain.gap_ends[-1]
    assert report["mean_forward_speed_mps"] > 0.5
    assert not report["fell"]  # 4 s: about 2 m past the last gap
