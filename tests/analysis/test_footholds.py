"""Foothold margins and direct registering on hand-made touchdowns (no simulation)."""

import numpy as np
import pytest

from dt_drake.analysis.footholds import (REGISTER_WITHIN_M, SERIES_MARGIN_M, edge_margins,
                                         foothold_report, registration_distances)

GAPS = [(1.0, 1.2), (1.34, 1.5)]


def test_edge_margins_are_signed_distances_to_the_nearest_edge():
    m = edge_margins([0.9, 1.05, 1.19, 1.25, 1.34, 1.45, 1.6], GAPS)
    np.testing.assert_allclose(m, [0.1, -0.05, -0.01, 0.05, 0.0, -0.05, 0.1], atol=1e-12)
    with pytest.raises(ValueError, match="at least one gap"):
        edge_margins([1.0], [])


def test_registration_pairs_each_hind_foot_with_its_own_sides_front_footprints():
    # FR and FL land at 1.0 and 1.3; RR lands 1 cm behind FR's print, RL 5 cm ahead of FL's.
    t = [np.array([0.1]), np.array([0.2]), np.array([0.5]), np.array([0.6])]
    x = [np.array([1.0]), np.array([1.3]), np.array([0.99]), np.array([1.35])]
    np.testing.assert_allclose(registration_distances(t, x), [0.01, 0.05], atol=1e-12)
    # A hind touchdown before any front one on its side has nothing to register to.
    t[2] = np.array([0.05])
    np.testing.assert_allclose(registration_distances(t, x), [0.05], atol=1e-12)


def test_the_report_counts_the_series_touchdowns_only():
    far = GAPS[-1][1] + SERIES_MARGIN_M + 0.1  # after the series: left out
    t = [np.array([0.1, 0.4, 2.0]), np.array([0.2, 0.5]), np.array([0.6, 0.9]),
         np.array([0.7, 1.0])]
    x = [np.array([1.25, 1.55, far]), np.array([1.3, 1.6]), np.array([1.26, 1.1]),
         np.array([1.31, 1.62])]
    r = foothold_report(t, x, GAPS)
    assert r["touchdowns"] == 8
    assert r["over_gap"] == pytest.approx(1 / 8)  # RR at 1.1
    # Within a foot radius (2 cm) of an edge: none (the nearest, RL at 1.31, is 3 cm off).
    assert r["near_edge"] == pytest.approx(0.0)
    assert r["edge_margin_median_m"] == pytest.approx(0.05)
    # RR: 1 cm from FR's 1.25, then 15 cm from it; RL: 1 cm from FL's 1.3, 2 cm from its 1.6.
    assert r["hind_registration_median_m"] == pytest.approx(0.015)
    assert r["hind_registered"] == pytest.approx(3 / 4)
    assert REGISTER_WITHIN_M == 0.03
    assert foothold_report(t, x, []) is None
