"""dt_drake.analysis.report: Table 1's windows report no CV of a window without a whole stride."""

import numpy as np
import pytest

from dt_drake.analysis import metrics as m
from dt_drake.analysis.report import window_metrics


def _signals(contact):
    n = len(contact)
    t = np.arange(n) * 0.01
    base = np.stack([0.5 * t, np.zeros(n), np.full(n, 0.3)], axis=1)
    return m.EpisodeSignals(t=t, base_pos=base, base_ang_vel=np.zeros((n, 3)),
                            joint_torque=np.ones((n, 12)), joint_vel=np.ones((n, 12)),
                            contact_force=np.where(contact, 100.0, 0.0),
                            foot_pos=np.repeat(base[:, None, :], 4, axis=1), mass=12.0)


def test_a_window_without_a_stride_has_no_cv_but_its_cot():
    t = np.arange(300) * 0.01
    # FR touches down at 1.0 s only: no whole stride of its own; the other feet step at 2 Hz
    contact = np.stack([t >= 1.0] + [np.mod(2 * t + k / 4, 1.0) < 0.5 for k in (1, 2, 3)], 1)
    out = window_metrics(_signals(contact), 0.0, 3.0)
    assert out["strides"] == 0
    assert out["cv_stride_duration"] is None and out["cv_stride_length"] is None
    assert out["cot"] == pytest.approx(12 / (12.0 * 9.81 * 0.5))
    stepping = np.stack([np.mod(2 * t + k / 4, 1.0) < 0.5 for k in range(4)], 1)
    full = window_metrics(_signals(stepping), 0.0, 3.0)
    assert full["strides"] >= 4 and full["cv_stride_duration"] == pytest.approx(0.0, abs=1e-9)
    assert window_metrics(_signals(stepping), 2.995, 3.0)["cot"] is None  # one sample
