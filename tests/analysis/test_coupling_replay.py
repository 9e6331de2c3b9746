"""dt_drake.analysis.coupling_replay: the recorded drive replayed through the oscillators alone.

Checked against a policy episode's own log (the replay at the policy's coupling gives back the
phases its Diagram's oscillators logged) and on a drive whose omegas differ per leg (no coupling
lets the phases drift apart; a strong enough trot coupling locks them into the trot)."""

import numpy as np
import pytest

from dt_drake.analysis import coupling_replay as cr
from dt_drake.core import cpg, gaits
from tests.conftest import REPO

TROT_POLICY = REPO / "models" / "policies" / "flat_trot"  # trot-coupled, w_ij = 1


@pytest.fixture(scope="module")
def trot_log(tmp_path_factory):
    """One second of the shipped flat trot policy at 1 ms, as `dt-drake evaluate --log` writes
    it, and its CPG config."""
    from dt_drake.builders.policy import load_policy
    from dt_drake.training.evaluate import evaluate

    path = tmp_path_factory.mktemp("replay") / "episode.npz"
    evaluate(TROT_POLICY, episodes=1, changes={"episode.duration": 1.0}, log=path)
    with np.load(path) as z:
        return {k: z[k] for k in z.files}, load_policy(TROT_POLICY).env_config.scenario.cpg


def test_replay_at_the_policys_own_coupling_gives_back_its_logged_phases(trot_log):
    log, config = trot_log
    assert config.gait == "trot" and config.coupling_strength == 1.0
    theta = cr.replay(log["mu"][:-1], log["omega"][:-1], log["cpg_state"][0], "trot", 1.0,
                      config=config)
    error = np.abs(np.angle(np.exp(1j * (theta - log["cpg_state"][1:, cpg.THETA]))))
    assert len(theta) == 100 and error.max() < 1e-9
    # uncoupled, the same drive leaves other phases
    free = cr.replay(log["mu"][:-1], log["omega"][:-1], log["cpg_state"][0], "trot", 0.0,
                     config=config)
    assert np.abs(np.angle(np.exp(1j * (free - log["cpg_state"][1:, cpg.THETA])))).max() > 1e-3


def test_a_strong_coupling_locks_legs_whose_omegas_differ():
    n = 300
    mu = np.ones((n, 4))
    omega = np.tile([10.0, 20.0, 30.0, 40.0], (n, 1))  # rad/s: a 30 rad/s spread, held
    start = cpg.initial_state(gaits.gait_phases("trot"), amplitude_max=1.0)
    log = {"mu": np.vstack([mu, mu[-1:]]), "omega": np.vstack([omega, omega[-1:]]),
           "cpg_state": start[None, :]}
    share = cr.shares(log, "trot", [0.0, 1.0, 20.0])
    assert share[0.0] < 0.2 and share[1.0] < 0.2  # w_ij = 1: at most 3 r w = 3 rad/s of pull
    assert share[20.0] > 0.9


def test_the_command_refuses_bad_strengths_and_logs_without_a_drive(trot_log, tmp_path, capsys):
    log = tmp_path / "trot.npz"
    np.savez(log, **trot_log[0])
    with pytest.raises(SystemExit):
        cr.main([str(log), "--strengths", "1,x"])
    assert "--strengths: expected numbers" in capsys.readouterr().err
    bare = tmp_path / "bare.npz"
    np.savez(bare, t=np.zeros(3))
    with pytest.raises(SystemExit):
        cr.main([str(bare)])
    assert "no mu, omega, cpg_state array" in capsys.readouterr().err
    # a file that is not there, not an .npz, or whose arrays do not fit: named, no traceback
    text = tmp_path / "notes.txt"
    text.write_text("not a log")
    short = tmp_path / "short.npz"
    np.savez(short, mu=np.ones((5, 4)), omega=np.ones((5, 3)), cpg_state=np.ones((5, 16)))
    for path, says in ((tmp_path / "absent.npz", "cannot read it"),
                       (text, "not an .npz file of arrays"),
                       (short, "omega (5, 3) (expected (5, 4))")):
        with pytest.raises(SystemExit):
            cr.main([str(path)])
        assert f"{path}: {says}" in capsys.readouterr().err
    assert cr.main([str(log), "--strengths", "1,20"]) == 0
    out = capsys.readouterr().out
    assert "w_ij 1: " in out and "w_ij 20: " in out
