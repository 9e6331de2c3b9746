"""`dt-drake evaluate`: per-stride gait labels with where they were, transitions, Table 1, the
summary over episodes, the DCM metric and the 100 Hz episode log.

The gait report is checked on a synthetic trot -> pronk episode with known strides (pure numpy);
the whole command on a real 256-step PPO run (as tests/training/test_train_smoke.py makes it) and
on the committed 400k-step flat trot policy.
"""

import json

import numpy as np
import pytest

from dt_drake.core import a1, gaits
from dt_drake.analysis import metrics as m
from dt_drake.analysis.report import metrics_from_logs
from dt_drake.cli import main
from dt_drake.core.config import ConfigError
from dt_drake.core.terrain import TerrainConfig
from dt_drake.training import evaluate as ev
from tests.conftest import REPO

DT = 0.01  # evaluate samples at the 100 Hz control rate
TROT_RUN = REPO / "models" / "policies" / "flat_trot"
CONFIG = REPO / "training" / "configs" / "gap_crossing.yaml"
SMOKE = ["total_timesteps=256", "n_envs=2", "ppo.batch_size=128", "ppo.minibatch_size=64",
         "ppo.n_epochs=1", "checkpoint_every=256",
         "env_overrides=[episode.duration=0.5, scenario.plant_config.time_step=0.005, "
         "episode.terrain_pool=100]"]


# ------------------------------------------------------------------- gait report (synthetic)

SPEED = 1.0  # m/s
GAPS = [(4.0, 4.17), (4.31, 4.5), (4.64, 4.8), (4.94, 5.12)]
# The policy switches a second before the front feet reach gap 1 (the first pronk stride is
# labelled one stride later: the stride across the switch has a foot stepping twice, ambiguous).
T_SWITCH = GAPS[0][0] - a1.HIP_OFFSET_X - 1.0
T_BACK = 5.6  # and back to the trot


def trot_then_pronk(n=int(7.0 / DT)):
    """Trot at 2.5 Hz (duty 0.5) until T_SWITCH, then pronk at 2 Hz until T_BACK, then trot again;
    the base moves at SPEED; torques and joint rates make CoT 0.6 in the trot, 0.9 after it."""
    t = np.arange(n) * DT
    freq = np.where(t < T_SWITCH, 2.5, np.where(t < T_BACK, 2.0, 2.5))
    phase_of_fr = np.cumsum(freq) * DT  # continuous FR phase (cycles)
    pattern = np.where(((t >= T_SWITCH) & (t < T_BACK))[:, None],
                       np.array(gaits.GAIT_PHASES["pronk"]), np.array(gaits.GAIT_PHASES["trot"]))
    phase = np.mod(phase_of_fr[:, None] + pattern / (2 * np.pi) + 0.05, 1.0)
    contact = phase < 0.5
    base = np.stack([SPEED * t, np.zeros(n), np.full(n, 0.3)], axis=1)
    feet = np.repeat(base[:, None, :], 4, axis=1)
    # mechanical power P = 12 |tau qdot|: CoT = P / (m g v)
    mass = 12.0
    cot = np.where(t < T_SWITCH, 0.6, 0.9)
    per_joint = cot * mass * 9.81 * SPEED / 12
    signals = m.EpisodeSignals(
        t=t, base_pos=base, base_ang_vel=np.zeros((n, 3)),
        joint_torque=np.repeat(per_joint[:, None], 12, axis=1), joint_vel=np.ones((n, 12)),
        contact_force=np.where(contact, 150.0, 0.0), foot_pos=feet, mass=mass)
    return signals


def test_segments_follow_the_feet_over_the_gaps():
    assert ev.segment_of(1.0, []) == "flat"
    x0, x1 = GAPS[0][0], GAPS[-1][1]
    assert ev.segment_of(x0 - a1.HIP_OFFSET_X - 0.01, GAPS) == "run_up"
    assert ev.segment_of(x0 - a1.HIP_OFFSET_X + 0.01, GAPS) == "gaps"  # front feet over gap 1
    assert ev.segment_of(x1 + a1.HIP_OFFSET_X - 0.01, GAPS) == "gaps"  # rear feet over gap 4
    assert ev.segment_of(x1 + a1.HIP_OFFSET_X + 0.01, GAPS) == "after"


def test_gait_report_of_a_trot_pronk_trot_episode():
    signals = trot_then_pronk()
    r = ev.gait_report(signals, GAPS)
    json.dumps(r, allow_nan=False)
    strides = r["strides"]
    labels = m.classify_strides(signals.t, signals.contact_force > 1.0,
                                min_swing=m.MIN_SWING_S, min_stance=m.MIN_STANCE_S)
    assert [(s["start_s"], s["gait"]) for s in strides] == labels
    for s in strides:  # base x at the stride's start, and the segment of that x
        assert s["base_x"] == pytest.approx(SPEED * s["start_s"], abs=1e-9)
        assert s["segment"] == ev.segment_of(s["base_x"], GAPS)
    # run-up (after the first second, before the switch): all trot; over the gaps: all pronk
    run_up = [s["gait"] for s in strides
              if s["segment"] == "run_up" and 1.0 <= s["start_s"] < T_SWITCH - 0.8]
    over = [s["gait"] for s in strides if s["segment"] == "gaps"]
    assert run_up == ["trot"] * len(run_up) and len(run_up) >= 3
    assert over == ["pronk"] * len(over) and len(over) >= 2
    assert (r["run_up_gait"], r["gaps_gait"]) == ("trot", "pronk")
    # the same as numbers: FL, RR half a cycle off FR on the run-up,
    # every foot with FR over the gaps
    ph = r["touchdown_phases"]
    assert set(ph) == {"run_up", "gaps", "after"}
    np.testing.assert_allclose(ph["gaps"]["phases"], [0.0, 0.0, 0.0, 0.0], atol=0.03)
    run_up = np.asarray(ph["run_up"]["phases"])
    assert np.all(m._circ_dist(run_up, [0.0, 0.5, 0.5, 0.0]) < 0.1)  # the switch's stride blurs it

    tr = r["transitions"]
    assert [(d["from"], d["to"]) for d in tr] == [("trot", "pronk"), ("pronk", "trot")]
    assert T_SWITCH < tr[0]["time"] <= T_SWITCH + 1.0  # within two strides of the switch
    assert T_BACK < tr[1]["time"] <= T_BACK + 1.0
    assert tr[0]["base_x"] == pytest.approx(SPEED * tr[0]["time"])
    assert tr[0]["segment"] == "run_up" and tr[1]["segment"] == "after"

    # Table 1: split at the trot -> pronk transition; "after" ends at the pronk -> trot one
    table = r["table1"]
    assert table["split_by"] == "transition" and table["split_s"] == tr[0]["time"]
    assert table["before"]["start_s"] == ev.SETTLE_S and table["after"]["end_s"] == tr[1]["time"]
    before = signals.window(ev.SETTLE_S, tr[0]["time"])
    after = signals.window(tr[0]["time"], tr[1]["time"])
    c_b, c_a = before.contact_force > 1.0, after.contact_force > 1.0
    deb = dict(min_swing=m.MIN_SWING_S, min_stance=m.MIN_STANCE_S)
    assert table["before"]["cv_stride_duration"] == pytest.approx(
        m.cv_stride_duration(before.t, c_b, **deb))
    assert table["after"]["cv_stride_length"] == pytest.approx(
        m.cv_stride_length(after.t, c_a, after.foot_pos[:, :, 0], **deb))
    for side, w in (("before", before), ("after", after)):
        assert table[side]["cot"] == pytest.approx(m.cost_of_transport(
            w.joint_torque, w.joint_vel, w.t, w.base_pos[:, 0], w.mass))
    # "before" is the trot but for the stride or two across the switch; "after" the pronk
    assert 0.6 <= table["before"]["cot"] < 0.7 and table["after"]["cot"] == pytest.approx(0.9)
    assert table["before"]["strides"] >= 3 and table["after"]["strides"] >= 3

    # Footholds: the debounced touchdowns whose foot x (here the base's) lies on the gap series.
    holds = r["footholds"]
    tds = np.concatenate(m.touchdown_indices(signals.t, signals.contact_force > 1.0, **deb))
    x = signals.foot_pos[tds, 0, 0]
    x = x[(x > GAPS[0][0] - 0.14) & (x < GAPS[-1][1] + 0.14)]
    assert holds["touchdowns"] == len(x) >= 8
    assert holds["over_gap"] == pytest.approx(np.mean([any(a < v < b for a, b in GAPS)
                                                       for v in x]))


def test_gait_report_without_transition_splits_where_the_gaps_begin():
    signals = trot_then_pronk()
    sig = signals.window(0.0, T_SWITCH)  # trot only, the last metre of it over a gap
    r = ev.gait_report(sig, [(T_SWITCH + a1.HIP_OFFSET_X - 1.0, T_SWITCH)])
    assert r["transitions"] == [] and r["gaps_gait"] == "trot"
    assert r["table1"]["split_by"] == "gaps"
    flat = ev.gait_report(sig, [])
    assert flat["table1"] is None and flat["gaps_gait"] is None and flat["run_up_gait"] == "trot"
    assert flat["footholds"] is None
    assert {s["segment"] for s in flat["strides"]} == {"flat"}


def test_drive_statistics_count_steps_at_the_bounds_and_the_change_per_step():
    n = 100
    omega = np.full((n, 4), 20.0)
    omega[::2, 0], omega[1::2, 0] = 0.0, 40.0  # FR switches between its bounds every step
    omega[:, 1] = 39.0  # FL within 5 % of the upper bound (38 .. 40 rad/s)
    omega[:, 2] = np.linspace(10.0, 30.0, n)  # RR ramps, never near a bound
    mu = np.full((n, 4), 0.5)
    d = ev.drive_statistics({"omega": omega, "mu": mu}, {"omega": (0.0, 40.0), "mu": (0.5, 4.0),
                                                        "x_offset": (-0.07, 0.07)})
    assert set(d) == {"omega", "mu"}  # no x_offset logged: left out
    np.testing.assert_allclose(d["omega"]["at_bounds"], [1.0, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(d["omega"]["mean_step_change"],
                               [1.0, 0.0, 20.0 / (n - 1) / 40.0, 0.0])
    np.testing.assert_allclose(d["mu"]["at_bounds"], [1.0] * 4)
    s = ev.summarize([{"drive": d}, {"drive": {"omega": {"at_bounds": [0.0] * 4,
                                                         "mean_step_change": [0.5] * 4}}}])
    np.testing.assert_allclose(s["drive"]["omega"]["at_bounds"], [0.5, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(s["drive"]["mu"]["at_bounds"], [1.0] * 4)  # only where logged


def test_summary_success_rate_and_gait_fractions():
    eps = [
        {"gaps_total": 4, "gaps_crossed": 4, "success_rate": 1.0, "run_up_gait": "trot",
         "gaps_gait": "pronk", "fell": False, "strides": [
             {"segment": "run_up", "gait": "trot"}, {"segment": "gaps", "gait": "pronk"}],
         "touchdown_phases": {
             "gaps": {"phases": [0.0, 0.95, 0.0, 0.5], "concentration": [1.0] * 4, "strides": 3},
             "run_up": {"phases": [0.0, 0.5, None, 0.0], "concentration": [1.0] * 4,
                        "strides": 2}},
         "table1": {"split_by": "transition",
                    "before": {"cv_stride_duration": 0.4, "cv_stride_length": 0.5, "cot": 0.8},
                    "after": {"cv_stride_duration": 0.3, "cv_stride_length": 0.3, "cot": 1.0}},
         "footholds": {"touchdowns": 30, "over_gap": 0.1, "near_edge": 0.2,
                       "edge_margin_median_m": 0.05, "hind_registration_median_m": 0.02,
                       "hind_registered": 0.8}},
        {"gaps_total": 4, "gaps_crossed": 1, "success_rate": 0.25, "run_up_gait": "trot",
         "gaps_gait": "trot", "fell": True, "strides": [{"segment": "gaps", "gait": "ambiguous"}],
         "footholds": {"touchdowns": 10, "over_gap": 0.3, "near_edge": 0.0,
                       "edge_margin_median_m": 0.03, "hind_registration_median_m": None,
                       "hind_registered": None},
         "touchdown_phases": {
             "gaps": {"phases": [0.0, 0.15, 0.0, 0.5], "concentration": [1.0] * 4, "strides": 1}},
         "table1": None},
        {"gaps_total": 4, "gaps_crossed": 2, "success_rate": 0.5, "run_up_gait": "trot",
         "gaps_gait": "bound", "fell": True, "strides": [], "table1": {
             "split_by": "transition",
             "before": {"cv_stride_duration": 0.2, "cv_stride_length": None, "cot": 0.6},
             "after": {"cv_stride_duration": 0.1, "cv_stride_length": 0.4, "cot": 1.2}}},
        # no transition: split where the gaps begin, kept out of the paper's Table 1
        {"gaps_total": 4, "gaps_crossed": 0, "success_rate": 0.0, "run_up_gait": None,
         "gaps_gait": None, "fell": True, "strides": [], "table1": {
             "split_by": "gaps",
             "before": {"cv_stride_duration": None, "cv_stride_length": None, "cot": 2.0},
             "after": {"cv_stride_duration": 0.9, "cv_stride_length": 0.9, "cot": 3.0}}},
    ]
    s = ev.summarize(eps)
    rates = [1.0, 0.25, 0.5, 0.0]
    assert s["success_rate"]["mean"] == pytest.approx(np.mean(rates))
    assert s["success_rate"]["std"] == pytest.approx(np.std(rates))
    assert s["success_rate_pooled"] == pytest.approx(7 / 16) and s["falls"] == 3
    assert s["trot_then_pronk_or_bound"] == pytest.approx(2 / 4)
    assert s["stride_labels"] == {"run_up": {"trot": 1}, "gaps": {"pronk": 1, "ambiguous": 1}}
    # touchdown phases: the circular mean over the episodes that have the segment
    assert s["touchdown_phases"]["gaps"]["episodes"] == 2
    np.testing.assert_allclose(s["touchdown_phases"]["gaps"]["phases"], [0.0, 0.05, 0.0, 0.5],
                               atol=1e-12)
    assert s["touchdown_phases"]["gaps"]["concentration"][3] == pytest.approx(1.0)
    assert s["touchdown_phases"]["run_up"]["phases"][2] is None  # RR never touched down there
    holds = s["footholds"]
    assert (holds["episodes"], holds["touchdowns"]) == (2, 40)
    assert holds["over_gap"]["mean"] == pytest.approx(0.2)
    assert holds["hind_registered"] == {"mean": 0.8, "std": 0.0, "n": 1}  # a None is left out
    t1 = s["table1"]
    assert t1["episodes"] == 2
    assert t1["before"]["cv_stride_duration"]["mean"] == pytest.approx(0.3)
    assert t1["before"]["cv_stride_length"]["n"] == 1  # a None is left out, not averaged as 0
    assert t1["after"]["cot"]["mean"] == pytest.approx(1.1)
    assert t1["paper"]["before"] == {"cv_stride_duration": 0.38, "cv_stride_length": 0.44,
                                     "cot": 0.84}
    assert t1["paper"]["after"] == {"cv_stride_duration": 0.31, "cv_stride_length": 0.35,
                                    "cot": 0.93}
    at_gaps = s["table1_at_gaps"]
    assert at_gaps["episodes"] == 1 and at_gaps["before"]["cv_stride_duration"] is None
    assert at_gaps["after"]["cot"]["mean"] == pytest.approx(3.0)


def test_summary_text_counts_transitions_names_the_course_and_no_none_gait():
    from dt_drake.training.cli import episode_line, summary_lines

    episode = {"gaps_total": 4, "gaps_crossed": 0, "success_rate": 0.0, "run_up_gait": None,
               "gaps_gait": "trot", "gaps": [[1.5, 1.65]], "fell": True, "fall_time_s": 2.34,
               "strides": [{"segment": "run_up", "gait": "other"}], "table1": {
                   "split_by": "gaps",
                   "before": {"cv_stride_duration": None, "cv_stride_length": None, "cot": 2.0},
                   "after": {"cv_stride_duration": 0.9, "cv_stride_length": 0.9, "cot": 3.0}},
               "seed": 7, "steps": 234, "termination_reason": "fall", "v_des": 1.25,
               "mean_forward_speed_mps": 0.5, "episode_return": 1.0}
    line = episode_line(0, 1, episode)
    assert "(seed 7, v_des 1.25 m/s): 234 steps, fall at 2.34 s" in line
    assert line.endswith(", gaits: run-up no clear gait, gaps trot") and "None" not in line
    result = {"course": {"kind": "gaps", "num_gaps": 8, "gap_widths_m": [0.14, 0.2],
                         "fixed_widths": False, "platform_length_m": 0.14, "run_up_m": 1.5,
                         "lateral_width_m": 10.0, "num_series": 1},
              "policy": "p.zip", "actions": "deterministic", "physics_step_s": 0.001,
              "trained_physics_step_s": 0.0025, "summary": ev.summarize([episode])}
    text = "\n".join(summary_lines(result))
    assert text.startswith("course: 8 gaps of U[0.14, 0.20] m, platforms 0.14 m, run-up 1.50 m, "
                           "10 m wide\n")
    assert "with a transition" not in text  # it has none
    assert "Table 1 over 1 episode(s) without a transition, split where the gaps begin" in text
    assert "before cv_stride_duration - (0.38), cv_stride_length - (0.44), cot 2.00" in text
    assert "None" not in text
    # the authors' course: fixed widths and the strips between them as the terrain lays them
    course = ev.course_of(TerrainConfig(kind="gaps", widths=[0.3, 0.3, 0.4],
                                        platform_lengths=[0.1, 0.15], num_series=5))
    assert course["platform_lengths_m"] == [0.1, 0.15]
    assert summary_lines({**result, "course": course})[0].startswith(
        "course: 3 gaps of 0.30, 0.30, 0.40 m x 5 series, platforms 0.10, 0.15 m, ")


# ------------------------------------------------------------------------ a real tiny PPO run


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    args = ["train", str(CONFIG), "--run-root", str(root), "--run-name", "tiny", "--no-progress"]
    for s in SMOKE:
        args += ["--set", s]
    assert main(args) == 0
    return root / "tiny"


def test_evaluate_tiny_run_reports_gaps_dcm_strides_and_writes_the_log(tiny_run, tmp_path):
    out, log = tmp_path / "eval.json", tmp_path / "ep.npz"
    assert main(["evaluate", str(tiny_run), "--episodes", "2", "--seed", "7", "--json", str(out),
                 "--log", str(log), "--set", "scenario.terrain.run_up=0.2"]) == 0
    result = json.loads(out.read_text())
    assert result["overrides"] == ["scenario.terrain.run_up=0.2"]
    episodes = result["episodes"]
    for e in episodes:
        assert len(e["gaps"]) == 4 and e["gaps"][0][0] == pytest.approx(0.2)
        widths = [b - a for a, b in e["gaps"]]
        assert all(0.14 <= w <= 0.20 for w in widths)
        assert e["gaps_total"] == 4 and 0 <= e["gaps_crossed"] <= 4
        assert e["success_rate"] == e["gaps_crossed"] / 4
        # the env's DCM metric is on in evaluate: a number, not null
        assert isinstance(e["mean_abs_dcm_offset_y"], float) and e["mean_abs_dcm_offset_y"] >= 0
        assert [s["gait"] for s in e["strides"]] == e["gait_per_stride"]
        assert set(e["drive"]) == {"mu", "omega", "x_offset"}
        assert all(0.0 <= v <= 1.0 for d in e["drive"].values() for v in d["at_bounds"])
        for s in e["strides"]:
            assert s["segment"] == ev.segment_of(s["base_x"], e["gaps"])
    s = result["summary"]
    rates = [e["success_rate"] for e in episodes]
    assert s["success_rate"]["mean"] == pytest.approx(np.mean(rates))
    assert s["success_rate"]["std"] == pytest.approx(np.std(rates))
    assert s["table1"]["paper"]["after"]["cot"] == 0.93

    # the first episode's signals at 100 Hz, the keys of simulate --log plus the drive
    logs = np.load(log)
    first = episodes[0]
    n = first["steps"] + 1
    assert logs["t"].shape == (n,)
    np.testing.assert_allclose(np.diff(logs["t"]), 0.01, atol=1e-9)
    for key, size in (("robot_state", 37), ("applied_torques", 12), ("contact_forces", 4),
                      ("cpg_state", 16), ("dcm_offset", 2), ("mu", 4), ("omega", 4),
                      ("x_offset", 4)):
        assert logs[key].shape == (n, size), key
    np.testing.assert_allclose(logs["gaps"], first["gaps"])
    # the drive is the policy's action mapped into the env's ranges (GapCrossing: mu in
    # [0.5, 4], omega in [0, omega_max], x_offset in [-0.07, 0.07])
    assert (logs["mu"] >= 0.5 - 1e-9).all() and (logs["mu"] <= 4.0 + 1e-9).all()
    assert (np.abs(logs["x_offset"]) <= 0.07 + 1e-9).all() and (logs["omega"] >= 0).all()
    # the log is the episode: the metrics that do not depend on the mass are the env's own
    data = {k: logs[k] for k in ("t", "robot_state", "applied_torques", "contact_forces",
                                 "dcm_offset")}
    again = metrics_from_logs(data, a1.TOTAL_MASS, first["gaps"], fell=first["fell"])
    for key in ("distance_m", "min_base_height_m", "peak_force_n", "mean_abs_dcm_offset_y"):
        assert again[key] == pytest.approx(first[key], rel=1e-12), key
    assert again["gaps_crossed"] == first["gaps_crossed"]
    assert again["gait_per_stride"] == first["gait_per_stride"]


def test_evaluate_draws_fresh_courses_not_the_training_pool(tiny_run, tmp_path):
    """The run trained on terrain seeds 0..199 (two workers, pools of 100): evaluate's courses
    come from each episode's own seed, so none of its episodes repeats a training terrain."""
    from dt_drake.builders.policy import load_policy
    from dt_drake.core.terrain import TerrainMap

    terrain = load_policy(tiny_run).env_config.scenario.terrain
    assert load_policy(tiny_run).env_config.episode.terrain_pool == 100
    pool = {tuple(np.round(TerrainMap(terrain, seed).gaps, 9).ravel()) for seed in range(200)}
    out = tmp_path / "eval.json"
    assert main(["evaluate", str(tiny_run), "--episodes", "3", "--seed", "11", "--json",
                 str(out)]) == 0
    courses = [tuple(np.round(e["gaps"], 9).ravel())
               for e in json.loads(out.read_text())["episodes"]]
    assert len(set(courses)) == 3 and not set(courses) & pool
    # an explicit override still wins: a pool of one is the training terrain of seed 0
    assert main(["evaluate", str(tiny_run), "--episodes", "1", "--json", str(out),
                 "--set", "episode.terrain_pool=1"]) == 0
    course = tuple(np.round(json.loads(out.read_text())["episodes"][0]["gaps"], 9).ravel())
    assert course == tuple(np.round(TerrainMap(terrain, terrain.seed).gaps, 9).ravel())


def test_stochastic_evaluation_samples_with_the_training_std(tiny_run, tmp_path):
    """--stochastic draws mean + std N(0, 1) from a generator seeded with each episode's seed:
    repeatable, and not the deterministic episode."""
    from dt_drake.builders.policy import load_policy

    policy = load_policy(tiny_run)
    obs = np.linspace(-1.0, 1.0, policy.observation_size)
    mean = policy.mean(obs)
    assert policy.log_std.shape == mean.shape
    policy.log_std = np.full_like(mean, np.log(0.01))
    expected = np.clip(mean + 0.01 * np.random.default_rng(5).standard_normal(mean.size), -1, 1)
    np.testing.assert_allclose(policy.sample(obs, np.random.default_rng(5)), expected, atol=1e-15)
    policy.log_std = None
    with pytest.raises(ConfigError, match="no exploration std"):
        policy.sample(obs, np.random.default_rng(5))

    runs = {}
    for name, stochastic in (("sampled", True), ("again", True), ("mean", False)):
        log = tmp_path / f"{name}.npz"
        result = ev.evaluate(tiny_run, episodes=1, seed=3, stochastic=stochastic, log=log)
        assert result["actions"] == ("sampled" if stochastic else "deterministic")
        runs[name] = np.load(log)["mu"]
    np.testing.assert_array_equal(runs["sampled"], runs["again"])
    n = min(len(runs["sampled"]), len(runs["mean"]))
    assert not np.allclose(runs["sampled"][1:n], runs["mean"][1:n])


def test_a_mixed_step_run_reports_the_steps_its_workers_trained_at(tiny_run, tmp_path, capsys):
    """env.yaml holds one physics step; a run with `worker_time_steps` trained at those, and
    evaluate says so (not env.yaml's step)."""
    import shutil

    from dt_drake.builders.policy import load_policy

    assert load_policy(tiny_run).trained_step_record == 0.005  # SMOKE's one step
    mixed = tmp_path / "mixed"
    shutil.copytree(tiny_run, mixed, ignore=shutil.ignore_patterns("tb", "checkpoints"))
    train_yaml = mixed / "train.yaml"
    plain = train_yaml.read_text()
    assert "\nworker_time_steps: []\n" in plain  # the resolved config records it
    train_yaml.write_text(plain.replace("worker_time_steps: []",
                                        "worker_time_steps: [0.001, 0.0025]"))
    assert load_policy(mixed).trained_step_record == [0.001, 0.0025]
    out = tmp_path / "eval.json"
    assert main(["evaluate", str(mixed), "--episodes", "1", "--json", str(out),
                 "--set", "episode.duration=0.2"]) == 0
    assert json.loads(out.read_text())["trained_physics_step_s"] == [0.001, 0.0025]
    assert "at 1 ms physics (trained at 1, 2.5 ms)" in capsys.readouterr().out
    train_yaml.write_text(plain.replace("worker_time_steps: []", "worker_time_steps: fast"))
    with pytest.raises(ConfigError, match="worker_time_steps must be a list of seconds"):
        load_policy(mixed)


# ------------------------------------------------------------- the committed flat trot policy

def test_evaluate_committed_trot_policy_labels_its_strides_trot(tmp_path, capsys):
    out = tmp_path / "trot.json"
    assert main(["evaluate", str(TROT_RUN), "--episodes", "1", "--json", str(out),
                 "--set", "episode.duration=4"]) == 0
    e = json.loads(out.read_text())["episodes"][0]
    # its touchdown phases read a trot: FL and RR half a stride after FR, RL with it
    phases = e["touchdown_phases"]["flat"]
    assert np.all(m._circ_dist(phases["phases"], [0.0, 0.5, 0.5, 0.0]) < 0.1), phases
    assert min(phases["concentration"]) > 0.9
    assert "touchdown phase in FR's stride FR FL RR RL 0.00 " in capsys.readouterr().out
    assert not e["fell"] and e["mean_forward_speed_mps"] > 0.8
    late = [s["gait"] for s in e["strides"] if s["start_s"] >= 1.0]
    assert len(late) >= 8
    assert late.count("trot") >= 0.8 * len(late), late
    assert e["run_up_gait"] == "trot" and e["transitions"] == [] and e["table1"] is None
    assert {s["segment"] for s in e["strides"]} == {"flat"}
    # consecutive strides advance the base: stride length = base travel between starts
    xs = [s["base_x"] for s in e["strides"]]
    assert all(b > a for a, b in zip(xs, xs[1:]))


def test_random_phases_start_each_episode_at_its_own_recorded_phases(tiny_run, tmp_path):
    """--random-phases: each episode records the phases it started at, the log's first CPG state
    holds them, and a plain evaluation starts at the trot's and records none."""
    from dt_drake.core import cpg, gaits

    out, log = tmp_path / "eval.json", tmp_path / "ep.npz"
    assert main(["evaluate", str(tiny_run), "--episodes", "2", "--seed", "5", "--random-phases",
                 "--json", str(out), "--log", str(log)]) == 0
    result = json.loads(out.read_text())
    assert result["initial_phases"] == "random"
    first, second = (np.asarray(e["initial_phases"]) for e in result["episodes"])
    assert np.ptp(first - second) > 0.1
    np.testing.assert_allclose(np.load(log)["cpg_state"][0][cpg.THETA], first, atol=1e-9)
    plain = ev.evaluate(tiny_run, episodes=1, seed=5, log=log)
    assert plain["initial_phases"] == "the gait's" and "initial_phases" not in plain["episodes"][0]
    np.testing.assert_allclose(np.load(log)["cpg_state"][0][cpg.THETA],
                               np.mod(gaits.gait_phases("trot"), 2 * np.pi), atol=1e-9)


def test_seed_blocks_split_consecutive_seeds_evenly():
    assert ev.seed_blocks(3000, 50, 2) == [(3000, 25), (3025, 25)]
    assert ev.seed_blocks(7, 5, 3) == [(7, 2), (9, 2), (11, 1)]
    assert ev.seed_blocks(0, 2, 4) == [(0, 1), (1, 1)]  # never an empty block


def test_workers_give_the_serial_episodes_summary_log_and_progress(tiny_run, tmp_path):
    """--workers 2 runs seeds 11 and 12 in two Ray workers: every episode, the summary, the
    first episode's log and the progress lines are the one-process run's; a bad override is
    still the serial ConfigError, not a Ray traceback."""
    from dt_drake.training import local_ray

    serial_log, parallel_log = tmp_path / "serial.npz", tmp_path / "parallel.npz"
    heard = {"serial": [], "parallel": []}
    options = dict(episodes=2, seed=11, overrides=["scenario.terrain.run_up=0.2"])
    serial = ev.evaluate(tiny_run, **options, log=serial_log,
                         progress=lambda k, e: heard["serial"].append((k, e["seed"])))
    with local_ray.session(2):
        parallel = ev.evaluate(tiny_run, **options, log=parallel_log, workers=2,
                               progress=lambda k, e: heard["parallel"].append((k, e["seed"])))
        with pytest.raises(ConfigError, match="nonsense"):
            ev.evaluate(tiny_run, episodes=2, seed=11, workers=2,
                        overrides=["episode.nonsense=1"])
    assert heard["parallel"] == heard["serial"] == [(0, 11), (1, 12)]
    assert json.dumps(parallel, sort_keys=True) == json.dumps(serial, sort_keys=True)
    assert parallel["summary"]["episodes"] == 2 and parallel["seeds"] == [11, 12]
    with np.load(serial_log) as a, np.load(parallel_log) as b:
        assert sorted(a.files) == sorted(b.files)
        for key in a.files:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
