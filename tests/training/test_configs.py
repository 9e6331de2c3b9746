"""The shipped training configs load, with the paper's PPO settings and their env configs."""

import re
from pathlib import Path

import pytest

from dt_drake.training.config import load_train_config
from dt_drake.training.train import make_env
from tests.conftest import REPO, run_index

CONFIGS = REPO / "training" / "configs"


def test_ppo_defaults_are_table_s1():
    config = load_train_config(CONFIGS / "flat_trot.yaml")
    p = config.ppo
    assert (p.batch_size, p.minibatch_size, p.n_epochs) == (4096, 128, 10)
    assert (p.learning_rate, p.clip_range, p.ent_coef, p.gamma, p.gae_lambda, p.target_kl) == \
        (1e-4, 0.2, 0.01, 0.99, 0.95, 0.01)
    assert p.hidden_layers == [256, 256] and p.activation == "tanh"
    assert config.total_timesteps == 35_000_000


@pytest.mark.parametrize("name, gait, n_act, omega_max", [
    ("flat_trot", "trot", 8, (30.0, 70.0)), ("flat_walk", "walk", 8, (23.0, 60.0)),
    ("gap_crossing", "none", 12, None)])
def test_env_of_each_config(name, gait, n_act, omega_max):
    config = load_train_config(CONFIGS / f"{name}.yaml")
    env = make_env(config.env_id, config.env_config, config.env_overrides)().unwrapped
    try:
        cfg = env.config
        assert cfg.scenario.cpg.gait == gait
        assert env.action_space.shape == (n_act,)
        if omega_max:
            assert tuple(cfg.action.omega_max_schedule) == omega_max
        else:
            assert cfg.observation.groups == ["blind", "feet_gap_distances"]
            assert cfg.reward.weights["forward_progress"] == 8.0  # case 19: viability high
    finally:
        env.close()


def test_bad_training_config_names_the_key(tmp_path):
    from dt_drake.core.config import ConfigError

    with pytest.raises(ConfigError, match="env_id"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["env_id=Humanoid-v5"])
    with pytest.raises(ConfigError, match="ppo.batch_size"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["n_envs=3"])
    with pytest.raises(ConfigError, match="env_config"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["env_config=missing.yaml"])
    with pytest.raises(ConfigError, match="vec_env.*shared_memory, subprocess"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["vec_env=threads"])
    with pytest.raises(ConfigError, match="processes"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["processes=-1"])
    with pytest.raises(ConfigError, match="update_threads.*>= 1, got 0"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["update_threads=0"])
    with pytest.raises(ConfigError, match="engine.*single, batched"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["engine=gpu"])
    with pytest.raises(ConfigError, match="robots_per_worker.*divide n_envs \\(32\\)"):
        load_train_config(CONFIGS / "flat_trot.yaml", ["engine=batched", "robots_per_worker=3"])
    for aid in (["run_up_restarts.probability=0.5", "run_up_restarts.save_x=[0.5, 1.0]"],
                ["coupling_assist.gait=pronk", "coupling_assist.until=10"]):
        key = aid[0].split(".")[0]
        with pytest.raises(ConfigError, match=f"{key}: not on the batched engine: .*engine: "
                                              "single runs it"):
            load_train_config(CONFIGS / "gap_crossing.yaml", aid)
        assert load_train_config(CONFIGS / "gap_crossing.yaml", ["engine=single", *aid])


def test_smooth_gap_config_differs_from_the_gap_config_only_by_its_training_aids():
    import dataclasses as dc

    plain = load_train_config(CONFIGS / "gap_crossing.yaml")
    smooth = load_train_config(CONFIGS / "gap_crossing_smooth.yaml")
    assert smooth.ppo.ent_coef == 0.0 and smooth.start_x_range == [0.0, 0.9]
    assert smooth.curriculum.promote_at == 0.75
    assert smooth.n_envs == 8 and plain.n_envs == 32  # the batch is the same (session 7)
    assert (smooth.engine, plain.engine) == ("single", "batched")  # the gap config's default
    assert smooth.env_overrides == [*plain.env_overrides, "reward.weights.action_rate=-0.001"]
    assert dc.replace(smooth.ppo, ent_coef=plain.ppo.ent_coef) == plain.ppo
    assert dc.replace(smooth, ppo=plain.ppo, curriculum=plain.curriculum, start_x_range=[],
                      env_overrides=plain.env_overrides, run_name=plain.run_name,
                      n_envs=plain.n_envs, engine=plain.engine,
                      lanes_per_level=plain.lanes_per_level) == plain
    assert smooth.curriculum.gap_widths == plain.curriculum.gap_widths


def test_wider_gap_config_differs_from_the_warm_config_only_by_its_curriculum():
    import dataclasses as dc

    warm = load_train_config(CONFIGS / "gap_crossing_warm.yaml")
    wider = load_train_config(CONFIGS / "gap_crossing_wider.yaml")
    levels = wider.curriculum.gap_widths
    assert levels[:4] == warm.curriculum.gap_widths and levels[3] == [0.14, 0.20]  # the paper's
    assert levels[-1] == [0.14, 0.30]  # the hardware course's widest gap
    assert dc.replace(wider, curriculum=warm.curriculum, run_name=warm.run_name) == warm



def test_phase_config_is_the_wider_task_from_a_gap_policy_within_the_sample_budget():
    """gap_crossing_phases.yaml: the wider config's task, from judged_5.61M, half the training
    episodes at random phases, and no more samples than 1e7 less the lineage's."""
    import dataclasses as dc

    wider = load_train_config(CONFIGS / "gap_crossing_wider.yaml")
    phases = load_train_config(CONFIGS / "gap_crossing_phases.yaml")
    source = REPO / "training" / "runs" / "gap_omega_wider" / "judged_5.61M"
    assert phases.warm_start == str(source.resolve()) and phases.random_phase_share == 0.5
    assert phases.curriculum.gap_widths == wider.curriculum.gap_widths[3:]  # from the paper's on
    assert _to_judged_5_61m() + phases.total_timesteps <= 10_000_000
    assert phases.total_timesteps % phases.ppo.batch_size == 0
    assert dc.replace(phases, curriculum=wider.curriculum, warm_start=wider.warm_start,
                      random_phase_share=0.0, total_timesteps=wider.total_timesteps,
                      run_name=wider.run_name) == wider


def test_coupling_assist_falls_linearly_and_bad_settings_name_the_key():
    from dt_drake.core.config import ConfigError
    from dt_drake.training.config import CouplingAssistConfig

    assist = CouplingAssistConfig(gait="pronk", strength=[1.0, 0.2], until=1000)
    assert [assist.strength_at(n) for n in (0, 500, 1000, 5000)] == [1.0, 0.6, 0.2, 0.2]
    gap = CONFIGS / "gap_crossing.yaml"
    assert load_train_config(gap).coupling_assist.gait == ""  # off by default
    for setting, message in (("coupling_assist.gait=gallop", "coupling_assist.gait"),
                             ("coupling_assist.strength=[1.0]", "coupling_assist.strength"),
                             ("coupling_assist.strength=[1.0, -0.5]", "must be >= 0"),
                             ("coupling_assist.release_before_gap=-1", "release_before_gap"),
                             ("coupling_assist.engage_before_gap=-1", "engage_before_gap"),
                             ("random_phase_share=2", "random_phase_share")):
        with pytest.raises(ConfigError, match=message):
            load_train_config(gap, ["coupling_assist.gait=pronk", "coupling_assist.until=10",
                                    setting])
    with pytest.raises(ConfigError, match="coupling_assist.until"):
        load_train_config(gap, ["coupling_assist.gait=pronk"])
    with pytest.raises(ConfigError, match="already coupled"):  # refused before training
        from dt_drake.training.train import resolved_env_config

        resolved_env_config(load_train_config(CONFIGS / "flat_trot.yaml", [
            "engine=single", "coupling_assist.gait=pronk", "coupling_assist.until=10"]))



def test_pronk_config_is_the_wider_config_held_to_the_pronk_from_the_flat_pronk():
    import dataclasses as dc

    wider = load_train_config(CONFIGS / "gap_crossing_wider.yaml")
    pronk = load_train_config(CONFIGS / "gap_crossing_pronk.yaml")
    assert pronk.env_overrides == [*wider.env_overrides, "scenario.cpg.gait=pronk"]
    assert pronk.warm_start == str((REPO / "training" / "runs" / "flat_pronk_probe").resolve())
    assert dc.replace(pronk, env_overrides=wider.env_overrides, warm_start=wider.warm_start,
                      run_name=wider.run_name) == wider

def _samples(run: str) -> int:
    """The samples a training run reached, kept or removed from the tree: its row of
    training/runs/INDEX.md (test_the_run_index_matches_the_kept_runs checks the kept ones)."""
    return int(run_index()[run]["samples"].replace(",", ""))


def _shipped_samples(policy: str) -> int:
    """The samples a shipped policy (models/policies) reached: its learning curve's last row."""
    import csv

    with open(REPO / "models" / "policies" / policy / "learning_curve.csv") as f:
        return int(list(csv.DictReader(f))[-1]["timesteps"])


def _to_judged_5_61m() -> int:
    """The trot lineage's samples up to gap_omega_wider/judged_5.61M: the shipped flat trot's,
    then gap_omega_wider's to that checkpoint."""
    return _shipped_samples("flat_trot") + _samples("gap_omega_wider/judged_5.61M")


def _policy_samples(folder: Path) -> int:
    """num_timesteps of a folder's policy.zip (SB3 stores it in the zip's `data` JSON)."""
    import json
    import zipfile

    with zipfile.ZipFile(folder / "policy.zip") as z:
        return json.loads(z.read("data"))["num_timesteps"]


def test_the_run_index_matches_the_kept_runs():
    """training/runs/INDEX.md lists every run folder here, with its policy's samples where it
    states a number (a live run's row may say "in training"), and names the commit that holds
    each removed run's files."""
    index = run_index()
    runs = REPO / "training" / "runs"
    for folder in sorted(p for p in runs.iterdir() if p.is_dir()):
        assert any(name.split("/")[0] == folder.name for name in index), folder.name
    for policy in sorted(runs.rglob("policy.zip")):
        name = str(policy.parent.relative_to(runs))
        if index[name]["samples"].replace(",", "").isdigit():
            assert _samples(name) == _policy_samples(policy.parent), name
    removed = [row["files"] for name, row in index.items()
               if "files" in row and not (runs / name).is_dir()]
    assert removed and all(re.fullmatch(r"[0-9a-f]{7}", commit) for commit in removed), removed


def test_assist_config_is_the_paper_setting_with_a_fading_pronk_within_the_sample_budget():
    """gap_crossing_assist.yaml judges as the paper's gap setting (no coupling); its start, the
    pronk-coupled gap_pronk, is what the assist reproduces at strength 1; and with the lineage
    before it (flat_pronk_probe, gap_pronk) it stays within issue 10's 1e7 samples."""
    from dt_drake.training.train import resolved_env_config

    assist = load_train_config(CONFIGS / "gap_crossing_assist.yaml")
    source = REPO / "training" / "runs" / "gap_pronk"  # removed: training/runs/INDEX.md
    assert assist.warm_start == str(source.resolve())
    assert resolved_env_config(assist).scenario.cpg.gait == "none"
    # gap_pronk's oscillators, as the config it was trained with resolves them
    trained = load_train_config(CONFIGS / "gap_crossing_pronk.yaml")
    pronk = resolved_env_config(trained).scenario.cpg
    c = assist.coupling_assist
    assert (pronk.gait, pronk.coupling_strength) == (c.gait, c.strength[0]) == ("pronk", 1.0)
    assert c.strength_at(c.until) == 0.0
    assert _samples("flat_pronk_probe") + _samples("gap_pronk") + assist.total_timesteps <= 1e7


def test_energy_config_is_the_assist_after_its_fade_with_reward_case_22_within_the_budget():
    """gap_crossing_energy.yaml goes on from gap_assist with no coupling and no assist, its
    reward the paper's case 22 (power alpha_3 = -1e-4, the rest as case 19), and with the whole
    lineage (flat_pronk_probe, gap_pronk, gap_assist) within issue 10's 1e7 samples."""
    import dataclasses as dc

    import yaml

    from dt_drake.training.train import resolved_env_config

    energy = load_train_config(CONFIGS / "gap_crossing_energy.yaml")
    assist = load_train_config(CONFIGS / "gap_crossing_assist.yaml")
    assert energy.warm_start == str((REPO / "training" / "runs" / "gap_assist").resolve())
    assert not energy.coupling_assist.gait
    env = resolved_env_config(energy)
    assert env.scenario.cpg.gait == "none"
    case22 = yaml.safe_load(next((CONFIGS / "reward_cases").glob("22_*.yaml")).read_text())
    assert env.reward.weights == case22["reward"]["weights"]
    assert env.reward.weights["power"] == 10 * resolved_env_config(assist).reward.weights["power"]
    assert dc.replace(energy, env_overrides=assist.env_overrides, warm_start=assist.warm_start,
                      total_timesteps=assist.total_timesteps,
                      coupling_assist=assist.coupling_assist, run_name=assist.run_name) == assist
    lineage = sum(_samples(r) for r in ("flat_pronk_probe", "gap_pronk", "gap_assist"))
    assert lineage + energy.total_timesteps <= 1e7


def test_trot_assist_config_is_gap_energy_with_a_run_up_trot_within_the_budget():
    """gap_crossing_trot_assist.yaml goes on from gap_energy's judged_1.3M with its reward
    (case 22) and no coupling over the gaps: the trot's coupling, on the run-up only, fades to 0;
    the run-up is 2.5 m and its restart lines move with it; and the whole lineage
    (flat_pronk_probe, gap_pronk, gap_assist, gap_energy's first 1.3M) stays within 1e7."""
    import dataclasses as dc

    from dt_drake.training.config import CouplingAssistConfig
    from dt_drake.training.train import resolved_env_config

    trot = load_train_config(CONFIGS / "gap_crossing_trot_assist.yaml")
    energy = load_train_config(CONFIGS / "gap_crossing_energy.yaml")
    source = REPO / "training" / "runs" / "gap_energy" / "judged_1.3M"
    assert trot.warm_start == str(source.resolve())
    env = resolved_env_config(trot)
    assert env.scenario.cpg.gait == "none" and env.scenario.terrain.run_up == 2.5
    assert env.reward == resolved_env_config(energy).reward
    c = trot.coupling_assist
    assert (c.gait, c.release_before_gap) == ("trot", 0.5)
    assert c.strength_at(0) > 1 and c.strength_at(c.until) == 0.0
    assert trot.run_up_restarts.save_x == [1.5, 4.4]  # energy's [1.0, 3.4], the run-up 1 m longer
    assert dc.replace(trot, env_overrides=energy.env_overrides, warm_start=energy.warm_start,
                      total_timesteps=energy.total_timesteps, coupling_assist=CouplingAssistConfig(),
                      run_up_restarts=energy.run_up_restarts, run_name=energy.run_name) == energy
    lineage = sum(_samples(r) for r in ("flat_pronk_probe", "gap_pronk", "gap_assist"))
    assert lineage + 1_300_000 + trot.total_timesteps <= 1e7


def test_train_yaml_paths_are_relative_to_its_folder_and_read_back_the_same_files(tmp_path):
    from pydrake.common.yaml import yaml_dump_typed
    import yaml

    from dt_drake.training.config import relative_to

    config = load_train_config(CONFIGS / "gap_crossing_warm.yaml")
    folder = tmp_path / "runs" / "x"
    folder.mkdir(parents=True)
    (folder / "train.yaml").write_text(yaml_dump_typed(relative_to(config, folder)))
    written = yaml.safe_load((folder / "train.yaml").read_text())
    assert not written["env_config"].startswith("/") and not written["warm_start"].startswith("/")
    again = load_train_config(folder / "train.yaml")
    assert (again.env_config, again.warm_start) == (config.env_config, config.warm_start)
    assert again == config


@pytest.mark.parametrize("record", sorted(
    str(p.relative_to(REPO)) for folder in ("training/runs", "models/policies")
    for p in (REPO / folder).rglob("train.yaml")))
def test_each_committed_run_record_reads_on_any_checkout(record):
    """A committed run's train.yaml names its files relative to its own folder, so it loads (and
    resumes) wherever the repository is cloned."""
    text = (REPO / record).read_text()
    assert "env_config: /" not in text and "warm_start: /" not in text
    config = load_train_config(REPO / record)  # its env config is found
    assert not config.warm_start or (Path(config.warm_start) / "policy.zip").is_file()


def test_pronk_assist_over_the_gaps_starts_from_the_trot_lineage_within_the_sample_budget():
    """gap_crossing_pronk_assist_gaps.yaml: judged_5.61M's own setting (reward, observation,
    uncoupled oscillators) on a 2.5 m run-up, with the pronk's coupling over the gaps only,
    fading to 0; the flat trot, judged_5.61M and this run stay within issue 10's 1e7 samples."""
    from dt_drake.training.train import resolved_env_config

    gaps = load_train_config(CONFIGS / "gap_crossing_pronk_assist_gaps.yaml")
    wider = load_train_config(CONFIGS / "gap_crossing_wider.yaml")
    source = REPO / "training" / "runs" / "gap_omega_wider" / "judged_5.61M"
    assert gaps.warm_start == str(source.resolve())
    env = resolved_env_config(gaps)
    assert env.scenario.cpg.gait == "none" and env.scenario.terrain.run_up == 2.5
    assert env.reward == resolved_env_config(wider).reward
    c = gaps.coupling_assist
    assert (c.gait, c.engage_before_gap, c.release_before_gap) == ("pronk", 0.6, None)
    assert c.strength_at(0) > 1 and c.strength_at(c.until) == 0.0
    assert gaps.curriculum.gap_widths[0] == [0.14, 0.20]  # the paper's widths, where it left off
    assert _to_judged_5_61m() + gaps.total_timesteps <= 1e7


def test_mixed_run_up_config_trains_the_trot_lineage_on_every_run_up_within_the_sample_budget():
    """gap_crossing_mixed_run_up.yaml: gap_trot_pronk's setting with no coupling, the paper's gap
    widths only, and episodes starting anywhere on the first half of a 3 m run-up (run-ups of
    1.5 to 3 m, the courses it is judged on); the flat trot, judged_5.61M, gap_trot_pronk and this
    run stay within issue 10's 1e7 samples."""
    from dt_drake.training.train import resolved_env_config

    mixed = load_train_config(CONFIGS / "gap_crossing_mixed_run_up.yaml")
    source = load_train_config(CONFIGS / "gap_crossing_pronk_assist_gaps.yaml")
    assert mixed.warm_start == str((REPO / "training" / "runs" / "gap_trot_pronk").resolve())
    env = resolved_env_config(mixed)
    terrain = env.scenario.terrain
    assert env.scenario.cpg.gait == "none" and not mixed.coupling_assist.gait
    assert env.reward == resolved_env_config(source).reward
    assert (terrain.gap_width_min, terrain.gap_width_max) == (0.14, 0.20)
    assert not mixed.curriculum.gap_widths
    run_ups = [terrain.run_up - x for x in mixed.start_x_range]
    assert run_ups == [3.0, 1.5]
    # the restart lines keep their place relative to the first gap
    assert [terrain.run_up - x for x in mixed.run_up_restarts.save_x] == pytest.approx(
        [2.5 - x for x in source.run_up_restarts.save_x])
    assert _to_judged_5_61m() + _samples("gap_trot_pronk") + mixed.total_timesteps <= 1e7


def test_premise_configs_are_the_papers_gap_task_and_differ_only_by_the_coupling():
    """Issue 34 step 1 (a): from scratch, no training aid, the paper's PyBullet geometry at
    friction 0.5, case 19 and observation case 1; trot-coupled against uncoupled, equal budgets
    of at least 5e6 samples and the same seed."""
    import dataclasses

    from pydrake.common.yaml import yaml_dump_typed

    from dt_drake.training.train import resolved_env_config

    none, trot, forced = (load_train_config(CONFIGS / f"gap_premise_{g}.yaml")
                          for g in ("none", "trot", "trot_forced"))
    envs = {}
    for name, config in (("none", none), ("trot", trot), ("forced", forced)):
        assert config.total_timesteps >= 5_000_000 and config.seed == 0
        assert not (config.warm_start or config.curriculum.gap_widths or config.start_x_range
                    or config.run_up_restarts.probability or config.random_phase_share
                    or config.coupling_assist.gait)
        env = envs[name] = resolved_env_config(config)
        t = env.scenario.terrain
        assert (t.num_gaps, t.gap_width_min, t.gap_width_max, t.platform_length, t.run_up) == \
            (8, 0.14, 0.20, 0.14, 3.0)
        assert env.randomisation.friction == [0.5, 0.5]
        assert env.observation.groups == ["blind", "feet_gap_distances"]
        assert env.reward.weights["forward_progress"] == 8.0  # case 19
    assert [(e.scenario.cpg.gait, e.scenario.cpg.coupling_strength) for e in envs.values()] == \
        [("none", 1.0), ("trot", 1.0), ("trot", 20.0)]  # the forced test: w_ij = 20
    for name in ("trot", "forced"):
        envs[name].scenario.cpg.gait, envs[name].scenario.cpg.coupling_strength = "none", 1.0
        assert yaml_dump_typed(envs["none"]) == yaml_dump_typed(envs[name])
    for config in (trot, forced):
        assert dataclasses.replace(config, env_overrides=none.env_overrides, run_name="") == \
            dataclasses.replace(none, run_name="")


def test_official_config_is_the_authors_isaac_setting():
    """gap_crossing_official.yaml (issue 34, step 1 b): the authors' Isaac Gym setting from their
    public code, with legged_gym's reward scales times the 0.01 s policy period."""
    import numpy as np

    from dt_drake.core.terrain import TerrainMap
    from dt_drake.training.train import resolved_env_config

    config = load_train_config(CONFIGS / "gap_crossing_official.yaml")
    env = resolved_env_config(config)
    s, a, r, e = env.scenario, env.action, env.reward, env.episode
    assert s.plant_config.time_step == 0.0025  # judged at 1 ms
    assert (s.cpg.gait, s.cpg.amplitude_target, s.cpg.alpha, s.cpg.initial_amplitude_max) == \
        ("none", "sqrt_mu", 150.0, 0.1)
    # the tile as its collision mesh makes it: 0.05 m cells, each gap a cell wider
    terrain = TerrainMap(s.terrain)
    edges = [(2.787, 3.087), (3.187, 3.487), (3.587, 3.887), (3.987, 4.387), (4.537, 4.937),
             (5.087, 5.487)]
    np.testing.assert_allclose(terrain.gaps[:6], edges, atol=1e-12)
    assert terrain.gaps[6][0] == pytest.approx(2.787 + 6.0)  # the next tile's, 6 m on
    assert (s.terrain.depth, s.terrain.lateral_width, s.terrain.start_x) == (0.7, 3.0, -0.51)
    assert terrain.gaps[-1][1] > 20.0 * 1.2 + 2.0  # 20 s at the reward's 1.2 m/s stay on it
    assert (a.scale, a.mu_range, a.omega_range, a.x_offset_range) == \
        (0.25, [1.0, 16.0], [-5.0, 40.0], [-0.07, 0.07])
    scales = {"forward_progress": 800.723, "gravity_xy": -20.0, "gravity_z": -30.003,
              "power": -0.01, "peak_contact_force": -0.1, "base_velocity_tracking": 0.01}
    assert {k: w for k, w in r.weights.items() if w} == pytest.approx(
        {k: 0.01 * v for k, v in scales.items()}, rel=1e-12)
    assert (r.v_max, r.overspeed_slope, r.power_mode, r.contact_force_threshold,
            r.velocity_tracking_scale) == (1.2, 0.13, "abs_power", 180.0, 0.25)
    assert (e.duration, e.fall_height, e.trunk_contact_threshold, e.v_des_range) == \
        (20.0, 0.19, 1.0, [1.0, 1.243])
    assert env.randomisation.friction == [0.2, 1.5]
    assert env.randomisation.added_base_mass == [-1.0, 6.0]
    assert env.observation.groups == ["blind", "feet_gap_distances"]  # as gap_premise_*.yaml
    assert (config.engine, config.robots_per_worker, config.n_envs) == ("batched", 16, 32)
    assert config.total_timesteps >= 5_000_000 and config.ppo == load_train_config(
        CONFIGS / "flat_trot.yaml").ppo  # Table S.1
    assert not (config.warm_start or config.curriculum.gap_widths or config.start_x_range
                or config.run_up_restarts.probability or config.random_phase_share
                or config.coupling_assist.gait or config.worker_time_steps)
    single = make_env(config.env_id, config.env_config, config.env_overrides)().unwrapped
    try:
        assert single.action_space.low.tolist() == [-4.0] * 12
        assert single.action_space.high.tolist() == [4.0] * 12
    finally:
        single.close()


def test_the_official_setting_has_a_trot_coupled_twin_that_differs_only_by_the_coupling():
    """Issue 34 step 1 (b): the authors' Isaac setting, uncoupled and trot-coupled."""
    import dataclasses

    from pydrake.common.yaml import yaml_dump_typed

    from dt_drake.training.train import resolved_env_config

    none = load_train_config(CONFIGS / "gap_crossing_official.yaml")
    trot = load_train_config(CONFIGS / "gap_crossing_official_trot.yaml")
    envs = [resolved_env_config(c) for c in (none, trot)]
    assert [e.scenario.cpg.gait for e in envs] == ["none", "trot"]
    envs[1].scenario.cpg.gait = "none"
    assert yaml_dump_typed(envs[0]) == yaml_dump_typed(envs[1])
    assert dataclasses.replace(trot, env_overrides=none.env_overrides, run_name="") == \
        dataclasses.replace(none, run_name="")


@pytest.mark.parametrize("name", ["flat_trot", "flat_walk", "gap_crossing"])
def test_the_shipped_configs_train_on_the_batched_engine(name):
    """Issue 37: the batched engine is the shipped configs' default (its transfer check:
    training/runs/flat_trot_batched): 32 robots split over one process per core, Table S.1's
    batch of 32 x 128; the gap config's curriculum is one of the aids it runs."""
    import dataclasses

    from dt_drake.envs.aids import refused_on_batched
    from dt_drake.training.train import batched_block_sizes, resolved_env_config

    config = load_train_config(CONFIGS / f"{name}.yaml")
    assert (config.engine, config.n_envs, config.robots_per_worker) == ("batched", 32, 0)
    assert config.ppo.batch_size // config.n_envs == 128
    assert batched_block_sizes(dataclasses.replace(config, processes=2)) == [16, 16]
    assert refused_on_batched(config.aids()) == []
    assert [a.KEY for a in config.aids()] == (["curriculum"] if name == "gap_crossing" else [])
    assert config.lanes_per_level == (32 if name == "gap_crossing" else 0)
    resolved_env_config(config)  # its env config is one the batched engine runs
    one = load_train_config(CONFIGS / f"{name}.yaml", ["n_envs=1"])  # the README's smoke run
    assert batched_block_sizes(one) == [1]


def test_batched_robots_split_over_the_processes_unless_the_config_fixes_them():
    from dt_drake.training.train import batched_block_sizes

    def sizes(*overrides):
        return batched_block_sizes(load_train_config(CONFIGS / "flat_trot.yaml",
                                                     ["engine=batched", *overrides]))

    assert sizes("n_envs=32", "processes=2") == [16, 16]
    assert sizes("n_envs=1", "processes=2") == [1]
    assert sizes("n_envs=4", "robots_per_worker=1") == [1, 1, 1, 1]
    assert sizes("n_envs=64", "processes=3") == [22, 21, 21]  # 4096 / 64 steps each
