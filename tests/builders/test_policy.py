"""Loading a trained policy refuses what cannot be right: a missing or unreadable observation
normaliser of a run that trained with one, a network that does not fit its env, a file that is
not an SB3 zip.  Each stops `evaluate` (and every other caller of load_policy) with
`error: policy: ...` naming the file, exit 2, before anything is simulated."""

import shutil

import pytest

from dt_drake.cli import main
from dt_drake.core.config import ConfigError
from dt_drake.builders.policy import load_policy
from tests.conftest import REPO

TROT = REPO / "models" / "policies" / "flat_trot"


@pytest.fixture
def trot_copy(tmp_path):
    run = tmp_path / "flat_trot"
    shutil.copytree(TROT, run)
    return run


def test_the_shipped_policy_loads_with_its_normaliser():
    policy = load_policy(TROT)
    assert policy.obs_mean.shape == (policy.observation_size,)
    assert policy.action_size == 8


def _refused(args, capsys) -> str:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: policy: ")
    return err


def test_a_missing_normaliser_is_refused_by_name(trot_copy, capsys):
    (trot_copy / "vecnormalize.pkl").unlink()
    err = _refused(["evaluate", str(trot_copy), "--episodes", "1"], capsys)
    assert f"{trot_copy / 'vecnormalize.pkl'} is missing" in err
    # the same for the Diagram's policy drive (simulate, play and the hardware bridge load it so)
    err = _refused(["simulate", str(REPO / "diagrams" / "flat_trot.yaml"), "--set",
                    f"policy={trot_copy}", "--duration", "0.1"], capsys)
    assert "vecnormalize.pkl is missing" in err


def test_a_run_trained_without_normalisation_needs_none(trot_copy):
    (trot_copy / "vecnormalize.pkl").unlink()
    train = trot_copy / "train.yaml"
    train.write_text(train.read_text() + "normalize_observations: false\n")
    assert load_policy(trot_copy).obs_mean is None


def test_an_unreadable_normaliser_is_refused_by_name(trot_copy, capsys):
    (trot_copy / "vecnormalize.pkl").write_bytes(b"\x80\x04truncated")
    err = _refused(["evaluate", str(trot_copy), "--episodes", "1"], capsys)
    assert f"cannot read the observation statistics {trot_copy / 'vecnormalize.pkl'}" in err


def test_a_network_that_does_not_fit_its_env_is_refused(trot_copy):
    env = trot_copy / "env.yaml"
    env.write_text(env.read_text().replace("groups: [blind]", "groups: [blind, lidar]"))
    with pytest.raises(ConfigError, match=r"has 66 observation values, but the env of .*env.yaml"
                                          r" has 81"):
        load_policy(trot_copy)
    env.write_text(env.read_text().replace("groups: [blind, lidar]", "groups: [blind]")
                   .replace("x_offset: false", "x_offset: true"))
    with pytest.raises(ConfigError, match=r"has 8 action values, but the env .* has 12"):
        load_policy(trot_copy)


def test_a_text_file_named_policy_zip_is_not_a_policy(tmp_path, capsys):
    (tmp_path / "policy.zip").write_text("not a zip\n")
    err = _refused(["evaluate", str(tmp_path / "policy.zip")], capsys)
    assert "is not a zip file (an SB3 policy .zip)" in err


def test_actions_are_clipped_to_the_action_space_of_the_policys_env():
    """act and sample clip to [-1, 1], or to [-4, 4] where the env scales its actions by 0.25
    (SB3's predict clips to the space, not to [-1, 1])."""
    import dataclasses as dc

    import numpy as np

    policy = load_policy(TROT)
    policy.head = (np.zeros_like(policy.head[0]), np.array([9.0, -9.0, 2.0, 0.5] * 2))
    obs = np.zeros(policy.observation_size)
    assert policy.act(obs).tolist() == [1.0, -1.0, 1.0, 0.5] * 2
    policy.env_config = dc.replace(policy.env_config,
                                   action=dc.replace(policy.env_config.action, scale=0.25))
    assert policy.act(obs).tolist() == [4.0, -4.0, 2.0, 0.5] * 2
    policy.log_std = np.full(policy.action_size, -30.0)  # a std of 1e-13: the mean, clipped
    assert policy.sample(obs, np.random.default_rng(0)) == pytest.approx([4.0, -4.0, 2.0, 0.5] * 2)
