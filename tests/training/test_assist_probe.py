"""training/assist_probe.py: a gap policy with a coupling assist on part of the course."""


import gymnasium as gym
import numpy as np
import pytest

from tests.conftest import REPO, training_script

ap = training_script("assist_probe.py")

GAP_POLICY = REPO / "models" / "policies" / "gap_crossing"


def test_frozen_share_counts_only_steps_past_the_line_with_every_omega_held():
    base_x = [0.0, 1.0, 2.0, 2.5, 3.0]
    omega = [[0, 0, 0, 0], [40, 0, 0, 0], [0, 0, 0.5, 0], [0, 40, 0, 0], [0, 0, 0, 0]]
    assert ap.frozen_share(base_x, omega, 2.0) == (3, pytest.approx(2 / 3))
    assert ap.frozen_share(base_x, omega, 5.0) == (0, 0.0)


def test_a_probe_episode_engages_the_coupling_at_its_line_and_counts_the_steps_past_it():
    import dt_drake.envs  # noqa: F401
    from dt_drake.envs.aids import CouplingAssist
    from dt_drake.training.evaluate import load_policy

    policy = load_policy(GAP_POLICY)
    env = gym.make(policy.env_id, config=policy.env_config,
                   overrides=["episode.metrics=true", "episode.terrain_pool=0",
                              "episode.duration=1.5"])
    env.unwrapped.use_aids([CouplingAssist.fixed("pronk", 3.0, engage_before_gap=1.0)])
    row = ap.probe_episode(env, policy, 1000, 1.0)
    assert env.unwrapped._sim.coupling == ("pronk", 3.0)  # the base passed the line
    gap = env.unwrapped._sim.gaps[0][0]
    env.close()
    assert row["line_x"] == pytest.approx(gap - 1.0)
    assert 0 < row["steps_past_line"] < 150  # 1.5 s: the line is passed within the episode
    assert row["base_x_end"] > row["line_x"]


def test_bad_arguments_are_named(capsys):
    with pytest.raises(SystemExit):
        ap.main([str(GAP_POLICY), "--strengths", "a,b"])
    assert "--strengths" in capsys.readouterr().err
    assert ap.main([str(GAP_POLICY), "--engage", "-1"]) == 2
    assert "coupling_assist.engage_before_gap: must be >= 0 m" in capsys.readouterr().err
    assert ap.main([str(REPO / "no_such_run")]) == 2
