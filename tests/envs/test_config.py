"""EnvConfig loading: files, overrides, make kwargs, errors; the 27 reward cases."""

import re
from pathlib import Path

import gymnasium as gym
import pytest

from dt_drake.core.config import ConfigError
from dt_drake.task.config import EnvConfig, FlatTerrainEnvConfig
from dt_drake.envs.locomotion_env import load_env_config
from tests.conftest import training_script

ROOT = Path(__file__).resolve().parents[2]
REWARD_CASES = ROOT / "training" / "configs" / "reward_cases"


def test_defaults_are_the_papers():
    gap, flat = EnvConfig(), FlatTerrainEnvConfig()
    assert gap.action.mu_range == [0.5, 4.0] and gap.action.omega_range == [0.0, 40.0]
    assert gap.action.x_offset_range == [-0.07, 0.07] and gap.action.size == 12
    assert gap.scenario.cpg.gait == "none" and gap.scenario.terrain.kind == "gaps"
    assert gap.scenario.terrain.gap_width_min == 0.14 and gap.scenario.terrain.num_gaps == 4
    assert gap.episode.v_des_range == [1.0, 1.0] and gap.episode.fall_height == 0.15
    assert flat.action.omega_max_schedule == [30.0, 70.0] and flat.action.size == 8
    assert flat.episode.v_des_range == [0.9, 2.1] and flat.scenario.cpg.gait == "trot"
    assert flat.scenario.terrain.kind == "flat"


def test_make_kwargs_and_overrides(tmp_path):
    path = tmp_path / "env.yaml"
    path.write_text("episode:\n  duration: 2.0\nreward:\n  weights:\n    power: -0.001\n")
    env = gym.make("dt_drake/GapCrossing-v0", config=str(path),
                   overrides=["reward.power_mode=paper_formula"],
                   reward__weights__peak_contact_force=-1e-5)
    cfg = env.unwrapped.config
    assert cfg.episode.duration == 2.0 and cfg.reward.power_mode == "paper_formula"
    # mappings merge with the defaults
    assert cfg.reward.weights == {"forward_progress": 8.0, "peak_contact_force": -1e-5,
                                  "power": -0.001, "base_orientation": -0.25}
    walk = gym.make("dt_drake/FlatTerrain-v0", gait="walk").unwrapped.config
    assert walk.scenario.cpg.gait == "walk" and walk.episode.v_des_range == [0.3, 1.0]


def test_config_instances_and_mappings():
    cfg = EnvConfig()
    cfg.episode.duration = 1.5
    assert load_env_config(EnvConfig, cfg).episode.duration == 1.5
    assert load_env_config(EnvConfig, {"episode": {"duration": 2.5}}).episode.duration == 2.5


@pytest.mark.parametrize("bad, match", [
    (["reward.weights.speed=1.0"], "unknown reward term"),
    (["observation.groups=[blind, sonar]"], "unknown observation group"),
    (["episode.durationn=3"], "unknown key"),
    (["action.mu_range=[4.0, 0.5]"], "min must be <= max"),
    (["reward.power_mode=watts"], "power_mode"),
])
def test_config_errors(bad, match):
    with pytest.raises(ConfigError, match=match):
        load_env_config(EnvConfig, None, bad)


def _generator():
    return training_script("configs/make_reward_cases.py")


def test_reward_cases_are_generated_and_load():
    gen = _generator()
    assert gen.main(["--check"]) == 0
    files = sorted(REWARD_CASES.glob("*.yaml"))
    assert len(files) == 27
    levels = {}
    for path in files:
        n, v, c, f = re.match(r"(\d+)_viability-(\w+)_cot-(\w+)_force-(\w+)\.yaml",
                              path.name).groups()
        cfg = load_env_config(EnvConfig, path)
        w = cfg.reward.weights
        assert w["forward_progress"] == gen.VIABILITY[v] and w["power"] == gen.COT[c]
        assert w["peak_contact_force"] == gen.FORCE[f] and w["base_orientation"] == -0.25
        levels[int(n)] = (v, c, f)
    # Every statement of the paper's Results about the numbering:
    assert levels[19] == ("high", "low", "low") and levels[23] == ("high", "medium", "medium")
    assert levels[1] == ("low", "low", "low")
    assert all(levels[k][0] == "low" for k in range(2, 10))
    assert levels[12] == ("medium", "low", "high")
    assert levels[10][:2] == levels[11][:2] == ("medium", "low")
    assert {levels[10][2], levels[11][2]} == {"low", "medium"}
    assert levels[13][1] == levels[14][1] == "medium"
    assert all(levels[k][2] == "high" for k in (12, 15, 24))
    assert all(levels[k][1] == "high" for k in (16, 17, 18, 25, 26, 27))
    # Case 19 is the GapCrossing-v0 default reward.
    assert load_env_config(EnvConfig, files[18]).reward.weights == EnvConfig().reward.weights
