"""training/select_checkpoints.py's table cells (its CLI runs in test_train_smoke.py)."""

from tests.conftest import training_script

select = training_script("select_checkpoints.py")


def test_a_foot_with_no_touchdowns_reads_as_a_dash_not_an_error():
    # gap_trot_mixed's 2.5 m course, 700k: FL and RR have no touchdown over the gaps
    summary = {"touchdown_phases": {"gaps": {"phases": [0.0, None, None, 0.71]},
                                    "run_up": {"phases": [0.0, 0.634, 0.486, 0.004]}}}
    assert select.phases(summary, "gaps") == "- - 0.71"
    assert select.phases(summary, "run_up") == "0.63 0.49 0.00"
    assert select.phases(summary, "after") == "-"
    assert select.phases({"touchdown_phases": None}, "gaps") == "-"
    summary.update(gaps_crossed=2, gaps_total=40, falls=10, trot_then_pronk_or_bound=0.0,
                   stride_labels={"run_up": {"trot": 5, "other": 1}})
    assert select.cell(summary).split() == ["2/40", "10", "0.00", "0.83", "0.63", "0.49",
                                            "0.00", "-", "-", "0.71"]


def test_share_of_a_segment_with_no_strides_is_a_dash():
    summary = {"stride_labels": {"run_up": {"trot": 3, "other": 1}, "gaps": {}}}
    assert select.share(summary, "run_up", "trot") == "0.75"
    assert select.share(summary, "gaps", "trot") == "-"
    assert select.share({}, "run_up", "trot") == "-"
