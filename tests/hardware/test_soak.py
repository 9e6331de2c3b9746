"""`dt-drake soak`, CI-sized: the simulated A1 and the bridge as two processes over LCM UDP
multicast inside a network namespace of their own (`unshare -n`), every fault class of the link
once, and the issue's measurements asserted on the report (issue 38, point 2)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from dt_drake.core import link_faults
from dt_drake.lcm import checks
from dt_drake.lcm.unitree import LowCmd, LowState, PayloadError
from dt_drake.core.soak_config import FAULTS, RATE_FAULTS, FaultRates, load_soak_config
from tests.conftest import REPO


def _namespaces() -> str | None:
    try:
        done = subprocess.run(["unshare", "-n", "--", "true"], capture_output=True, text=True)
    except FileNotFoundError:
        return "no unshare (util-linux)"
    return None if done.returncode == 0 else f"unshare -n refused: {done.stderr.strip()}"


# Short segments: one cycle of the program in about 10 simulated seconds.
CI = ["settle=0.2", "mild_duration=2", "segment=0.3"]


@pytest.mark.skipif(_namespaces() is not None, reason=str(_namespaces()))
def test_a_soak_over_every_fault_class_keeps_the_limits_and_recovers(tmp_path):
    out = tmp_path / "soak"
    # 12 simulated seconds at 0.4 x real time: about 45 s with the start-up on 2 cores.
    cmd = [sys.executable, "-m", "dt_drake.cli", "soak", "--duration", "12", "--realtime-rate",
           "0.4", "--out", str(out), *[a for s in CI for a in ("--set", s)]]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    report = json.loads((out / "report.json").read_text())
    print(done.stdout)
    assert done.returncode == 0 and report["passed"], (done.stdout, done.stderr[-3000:])
    assert set(report["faults"]) == set(FAULTS)  # every class, one cycle
    for fault in RATE_FAULTS:
        injected = report["faults"][fault]["injected"]
        assert injected["state"][fault] > 0, fault
        assert fault == "bad_field" or injected["command"][fault] > 0, fault
    # No command outside the A1's limits, applied or asked, on the robot side, every tick.
    assert report["limit_violations"] == dict.fromkeys(
        ("joint", "velocity", "feed_forward", "applied_torque"), 0)
    assert report["commands_checked"] > 3500  # 500 Hz for about 10 s
    # Damping after the frozen and the stopped state stream: the robot applies it within the
    # watchdog's 20 ms of its last state that reached the bridge (which trips at 14 ms of state
    # age, leaving the rest to the loop); the robot's own 20 ms timeout after the stopped
    # command stream.
    lat = report["damping_latency_s"]
    assert report["damping_latency_bound_s"] == 0.020
    # (latencies are differences of float times: exactly 20 plant steps reads 0.02 + 1e-15, so
    # the bound takes the report's own 1e-9 of rounding)
    assert lat["watchdog"]["n"] == 2 and 0.014 <= lat["watchdog"]["min"] and \
        lat["watchdog"]["max"] <= 0.020 + 1e-9
    assert lat["robot_timeout"]["n"] == 2 and 0.018 <= lat["robot_timeout"]["min"]
    # After every damping of the bridge, a soft start from where the legs are.
    rec = report["recoveries"]
    assert rec["after_bridge_damping"] >= 2 and rec["soft_start"] == rec["after_bridge_damping"]
    # Every bad payload that reached a receiver was refused.
    for r in report["rejections"].values():
        assert r["bad_delivered"] > 0 and r["ok"]
    assert report["exit_codes"] == {"bridge": 0, "robot": 0}
    assert all(r["growth"] < 0.05 for r in report["rss"].values())
    # The mild link (5 % drops, 2 ms jitter each way): trotting on, no damping, no fall, and
    # jitter kept every datagram in order there.
    m = report["mild"][0]
    assert m["damping_ticks"] == 0 and m["speed_mps"] > 0.2 and m["min_base_height_m"] > 0.25
    assert all("mild" not in by_fault for by_fault in report["link"]["out_of_order"].values())
    assert (out / "torque.png").read_bytes()[:4] == b"\x89PNG"


def test_every_corruption_is_refused_by_the_receivers_checks():
    rng = np.random.default_rng(0)
    state = checks.SealedLowState.from_joints(np.tile([0.0, 0.8, -1.6], 4), tick=5).encode()
    cmd = checks.SealedLowCmd.from_joints(np.tile([0.0, 0.8, -1.6], 4), 0.0, 0.0, 20.0,
                                          0.5).encode()
    received = checks.checked_low_state(seal=True)
    assert received.decode(state).tick == 5 and checks.SealedLowCmd.decode(cmd).kp[0] == 20.0
    reasons = set()
    for _ in range(300):
        for payload, kind in ((link_faults.flip_bit(state, rng), received),
                              (link_faults.truncate(state, rng), received),
                              (link_faults.bad_field(state, rng)[0], received),
                              (link_faults.flip_bit(cmd, rng), checks.SealedLowCmd),
                              (link_faults.truncate(cmd, rng), checks.SealedLowCmd)):
            with pytest.raises(PayloadError) as e:
                kind.decode(payload)
            reasons.add(e.value.reason)
    assert reasons == {"crc", "length", "non_finite", "out_of_range"}
    # Unsealed commands (other senders) pass the robot; a real robot's LowState needs no seal.
    assert checks.SealedLowCmd.decode(LowCmd.damping().encode()).valid
    plain = LowState.from_joints(np.tile([0.0, 0.8, -1.6], 4)).encode()
    assert checks.checked_low_state(seal=False).decode(plain).valid
    with pytest.raises(PayloadError, match="not sealed"):
        received.decode(plain)


def test_a_direction_counts_what_it_did_and_what_must_be_refused():
    d = link_faults.Direction(seed=1, stream=1, reorder_lag=0.003, states=True)
    d.rates = FaultRates(drop=0.1, duplicate=0.1, truncate=0.05, bit_flip=0.05, bad_field=0.05,
                         jitter=0.002)
    state = checks.SealedLowState.from_joints(np.tile([0.0, 0.8, -1.6], 4)).encode()
    received = checks.checked_low_state(seal=True)
    out = [x for _ in range(2000) for x in d.decide(state)]
    refused = 0
    for delay, payload in out:
        assert 0 <= delay <= 0.002
        try:
            received.decode(payload)
        except PayloadError:
            refused += 1
    c = d.counts
    assert len(out) == c["delivered"] == 2000 - c["drop"] + c["duplicate"]
    assert refused == c["bad"] and 150 < c["drop"] < 250 and c["bad"] > 200


def test_jitter_keeps_a_direction_in_order_unless_a_datagram_is_reordered():
    state = checks.SealedLowState.from_joints(np.tile([0.0, 0.8, -1.6], 4)).encode()
    for rates, in_order in ((FaultRates(jitter=0.002), True),
                            (FaultRates(jitter=0.002, reorder=0.1), False)):
        d = link_faults.Direction(seed=3, stream=1, reorder_lag=0.003, states=True)
        d.rates = rates
        # A sender catching up real time: datagrams 0.1 ms apart, much closer than the jitter.
        dues = [k * 1e-4 + delay for k in range(2000)
                for delay, _ in d.decide(state, now=k * 1e-4)]
        assert bool((np.diff(dues) > 0).all()) == in_order, rates
        assert all(0 <= due - k * 1e-4 for k, due in enumerate(dues))
    # Drawn alone (no link time), the same jitter reorders such a burst.
    d = link_faults.Direction(seed=3, stream=1, reorder_lag=0.003, states=True)
    d.rates = FaultRates(jitter=0.002)
    dues = [k * 1e-4 + delay for k in range(2000) for delay, _ in d.decide(state)]
    assert (np.diff(dues) < 0).mean() > 0.3


def test_soak_config_errors_name_the_key():
    from dt_drake.core.config import ConfigError

    with pytest.raises(ConfigError, match="mild.drop"):
        load_soak_config(None, ["mild.drop=1.5"])
    with pytest.raises(ConfigError, match="realtime_rate"):
        load_soak_config(None, ["realtime_rate=2"])
    assert load_soak_config(None, ["duration=600"]).duration == 600
    with pytest.raises(ConfigError, match="program"):
        load_soak_config(None, ["program=[mild, wobble]"])
    assert load_soak_config(None, ["program=[mild]"]).program == ["mild"]
