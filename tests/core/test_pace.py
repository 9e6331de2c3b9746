import pytest

from dt_drake.core import pace
from dt_drake.core.pace import PaceRecord


@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(pace.time, "perf_counter", lambda: now[0])
    return now


def test_lag_episodes_start_past_the_threshold_and_end_under_half_of_it(clock):
    p = PaceRecord(rate=0.5, threshold=0.004)  # half real time: 2 wall s per simulated s
    p.restart(1.0)
    # (wall s since the restart, simulated s reached): lags 0, 5, 7, 3 (still open), 1 (closes),
    # 6 (a second episode) ms.
    lags = []
    for wall, sim in ((0.0, 1.0), (0.05, 1.02), (0.074, 1.03), (0.086, 1.04), (0.102, 1.05),
                      (0.132, 1.06)):
        clock[0] = 100.0 + wall
        lags.append(p.update(sim))
    assert lags == pytest.approx([0.0, 0.005, 0.007, 0.003, 0.001, 0.006])
    assert p.episodes == [[1.02, pytest.approx(0.007)], [1.06, pytest.approx(0.006)]]
    assert p.max_lag == pytest.approx(0.007)


def test_a_run_ahead_of_its_pace_has_no_lag_episode(clock):
    p = PaceRecord(rate=1.0, threshold=0.004)
    p.restart(0.0)
    clock[0] += 0.001
    assert p.update(0.002) == pytest.approx(-0.001)
    assert p.episodes == [] and p.max_lag == 0.0


def test_before_a_restart_the_lag_is_zero_and_bad_settings_are_refused(clock):
    assert PaceRecord(1.0, 0.004).update(5.0) == 0.0
    with pytest.raises(ValueError, match="rate and threshold"):
        PaceRecord(0.0, 0.004)
