"""dt_drake.analysis.plots on synthetic logs with known strides, gaps and missing ports."""

import numpy as np
import pytest
from matplotlib.image import imread

from dt_drake.core import cpg, robot_state
from dt_drake.analysis.plots import plot_run

DT, N = 0.01, 401  # 4 s at 100 Hz
PERIOD = 50  # samples per stride (2 Hz)
STANCE = 30  # samples in stance (duty 0.6)
# Trot: FR and RL touch down together, FL and RR half a stride later (legs FR, FL, RR, RL).
TOUCHDOWN_OFFSET = (5, 30, 30, 5)
SPEED = 0.5
GAPS = [(0.5, 0.7), (1.2, 1.5)]  # m: the base (x = 0.5 t) is over them for t in [1, 1.4], [2.4, 3]
ALL_FIGURES = {"footfall", "cpg", "drive", "base", "contact_forces", "dcm_offset"}


def trot_log() -> dict:
    k = np.arange(N)
    t = k * DT
    contact = np.stack([np.mod(k - off, PERIOD) < STANCE for off in TOUCHDOWN_OFFSET], axis=1)
    x = np.zeros((N, robot_state.SIZE))
    x[:, 0] = 1.0
    x[:, robot_state.POS] = np.column_stack([SPEED * t, np.zeros(N), np.full(N, 0.3)])
    x[:, robot_state.LIN_VEL.start] = SPEED
    state = np.zeros((N, 16))
    state[:, cpg.R] = 1.0
    state[:, cpg.THETA] = np.mod(2 * np.pi * 2.0 * t[:, None] + [0, np.pi, np.pi, 0], 2 * np.pi)
    return {"t": t, "robot_state": x, "contact_forces": np.where(contact, 80.0, 0.0),
            "cpg_state": state, "dcm_offset": np.column_stack([0.02 * np.sin(t), 0.01 * np.cos(t)]),
            "mu": np.ones((N, 4)), "omega": np.full((N, 4), 12.6), "x_offset": np.zeros((N, 4))}


def test_all_figures_strides_and_gap_spans(tmp_path):
    result = plot_run(trot_log(), tmp_path / "figs", gaps=GAPS, title="synthetic")
    assert {p.stem for p in result.files} == ALL_FIGURES and result.skipped == {}
    for p in result.files:
        assert p.parent == tmp_path / "figs" and p.suffix == ".png"
        image = imread(p)
        assert image.ndim == 3 and image.shape[0] > 200 and image.std() > 0.05
    # FR touches down at samples 5, 55, ..., 355: seven whole strides of 0.5 s, all trot.
    assert [s.label for s in result.strides] == ["trot"] * 7
    np.testing.assert_allclose([s.start for s in result.strides], 0.05 + 0.5 * np.arange(7))
    np.testing.assert_allclose([s.end - s.start for s in result.strides], 0.5)
    # Base over a gap: first and last samples with x in [x_start, x_end].
    np.testing.assert_allclose(result.gap_intervals, [(1.0, 1.4), (2.4, 3.0)], atol=DT + 1e-9)


def test_gaps_come_from_the_log_unless_given(tmp_path):
    logs = trot_log()
    logs["gaps"] = np.array(GAPS[:1])
    assert len(plot_run(logs, tmp_path / "a").gap_intervals) == 1
    assert plot_run(logs, tmp_path / "b", gaps=[]).gap_intervals == []


def test_missing_and_malformed_ports_skip_their_figures(tmp_path):
    logs = trot_log()
    subset = {"t": logs["t"], "robot_state": logs["robot_state"], "omega": logs["omega"],
              "contact_forces": logs["contact_forces"][:, :3]}
    result = plot_run(subset, tmp_path)
    assert [p.name for p in result.files] == ["drive.png", "base.png"]
    assert set(result.skipped) == {"footfall", "cpg", "contact_forces", "dcm_offset"}
    assert result.skipped["footfall"] == "'contact_forces' has shape (401, 3), expected (401, 4)"
    assert result.skipped["cpg"] == "no 'cpg_state' in the log"
    assert result.strides == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.png", "drive.png"]


def test_robot_state_and_times_are_required(tmp_path):
    logs = trot_log()
    with pytest.raises(ValueError, match="no 'robot_state' in the log"):
        plot_run({"t": logs["t"], "contact_forces": logs["contact_forces"]}, tmp_path)
    with pytest.raises(ValueError, match="no 't'"):
        plot_run({"robot_state": logs["robot_state"]}, tmp_path)
    with pytest.raises(ValueError, match="expected \\(401, 37\\)"):
        plot_run({"t": logs["t"], "robot_state": logs["robot_state"][:, :19]}, tmp_path)
    assert list(tmp_path.iterdir()) == []
