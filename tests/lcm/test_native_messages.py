"""The project's own lcm-gen message types (dt_drake/lcm/*.lcm -> dt_drake.lcm.dt_lcm)."""

from importlib import resources

import pytest

from dt_drake.lcm import regen
from dt_drake.lcm.dt_lcm import bridge_status_t, policy_action_t, safety_cmd_t


def test_package_import_paths():
    import dt_drake.lcm.dt_lcm as pkg

    assert pkg.safety_cmd_t is safety_cmd_t
    assert {"safety_cmd_t.lcm", "bridge_status_t.lcm", "policy_action_t.lcm"} <= {
        p.name for p in resources.files("dt_drake.lcm").iterdir()}


def test_safety_cmd_round_trip():
    m = safety_cmd_t()
    m.utime, m.estop, m.reset, m.reason = 123456789, True, False, "operator: e-stop ÄÖ"
    back = safety_cmd_t.decode(m.encode())
    assert (back.utime, back.estop, back.reset, back.reason) == (
        123456789, True, False, "operator: e-stop ÄÖ")
    assert safety_cmd_t.decode(safety_cmd_t().encode()).reason == ""


def test_bridge_status_round_trip_and_modes():
    assert (bridge_status_t.MODE_SOFT_START, bridge_status_t.MODE_RUNNING,
            bridge_status_t.MODE_DAMPING) == (0, 1, 2)
    m = bridge_status_t()
    m.utime, m.mode, m.reason = 42, bridge_status_t.MODE_DAMPING, "state stale for 25 ms"
    m.state_age_us, m.rejected_payloads, m.sent, m.last_tick = 25000, 3, 10**9, 2**32 - 1
    back = bridge_status_t.decode(m.encode())
    assert (back.utime, back.mode, back.reason, back.state_age_us, back.rejected_payloads,
            back.sent, back.last_tick) == (42, 2, "state stale for 25 ms", 25000, 3, 10**9,
                                           2**32 - 1)


def test_policy_action_round_trip():
    m = policy_action_t()
    m.utime = 7
    m.mu, m.omega, m.x_offset = [1.0, 1.5, 2.0, 2.5], [6.0, 6.1, 6.2, 6.3], [0.0, -0.01, 0.02, 0.0]
    back = policy_action_t.decode(m.encode())
    assert list(back.mu) == m.mu and list(back.omega) == m.omega
    assert list(back.x_offset) == m.x_offset and back.utime == 7


def test_fingerprints_reject_other_types():
    data = safety_cmd_t().encode()
    with pytest.raises(ValueError):
        bridge_status_t.decode(data)
    with pytest.raises(ValueError):
        policy_action_t.decode(data)


def test_native_types_through_drake_lcm_systems():
    pytest.importorskip("pydrake")
    from pydrake.common.value import AbstractValue
    from pydrake.lcm import DrakeLcm
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem

    lcm = DrakeLcm("memq://")
    pub = LcmPublisherSystem.Make("DT_POLICY_ACTION", policy_action_t, lcm)
    sub = LcmSubscriberSystem.Make("DT_POLICY_ACTION", policy_action_t, lcm)
    pctx = pub.CreateDefaultContext()
    m = policy_action_t()
    m.utime, m.mu = 99, [1.0, 2.0, 3.0, 4.0]
    pub.get_input_port().FixValue(pctx, AbstractValue.Make(m))
    pub.ForcedPublish(pctx)
    assert lcm.HandleSubscriptions(0) == 1
    sim = Simulator(sub)
    sim.AdvanceTo(0.001)
    out = sub.get_output_port(0).Eval(sim.get_context())
    assert out.utime == 99 and list(out.mu) == [1.0, 2.0, 3.0, 4.0]


def _have_lcm_gen():
    try:
        regen.find_lcm_gen()
        return True
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not _have_lcm_gen(), reason="lcm-gen not installed")
def test_committed_bindings_are_up_to_date():
    assert regen.stale(regen.generate()) == []
