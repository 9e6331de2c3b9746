"""Typed scenarios: defaults, overrides, and bad input stopped with the offending key named."""

import pytest

from dt_drake.core.config import ConfigError, open_loop_trot
from dt_drake.core.scenario import Scenario, load_scenario
from tests.conftest import scenario_file


def test_defaults_are_the_papers():
    s = Scenario()
    assert s.plant_config.time_step == 1e-3
    assert (s.pd.kp, s.pd.kd) == (100.0, 2.0)
    assert (s.pattern.height, s.pattern.ground_clearance, s.pattern.ground_penetration) == (
        0.30, 0.07, 0.01)
    assert s.terrain.kind == "flat"


def test_shipped_scenarios_load():
    for gait in ("trot", "walk", "pace", "bound", "pronk"):
        s = load_scenario(scenario_file(f"flat_{gait}.yaml"))
        assert s.cpg.gait == gait
    gaps = load_scenario(scenario_file("gaps_hardware.yaml"))
    assert gaps.terrain.widths == [0.30, 0.21, 0.18, 0.14]


@pytest.mark.parametrize("name", ["flat_trot.yaml", "gaps_open_loop.yaml", "gaps_hardware.yaml",
                                  "hardware_trot.yaml"])
def test_open_loop_trot_files_carry_the_one_trot_drive(name):
    # dt_drake.core.config.open_loop_trot is the drive's home; these files write it out,
    # the bench runs it.
    from dt_drake.apps.bench import trot_scenario
    from dt_drake.core.hardware_config import HardwareScenario

    s = load_scenario(scenario_file(name), schema=HardwareScenario)
    assert s.cpg.gait == "trot"
    assert s.drive == open_loop_trot() == trot_scenario().drive


def test_overrides_reach_nested_values():
    s = load_scenario(scenario_file("flat_trot.yaml"),
                      ["cpg.gait=pronk", "drive.mu=[2, 2, 2, 2]", "plant_config.time_step=5e-4",
                       "duration=2"])
    assert s.cpg.gait == "pronk" and s.drive.mu == [2.0] * 4
    assert s.plant_config.time_step == 5e-4 and s.duration == 2.0


@pytest.mark.parametrize("overrides, message", [
    (["cpg.gaitt=trot"], r"cpg\.gaitt: unknown key"),
    (["bogus=1"], r"bogus: unknown key"),
    (["plant_config.time_stepp=0.001"], r"plant_config\.time_stepp: unknown key"),
    (["duration=abc"], r"duration: expected a finite number, got 'abc'"),
    (["drive.mu=3"], r"drive\.mu: expected a list"),
    (["cpg.seed=1.5"], r"cpg\.seed: expected an integer"),
    (["cpg.gait=gallop"], r"cpg\.gait: unknown gait 'gallop'"),
    (["duration=-1"], r"duration: must be > 0"),
    (["drive.mu=[1, 1, 1]"], r"drive\.mu: needs 4 values"),
    (["model=/nonexistent/a1.urdf"], r"model: model file not found"),
    (["terrain.kind=gaps", "terrain.gap_width_min=0.3"], r"terrain\.gap_width_min: must be <="),
    (["terrain.kind=gaps", "terrain.widths=[0.2, -0.1]"], r"terrain\.widths\[1\]: must be > 0"),
    (["terrain.kind=gaps", "terrain.num_gaps=0"], r"terrain\.num_gaps: must be >= 1"),
    (["plant_config.discrete_contact_approximation=tamsi"], r"discrete_contact_approximation"),
    (["nonsense"], r"--set: expected key\.path=value"),
])
def test_bad_input_names_the_key(overrides, message):
    with pytest.raises(ConfigError, match=message):
        load_scenario(scenario_file("flat_trot.yaml"), overrides)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="scenario file not found"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("cpg: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scenario(bad)
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("cpg:\n  gait: trot\n  alpha: fast\n")
    with pytest.raises(ConfigError, match=r"cpg\.alpha: expected a finite number"):
        load_scenario(wrong)


def test_replace_path_changes_one_typed_field_and_leaves_the_original():
    import pickle

    from dt_drake.core.config import replace_path, replace_paths
    from dt_drake.core.scenario import with_time_step

    s = load_scenario(scenario_file("gaps_open_loop.yaml"))
    coarse = with_time_step(s, 0.005)
    assert (coarse.plant_config.time_step, s.plant_config.time_step) == (0.005, 0.001)
    assert coarse.plant_config.contact_model == s.plant_config.contact_model == "point"
    assert coarse.terrain is s.terrain  # off the path: shared
    moved = replace_paths(s, {"terrain.seed": 7, "pattern.height": 0.28})
    assert (moved.terrain.seed, moved.pattern.height) == (7, 0.28)
    assert (s.terrain.seed, s.pattern.height) == (load_scenario(
        scenario_file("gaps_open_loop.yaml")).terrain.seed, 0.30)
    with pytest.raises(ConfigError, match="^terrain.nope: TerrainConfig has no field 'nope'"):
        replace_path(s, "terrain.nope", 1)
    with pytest.raises(ConfigError, match="plant_config.time_step: must divide the 0.01 s"):
        with_time_step(s, 0.003)
    # A Scenario pickles (its pydrake structs as their fields): typed configs reach workers.
    back = pickle.loads(pickle.dumps(coarse))
    assert back.plant_config.time_step == 0.005
    assert back.plant_config.discrete_contact_approximation == "sap"
    assert back.terrain.widths == s.terrain.widths and back.drive.mu == s.drive.mu
