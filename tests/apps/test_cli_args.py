"""A command's flags are typed changes on top of the user's --set strings, and win over them."""

import pytest

from dt_drake.apps.cli_args import flag_changes, load_scenario_args
from dt_drake.cli import build_parser
from dt_drake.core.config import ConfigError
from tests.conftest import REPO, scenario_file


def _args(*argv):
    return build_parser().parse_args(["simulate", str(scenario_file("gaps_open_loop.yaml")), *argv])


def test_flags_win_over_the_same_keys_set():
    args = _args("--set", "plant_config.time_step=0.0025", "--set", "terrain.seed=7",
                 "--set", "duration=4", "--set", "cpg.alpha=120",
                 "--time-step", "0.005", "--seed", "3", "--duration", "2")
    assert flag_changes(args) == {"duration": 2.0, "plant_config.time_step": 0.005,
                                  "terrain.seed": 3, "cpg.seed": 3}
    scenario = load_scenario_args(args)
    assert (scenario.plant_config.time_step, scenario.duration) == (0.005, 2.0)
    assert (scenario.terrain.seed, scenario.cpg.seed) == (3, 3)
    assert scenario.cpg.alpha == 120  # a --set with no flag of its key stays


def test_without_flags_the_set_strings_alone_and_a_bad_flag_named():
    scenario = load_scenario_args(_args("--set", "plant_config.time_step=0.0025"))
    assert scenario.plant_config.time_step == 0.0025 and flag_changes(_args()) == {}
    with pytest.raises(ConfigError, match="plant_config.time_step: must divide the 0.01 s"):
        load_scenario_args(_args("--time-step", "0.003"))


def test_train_flags_are_typed_and_win_over_set():
    from dt_drake.training.cli import train_config_of

    config_file = str(REPO / "training" / "configs" / "flat_trot.yaml")
    args = build_parser().parse_args(["train", config_file, "--set", "n_envs=4",
                                      "--set", "seed=9", "--n-envs", "2", "--run-name", "x"])
    config = train_config_of(args)
    assert (config.n_envs, config.seed, config.run_name) == (2, 9, "x")
    assert config.env is not None  # the typed env came with the file, untouched by the flags
    bad = build_parser().parse_args(["train", config_file, "--n-envs", "3",
                                     "--set", "robots_per_worker=2"])
    with pytest.raises(ConfigError, match="robots_per_worker"):
        train_config_of(bad)
