"""Warm start: the committed flat trot policy mapped onto the gap-crossing task keeps its drive."""

import pickle

import numpy as np
import pytest

from dt_drake.cli import main
from dt_drake.builders.policy import load_env_config, load_policy
from dt_drake.task.actions import ActionMap
from dt_drake.task.config import omega_upper_bound
from dt_drake.training import warm_start as ws
from dt_drake.training.config import load_train_config
from dt_drake.training.train import resolved_env_config
from tests.conftest import REPO

FLAT = REPO / "models" / "policies" / "flat_trot"
CONFIG = REPO / "training" / "configs" / "gap_crossing_warm.yaml"


@pytest.fixture(scope="module")
def envs():
    source = load_env_config("dt_drake/FlatTerrain-v0", FLAT / "env.yaml")
    return source, resolved_env_config(load_train_config(CONFIG))


def _drive(env_config, u, v_des=1.0):
    m = ActionMap(env_config.action)
    m.set_omega_max(omega_upper_bound(env_config.action, v_des, env_config.episode.v_des_range))
    return np.concatenate(m.drive(np.asarray(u)))


def test_the_warm_config_starts_from_the_flat_trot_policy(envs):
    source, target = envs
    assert load_train_config(CONFIG).warm_start == str(FLAT.resolve())
    assert source.action.size == 8 and target.action.size == 12
    assert target.scenario.cpg.gait == "none"  # the paper's gap setting: no coupling


def test_action_links_give_the_source_drive_values(envs):
    source, target = envs
    links = ws.action_links(source, target)
    assert [l.target for l in links] == list(range(12))
    assert [l.source for l in links] == list(range(8)) + [None] * 4  # x_off is new
    # omega: the flat policy's [0, f(1 m/s)] = [0, 33.3] against the gap task's [0, 40].
    assert links[4].k == pytest.approx((30 + 40 * 0.1 / 1.2) / 40)
    u = np.random.default_rng(0).uniform(-1, 1, 8)
    mapped = np.zeros(12)
    for l in links[:8]:
        mapped[l.target] = l.k * u[l.source] + l.c
    np.testing.assert_allclose(_drive(target, mapped)[:8], _drive(source, u)[:8], atol=1e-12)
    assert np.all(_drive(target, mapped)[8:] == 0)  # x_off at the middle of [-0.07, 0.07]


def test_a_range_of_commanded_speeds_is_refused(envs):
    source, target = envs
    target.episode.v_des_range = [0.9, 1.1]
    try:
        with pytest.raises(ws.ConfigError, match="v_des"):
            ws.action_links(source, target)
    finally:
        target.episode.v_des_range = [1.0, 1.0]


def test_a_scaled_action_is_refused(envs):
    """The action map assumes a in [-1, 1]: an env with action.scale (the official setting's
    0.25) on either side is refused by name."""
    import copy

    for side, name in enumerate(("source", "target")):
        pair = [copy.deepcopy(env) for env in envs]
        pair[side].action.scale = 0.25
        with pytest.raises(ws.ConfigError, match=f"the {name} env scales its actions"):
            ws.action_links(*pair)


@pytest.fixture(scope="module")
def flat_arrays():
    """The flat trot policy's arrays as `transplant` takes them, and its normalisation count."""
    from stable_baselines3 import PPO

    src = ws._arrays(PPO.load(str(FLAT / "policy.zip"), device="cpu").policy)
    with open(FLAT / "vecnormalize.pkl", "rb") as f:
        rms = pickle.load(f).obs_rms
    src.update(obs_mean=np.asarray(rms.mean, float), obs_var=np.asarray(rms.var, float))
    return src, rms.count


def _forward(net, obs):
    z = np.clip((obs - net["obs_mean"]) / np.sqrt(net["obs_var"] + 1e-8), -10, 10)
    h = v = z
    for W, b in net["pi"]:
        h = np.tanh(W @ h + b)
    for W, b in net["vf"]:
        v = np.tanh(W @ v + b)
    return (net["action"][0] @ h + net["action"][1],
            float((net["value"][0] @ v + net["value"][1])[0]))


def test_transplant_keeps_the_drive_and_the_value_of_the_flat_policy(envs, flat_arrays):
    source, target = envs
    src, _ = flat_arrays
    new = ws.transplant(src, source, target)
    links = ws.action_links(source, target)
    obs_links = ws.observation_links(source, target, links)
    assert len(obs_links) == 78 and sum(s is not None for _, s, _, _ in obs_links) == 66
    held = ws.held_inputs(source, target)
    assert held == {69: (65, 1.0)}  # the commanded speed, 1 m/s on the gaps
    rng = np.random.default_rng(1)
    for _ in range(20):
        x_s = src["obs_mean"] + np.sqrt(src["obs_var"]) * rng.standard_normal(66)
        x_s[65] = 1.0  # the one speed the gap task commands
        x_t = rng.uniform(-1, 1, 78)  # the gap distances and x_off inputs: anything
        for i, s, k, c in obs_links:
            if s is not None:
                x_t[i] = k * x_s[s] + c
        u_s, v_s = _forward(src, x_s)
        u_t, v_t = _forward(new, x_t)
        for l in links:
            want = 0.0 if l.source is None else l.k * u_s[l.source] + l.c
            assert u_t[l.target] == pytest.approx(want, abs=1e-6)
        assert v_t == pytest.approx(v_s, abs=1e-6)
    assert new["log_std"][4] == pytest.approx(src["log_std"][4] + np.log(links[4].k))


def test_the_held_speed_input_cannot_drift_with_the_normalisation(envs, flat_arrays):
    """Gap training updates the running statistics with v_des = 1 only: carried over, the source's
    (mean 1.48, std 0.35) would move towards 1 and the command the network sees with them; folded,
    the input normalises to 0 at any count and has no weight."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd

    source, target = envs
    src, count = flat_arrays
    # The source's view of 1 m/s.
    assert abs((1.0 - src["obs_mean"][65]) / np.sqrt(src["obs_var"][65])) > 1.0
    new = ws.transplant(src, source, target)
    assert np.all(new["pi"][0][0][:, 69] == 0) and np.all(new["vf"][0][0][:, 69] == 0)
    running = RunningMeanStd(shape=(78,))
    running.mean, running.var = new["obs_mean"].copy(), new["obs_var"].copy()
    running.count = count
    batch = np.random.default_rng(3).uniform(-1, 1, (4096, 78))
    batch[:, 69] = 1.0
    for _ in range(100):
        running.update(batch)
    assert (1.0 - running.mean[69]) / np.sqrt(running.var[69] + ws.NORM_EPS) == 0.0



def test_a_gap_policy_transplants_onto_the_gap_task_unchanged():
    """gap_crossing_phases.yaml starts from a gap policy: every input and action carries over
    one to one and the network computes the source's drive and value (its held 1 m/s command,
    whose statistics the source's training moved, folded in at the source's own view of it)."""
    from stable_baselines3 import PPO

    source_dir = REPO / "training" / "runs" / "gap_omega_wider" / "judged_5.61M"
    target = resolved_env_config(load_train_config(CONFIG.with_name("gap_crossing_phases.yaml")))
    source = load_env_config("dt_drake/GapCrossing-v0", source_dir / "env.yaml")
    src = ws._arrays(PPO.load(str(source_dir / "policy.zip"), device="cpu").policy)
    with open(source_dir / "vecnormalize.pkl", "rb") as f:
        rms = pickle.load(f).obs_rms
    src.update(obs_mean=np.asarray(rms.mean, float), obs_var=np.asarray(rms.var, float))
    links = ws.action_links(source, target)
    assert [(l.source, l.k, l.c) for l in links] == [(i, 1.0, 0.0) for i in range(12)]
    new = ws.transplant(src, source, target)
    np.testing.assert_array_equal(new["log_std"], src["log_std"])
    rng = np.random.default_rng(2)
    for _ in range(20):
        x = src["obs_mean"] + np.sqrt(src["obs_var"]) * rng.standard_normal(78)
        x[69] = 1.0  # the commanded speed
        (u_s, v_s), (u_t, v_t) = _forward(src, x), _forward(new, x)
        np.testing.assert_allclose(u_t, u_s, atol=1e-9)
        assert v_t == pytest.approx(v_s, abs=1e-9)

def test_train_warm_starts_a_new_run_from_the_flat_policy(tmp_path, capsys):
    # A learning rate of 1e-12: the one update leaves the transplanted network as it was.
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "w", "--no-progress"]
    for s in ["total_timesteps=64", "n_envs=1", "ppo.batch_size=64", "ppo.minibatch_size=64",
              "ppo.n_epochs=1", "ppo.learning_rate=1e-12", "checkpoint_every=64",
              "worker_time_steps=[]", "curriculum.gap_widths=[]", "run_up_restarts.probability=0",
              "env_overrides=[episode.duration=0.3, scenario.plant_config.time_step=0.005]"]:
        args += ["--set", s]
    assert main(args) == 0
    assert "warm start from" in capsys.readouterr().out
    warm, flat = load_policy(tmp_path / "w"), load_policy(FLAT)
    source, target = flat.env_config, warm.env_config
    obs_links = ws.observation_links(source, target, ws.action_links(source, target))
    rng = np.random.default_rng(2)
    x_s = flat.obs_mean + np.sqrt(flat.obs_var) * rng.standard_normal(66)
    x_s[65] = 1.0  # the gap task's commanded speed
    x_t = rng.uniform(-1, 1, 78)
    for i, s, k, c in obs_links:
        if s is not None:
            x_t[i] = k * x_s[s] + c
    links = ws.action_links(source, target)
    want = np.array([l.k * flat.mean(x_s)[l.source] + l.c if l.source is not None else 0.0
                     for l in links])
    # The rollout's 64 observations moved the normalisation by a little (count ~8e5).
    np.testing.assert_allclose(warm.mean(x_t), want, rtol=0, atol=0.01)
    # A resumed run continues its checkpoint; the warm start is not applied again.
    assert main(args + ["--resume", "--total-timesteps", "128"]) == 0
    assert "warm start from" not in capsys.readouterr().out


def test_a_missing_warm_start_folder_fails_before_the_run_starts(tmp_path, capsys):
    args = ["train", str(CONFIG), "--run-root", str(tmp_path), "--run-name", "w",
            "--set", f"warm_start={tmp_path / 'nowhere'}"]
    assert main(args) == 2
    assert "nowhere" in capsys.readouterr().err
    assert not (tmp_path / "w").exists()
