"""`dt-drake experiment transition` (issue 34's report): the --quick run on untrained stand-ins and
its labels, the premise / verdict / plateau rules on made-up numbers, success over the first gaps
of a course, the learning-curve figure, and bad --runs input.  Reading the run folders:
test_training_runs.py."""

import pytest

from dt_drake.cli import main
from dt_drake.experiments import common, data, transition
from dt_drake.experiments import transition_verdict as v
from tests.experiments.helpers_experiments import assert_png, run_quick


def test_transition_quick_judges_two_stand_ins_and_says_so(tmp_path):
    out = tmp_path / "transition"
    r, wall = run_quick("transition", out)
    assert r["stand_in_label"] == common.STAND_IN_UNTRAINED
    assert r["seeds"] == [transition.SEED, transition.SEED + common.QUICK_EPISODES - 1]
    assert [(e["run"], e["setting"], e["coupling"]) for e in r["runs"]] == [
        ("untrained_none", "a", "none"), ("untrained_trot", "a", "trot")]
    for e in r["runs"]:
        (j,) = e["judged"]
        assert j["samples"] == 0 and e["planned_samples"] is None
        for n in (4, 8):
            course = j["courses"][f"{n} gaps"]
            eps = course["per_episode"]
            assert len(eps) == common.QUICK_EPISODES and all(x["gaps_total"] == n for x in eps)
            row = j["success"][f"{n} gaps"]
            assert (row["crossed"], row["met"]) == (course["gaps_crossed"], course["gaps_total"])
            assert row["rate"]["mean"] == pytest.approx(course["success_rate"]["mean"])
        course = j["courses"]["4 gaps"]
        trot_then = [x["run_up_gait"] == "trot" and x["gaps_gait"] in ("pronk", "bound")
                     for x in course["per_episode"]]
        assert j["transition_rate"] == pytest.approx(sum(trot_then) / len(trot_then))
        figure_course = j["courses"]["8 gaps"]
        assert j["table1"] == figure_course["table1"]
        for segment, counts in figure_course["stride_labels"].items():
            shares = figure_course["gait_shares"][segment]
            assert shares == pytest.approx({k: n / sum(counts.values())
                                            for k, n in counts.items()})
        # the oscillators' gait at every 10 ms sample up to the fall, by segment: the run-up
        # holds them all (the episodes are short)
        oscillators = figure_course["oscillator_shares"]
        assert set(oscillators) <= {"run_up", "gaps", "after"} and "run_up" in oscillators
        assert all(sum(v.values()) == pytest.approx(1.0) for v in oscillators.values())
        assert set(oscillators["run_up"]) <= {"walk", "trot", "pace", "bound", "pronk", "other"}
        assert e["figures"]["learning_curve"] is None  # untrained: no curve
        for name in ("footfall.png", "course.png"):
            assert_png(out / "judged" / e["run"] / "episode" / name)
    # the premise is fed by the measured 4-gap numbers
    none_row = r["runs"][0]["judged"][0]["success"]["4 gaps"]
    premise = r["verdict"]["premise"]["a"]
    assert premise["uncoupled"]["success_4_gaps"] == none_row["crossed"] / none_row["met"]
    assert premise["outcome"] in ("holds", "does not hold", "undecided")
    assert r["verdict"]["premise"]["b"]["outcome"] == "not judged"
    # the uncoupled stand-in gets the plateau line (one policy: too short), the coupled none
    assert list(r["verdict"]["plateau"]) == ["untrained_none"]
    plateau = r["verdict"]["plateau"]["untrained_none"]
    assert plateau["outcome"] == "too short" and plateau["statement"] in r["lines"]
    assert r["lines"][-1] == r["verdict"]["line"] and r["lines"][-1].startswith("Verdict: ")
    md = (out / "results.md").read_text()
    assert common.STAND_IN_UNTRAINED in md and r["verdict"]["line"] in md
    assert plateau["statement"] in md
    j = r["runs"][0]["judged"][0]
    assert j["gaps_pronk_bound"] == transition.pronk_or_bound(j["courses"]["4 gaps"])
    assert "0.38 -> 0.31" in md and "0.84 -> 0.93" in md  # the paper's Table 1 beside ours
    assert "## The oscillators' phases per segment" in md
    assert "![footfall.png of untrained_none](judged/untrained_none/episode/footfall.png)" in md
    print(f"transition --quick: {wall:.1f} s")


def judged(run, setting, coupling, samples, crossed, met=200, rate=0.0, strength=1.0,
           pronk_bound=None):
    return {"run": run, "setting": setting, "coupling": coupling, "samples": samples,
            "coupling_strength": 0.0 if coupling == "none" else strength,
            "success": {"4 gaps": {"crossed": crossed, "met": met}}, "transition_rate": rate,
            "gaps_pronk_bound": pronk_bound}


def test_verdict_and_premise_rules_on_made_up_numbers():
    assert v.verdict([])["line"] == "Verdict: no run judged yet."
    # the paper's picture on (a): the uncoupled policy crosses and transitions, the trot fails
    paper = [judged("none", "a", "none", 5_000_000, 196, rate=0.9),
             judged("trot", "a", "trot", 5_000_000, 26)]
    r = v.verdict(paper)
    assert r["outcome"] == "reproduced" and r["line"].startswith("Verdict: reproduced: ")
    assert r["premise"]["a"]["outcome"] == "holds" and r["premise"]["b"]["outcome"] == "not judged"
    assert "0.98" in r["premise"]["a"]["statement"] and "0.13" in r["premise"]["a"]["statement"]
    # the forced trot (13 of 20 gaps) beside an uncoupled policy crossing all: no premise
    assert v.premise([judged("none", "a", "none", 1, 20, 20), judged("trot", "a", "trot", 1, 13,
                                                                      20)], "a")["outcome"] \
        == "does not hold"
    # at most half of the uncoupled success is a failing trot; under CROSSES nothing is decided
    assert v.premise([judged("n", "a", "none", 1, 160), judged("t", "a", "trot", 1, 80)],
                     "a")["outcome"] == "holds"
    assert v.premise([judged("n", "a", "none", 1, 160), judged("t", "a", "trot", 1, 81)],
                     "a")["outcome"] == "does not hold"
    assert v.premise([judged("n", "a", "none", 1, 149), judged("t", "a", "trot", 1, 0)],
                     "a")["outcome"] == "undecided"
    # the trot run is compared with the uncoupled policy judged nearest its sample count
    two = [judged("n", "a", "none", 1_000_000, 40), judged("n", "a", "none", 5_000_000, 190)]
    assert v.premise(two + [judged("t", "a", "trot", 5_100_000, 10)], "a")["outcome"] == "holds"
    assert v.premise(two + [judged("t", "a", "trot", 1_200_000, 10)], "a")["outcome"] \
        == "undecided"
    # a transition needs both the rate and the 4-gap success, and an uncoupled drive
    assert not v.transitions(judged("n", "a", "none", 1, 189, rate=1.0))  # 0.945 < 0.95
    assert not v.transitions(judged("n", "a", "none", 1, 200, rate=0.79))
    assert not v.transitions(judged("t", "a", "trot", 1, 200, rate=1.0))
    only_b = [judged("n", "a", "none", 7, 200, rate=0.2), judged("o", "b", "none", 9, 190,
                                                                  rate=0.8)]
    assert v.verdict(only_b)["outcome"] == "reproduced in the authors' setting only"
    r = v.verdict(only_b[:1] + [judged("o", "b", "none", 35_000_000, 190, rate=0.5)])
    assert r["outcome"] == "not reproduced at this budget"
    assert "7 in (a), 35,000,000 in (b)" in r["line"]


def test_a_forced_trot_is_a_premise_of_its_own_beside_the_papers_coupling():
    """A run of a stronger trot coupling (w_ij = 20) never stands in for the paper's w_ij = 1:
    each gets its premise line, and the strongest forced run judged is the one compared."""
    runs = [judged("n", "a", "none", 5_000_000, 180), judged("t", "a", "trot", 5_000_000, 170),
            judged("f", "a", "trot", 5_000_000, 30, strength=20.0),
            judged("f10", "a", "trot", 5_000_000, 150, strength=10.0)]
    r = v.verdict(runs)
    assert r["premise"]["a"]["outcome"] == "does not hold"
    assert r["premise"]["a"]["trot"]["run"] == "t"
    forced = r["forced_premise"]["a"]
    assert forced["outcome"] == "holds" and forced["trot"]["run"] == "f"
    assert "with the trot forced (w_ij = 20)" in forced["statement"]
    assert set(r["forced_premise"]) == {"a"}  # no forced run judged on (b): no line for it
    assert [p["setting"] for p in v.premises(r)] == ["a", "b", "a"]
    # without a paper-strength trot run, the w_ij = 1 premise is not judged, whatever is forced
    assert v.premise([runs[0], runs[2]], "a")["outcome"] == "not judged"
    assert v.verdict(runs[:2])["forced_premise"] == {}
    assert [v.coupling_label(j) for j in runs] == ["none", "trot", "trot, w_ij = 20",
                                                   "trot, w_ij = 10"]


def test_step_2_may_stop_on_a_plateau_of_1e7_samples_without_a_gain():
    """The plateau rule on made-up numbers: a span of at least 1e7 samples from the policy judged
    at its start, and no gain above 0.05 in the 4-gap success, the pronk / bound share over the
    gaps or the transition rate; only uncoupled runs get a line."""
    def run(*points):  # (samples, crossed of 200, pronk/bound share over the gaps, rate)
        return [judged("o", "b", "none", s, n, pronk_bound=g, rate=r) for s, n, g, r in points]

    flat = run((5_000_448, 0, None, 0.0), (10_001_000, 6, 0.02, 0.0), (15_001_300, 10, 0.0, 0.0))
    p = v.plateau(flat)
    assert (p["outcome"], p["start"], p["end"], p["gains"]) == ("plateau", 5_000_448,
                                                                15_001_300, [])
    assert "holds from 5,000,448 to 15,001,300 samples" in p["statement"]
    assert "4-gap success 0.00 at the start, at most 0.05 after" in p["statement"]
    # one sample short of 1e7 after the first policy: too short, whatever the numbers
    assert v.plateau(run((5_000_448, 0, None, 0.0), (15_000_447, 0, None, 0.0)))["outcome"] \
        == "too short"
    assert "one policy judged (5,000,448 samples)" in v.plateau(flat[:1])["statement"]
    # a gain in any one measure, at any policy after the start, is a gain
    for gain in ((10_001_000, 11, 0.0, 0.0), (10_001_000, 0, 0.06, 0.0),
                 (10_001_000, 0, None, 0.06)):
        p = v.plateau(run((5_000_448, 0, None, 0.0), gain, (15_001_300, 0, 0.0, 0.0)))
        assert p["outcome"] == "gaining" and p["gains"][0][1] == 10_001_000
    # the span starts at the newest policy at least 1e7 before the newest: an early gain is
    # history (success 0.30 at 1e7 kept to 2e7: a plateau from 1e7)
    p = v.plateau(run((5_000_000, 0, None, 0.0), (10_000_000, 60, 0.1, 0.0),
                      (15_000_000, 62, 0.1, 0.0), (20_000_000, 65, 0.12, 0.0)))
    assert (p["outcome"], p["start"]) == ("plateau", 10_000_000)
    r = v.verdict(flat + [judged("t", "b", "trot", 5_000_000, 5)])
    assert list(r["plateau"]) == ["o"] and r["plateau"]["o"]["outcome"] == "plateau"
    # the training rollouts beside the span's ends, where the judged policies carry them
    flat[0]["training"] = {"window": 500_000, "gap_success": 0.0, "mean_return": 19.0}
    flat[-1]["training"] = {"window": 500_000, "gap_success": 0.002, "mean_return": 19.4}
    assert v.plateau(flat)["statement"].endswith(
        "; in training, over the 500,000 samples up to each end: gaps crossed 0 -> 0.002, "
        "return 19 -> 19.4).")


def test_a_run_short_of_its_plan_is_early_unless_on_a_plateau():
    from dt_drake.experiments import transition_report as report

    def run(name, samples):
        return {"run": name, "planned_samples": 35_000_000, "judged": [{"samples": samples}]}

    result = {"runs": [run("o", 15_008_704), run("p", 5_003_520), run("done", 35_000_000)],
              "verdict": {"plateau": {"o": {"outcome": "plateau"},
                                      "p": {"outcome": "too short"}}}}
    assert report.short_of_plan(result) == [
        "On a plateau, so they may stop short of their plan (the rule above): `o` at 15,008,704 "
        "of 35,000,000 planned samples (43%).", "",
        "Early runs, judged before the end of their training: `p` at 5,003,520 of 35,000,000 "
        "planned samples (14%). Their numbers say where they stand, not where they end.", ""]
    result["verdict"]["plateau"]["o"]["outcome"] = "gaining"
    assert report.short_of_plan(result)[0].startswith("Early runs") and "`o` at" in \
        report.short_of_plan(result)[0]


def test_success_over_the_first_gaps_and_the_learning_curve_figure(tmp_path):
    # (b): success over the first n gaps of a 30-gap course (gaps are crossed in order)
    course = {"per_episode": [{"gaps_crossed": 5, "gaps_total": 30},
                              {"gaps_crossed": 2, "gaps_total": 30}]}
    row = transition.success_row(course, 4)
    assert (row["crossed"], row["met"], row["rate"]["mean"]) == (6, 8, 0.75)
    assert transition.success_row(course, None)["met"] == 60

    (tmp_path / "learning_curve.csv").write_text(
        "timesteps,mean_return,gap_success\n4096,-17.3,0.0\n8192,-18.5,0.25\n")
    png = tmp_path / "curve.png"
    transition.learning_curve_figure(tmp_path / "learning_curve.csv",
                                     [judged("r", "a", "none", 8192, 100)], png, "t")
    assert_png(png)


def test_bad_runs_input_is_named(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "policy.zip").write_text("not a zip")

    def error(*argv):
        assert main(["experiment", "transition", "--out", str(tmp_path / "out"), *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and "Traceback" not in err, err
        return err

    assert "error: --runs: 'gap_premise_none': expected NAME=FOLDER" in error(
        "--runs", "gap_premise_none")
    assert "error: --runs: x: no such folder: /nonexistent" in error("--runs", "x=/nonexistent")
    assert "error: --runs: 'x' is named twice" in error("--runs", f"x={empty}", f"x={empty}")
    assert f"error: --runs: x: {empty} has no policy.zip" in error("--runs", f"x={empty}")
    assert "cannot read the sample count" in error("--runs", f"x={broken}")
    trot = data.path(common.FLAT_POLICIES["trot"])
    assert "not a gap course" in error("--runs", f"flat={trot}")
    assert "--checkpoints: the --quick stand-ins have no checkpoints" in error(
        "--quick", "--checkpoints", "5e6")
    assert "--doc: the document reports measurements" in error("--quick", "--doc",
                                                               str(tmp_path / "t.md"))
    with pytest.raises(SystemExit) as exit_:
        main(["experiment", "transition", "--checkpoints", "0.5"])
    assert exit_.value.code == 2 and "expected a whole sample count" in capsys.readouterr().err
    assert main(["experiment", "table1", "--checkpoints", "5e6"]) == 2
    assert "--checkpoints (only transition)" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # refused before anything ran or was written


def test_gait_shares_name_the_small_remainder_without_rounding_it_to_zero():
    from dt_drake.experiments.transition_report import _shares

    assert _shares(None) == "no stride"
    assert _shares({"trot": 0.7, "other": 0.3}) == "trot 0.70, other 0.30"
    assert _shares({"trot": 0.7, "other": 0.26, "walk": 0.04}) == \
        "trot 0.70, other 0.26 (+0.04 others)"
    assert _shares({"trot": 0.7, "other": 0.298, "walk": 0.002}) == \
        "trot 0.70, other 0.30 (under 0.01 others)"
    # the plateau's gait measure: pronk and bound strides over the gaps, None without a stride
    shares = transition.gait_shares({"gaps": {"trot": 6, "pronk": 3, "bound": 1}, "run_up": {
        "pronk": 5}})
    assert transition.pronk_or_bound({"gait_shares": shares}) == pytest.approx(0.4)
    assert transition.pronk_or_bound({"gait_shares": {"run_up": {"pronk": 1.0}}}) is None


def test_the_runs_table_states_a_paused_runs_training_time_apart():
    from dt_drake.experiments.transition_report import _runs

    def result(wall, idle):
        run = {"run": "r", "setting": "a", "coupling": "none", "planned_samples": None,
               "trained_physics_step_s": 0.0025, "worker_time_steps": [], "train_seed": 0,
               "friction": 0.5, "run_up_m": 3.0,
               "judged": [{"samples": 5_000_000, "wall_s": wall, "idle_s": idle}]}
        return {"runs": [run], "physics_step_s": 0.001, "seeds": [3000, 3049]}

    row = _runs(result(27_000.0, 7_200.0))[4]
    assert "| 7.5 h (5.5 h training, 2.0 h paused) |" in row
    assert "| 7.5 h |" in _runs(result(27_000.0, 100.0))[4]  # minutes of noise: not a pause


def test_the_success_table_sets_the_training_rollouts_beside_each_judged_policy():
    from dt_drake.experiments.transition_report import _success

    def judged_entry(samples, training):
        return {"samples": samples, "success": {"4 gaps": {"crossed": 0, "met": 200,
                                                           "rate": None}},
                "courses": {"its own course": {"falls": 50, "episodes": 50}},
                "transition_rate": 0.0, "training": training}

    window = {"window": 500_000, "samples": [4_500_000, 5_000_000], "gap_success": 0.0004,
              "mean_return": 19.0}
    result = {"runs": [{"run": "o", "judged": [judged_entry(5_000_000, window),
                                               judged_entry(100, None)]}]}
    lines = _success(result)
    assert "over the 500,000 samples up to the policy" in lines[2]
    assert lines[-3].endswith("| 0% | 0.0004 |") and lines[-2].endswith("| 0% | – |")
    result["runs"][0]["judged"] = [judged_entry(100, None)]
    assert not any("training rollouts" in line for line in _success(result))
