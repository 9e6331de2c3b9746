"""The env benchmark's physics floor is honest: the plant replay steps the same physics."""

import pytest

from dt_drake.envs import GAP_CROSSING_ID
from dt_drake.envs.bench import ipc_round_trips, main, overhead


@pytest.mark.parametrize("time_step", [0.001, 0.005])
def test_overhead_replays_the_same_physics(time_step):
    o = overhead(GAP_CROSSING_ID, time_step, steps=30, runs=1)
    assert o["physics_steps_per_control_step"] == round(0.01 / time_step)
    assert set(o["us_per_control_step"]) == {"env", "diagram", "plant_replay"}
    assert all(us > 0 for us in o["us_per_control_step"].values())
    # The replayed joint targets drive the plant through the Diagram's trajectory.
    assert o["replay_state_error"] < 1e-9


def test_bad_counts_are_refused(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--runs", "0"])
    assert e.value.code == 2 and "--runs: must be >= 1" in capsys.readouterr().err


def test_ipc_round_trips_cover_both_ways_and_the_work():
    r = ipc_round_trips(round_trips=10, runs=1)
    assert set(r) == {f"{kind}_{ms}ms" for kind in ("pipe", "shared_memory")
                      for ms in ("0", "0.5", "2.7")}
    for name, v in r.items():
        busy_us = float(name.rsplit("_", 1)[1][:-2]) * 1e3
        # A round trip includes the other process's work; the overhead is what it adds.
        assert v["round_trip_us"] >= busy_us
        assert v["overhead_us"] == pytest.approx(v["round_trip_us"] - busy_us)
