"""The Unitree codecs carried by Drake's LCM systems over an in-process memq:// DrakeLcm."""

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.common.value import AbstractValue  # noqa: E402
from pydrake.lcm import DrakeLcm  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.lcm import (  # noqa: E402
    LcmInterfaceSystem,
    LcmPublisherSystem,
    LcmSubscriberSystem,
)

from dt_drake.lcm.monitor import ChannelMonitor  # noqa: E402
from dt_drake.lcm.unitree import (  # noqa: E402
    CHANNEL_LOW_CMD,
    CHANNEL_LOW_STATE,
    NO_MESSAGE,
    GuardedLowCmd,
    GuardedLowState,
    LowCmd,
    LowState,
    PayloadError,
    rejections,
    reset_rejections,
)


@pytest.fixture(autouse=True)
def _clean_counter():
    reset_rejections()
    yield
    reset_rejections()


def sample_state(tick=1000):
    st = LowState.from_joints(np.linspace(-1.0, 1.0, 12), np.linspace(0.5, -0.5, 12),
                              np.arange(12) - 5.5, quaternion=[0.96, 0.0, 0.28, 0.0],
                              gyroscope=[0.1, -0.2, 0.3], foot_force=[100, 0, 250, 3], tick=tick)
    st.temperature[:12] = 30
    return st


def nan_payload(st):
    b = bytearray(st.encode())
    b[64:68] = np.float32(np.nan).tobytes()  # motor 0 q
    return bytes(b)


def build_loop(lcm, channel=CHANNEL_LOW_STATE, pub_type=LowState, sub_type=GuardedLowState,
               period=0.001, interface=False):
    builder = DiagramBuilder()
    if interface:
        builder.AddSystem(LcmInterfaceSystem(lcm))
    pub = builder.AddSystem(LcmPublisherSystem.Make(channel, pub_type, lcm, publish_period=period))
    sub = builder.AddSystem(LcmSubscriberSystem.Make(channel, sub_type, lcm))
    builder.ExportInput(pub.get_input_port(), "msg")
    diagram = builder.Build()
    sim = Simulator(diagram)
    return diagram, pub, sub, sim


def test_low_state_round_trip_through_publisher_and_subscriber():
    lcm = DrakeLcm("memq://")
    diagram, pub, sub, sim = build_loop(lcm)
    ctx = sim.get_mutable_context()
    st = sample_state()
    diagram.get_input_port(0).FixValue(ctx, AbstractValue.Make(st))
    sctx = sub.GetMyContextFromRoot(ctx)

    before = sub.get_output_port(0).Eval(sctx)
    assert isinstance(before, GuardedLowState) and not before.valid and before.error == NO_MESSAGE

    sim.Initialize()  # publishes at t = 0
    assert lcm.HandleSubscriptions(0) >= 1
    sim.AdvanceTo(0.002)
    out = sub.get_output_port(0).Eval(sctx)
    assert out.valid and out.error is None
    assert out.encode() == st.encode()  # intact, byte for byte
    np.testing.assert_allclose(out.q[:12], np.linspace(-1, 1, 12), atol=1e-6)
    assert out.tick == 1000 and out.foot_force.tolist() == [100, 0, 250, 3]
    assert rejections() == {}


def test_forced_publish_of_low_cmd():
    lcm = DrakeLcm("memq://")
    pub = LcmPublisherSystem.Make(CHANNEL_LOW_CMD, LowCmd, lcm, publish_period=0.0)
    sub = LcmSubscriberSystem.Make(CHANNEL_LOW_CMD, GuardedLowCmd, lcm)
    seen = []
    lcm.Subscribe(CHANNEL_LOW_CMD, seen.append)  # raw bytes as the robot's lcm_server sees them
    pctx = pub.CreateDefaultContext()
    cmd = LowCmd.from_joints(np.full(12, 0.3), 0.0, 0.5, 20.0, 0.5)
    pub.get_input_port().FixValue(pctx, AbstractValue.Make(cmd))
    pub.ForcedPublish(pctx)
    assert lcm.HandleSubscriptions(0) == 1
    assert len(seen) == 1 and seen[0] == cmd.encode() and len(seen[0]) == 730

    # The subscriber decodes in its update event; run one by hand through a Simulator.
    sim = Simulator(sub)
    sim.AdvanceTo(0.001)
    out = sub.get_output_port(0).Eval(sim.get_context())
    assert out.valid and out.encode() == cmd.encode()


def test_bad_raw_payloads_do_not_crash_the_simulator_and_are_counted():
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    sub = builder.AddSystem(LcmSubscriberSystem.Make(CHANNEL_LOW_STATE, GuardedLowState, lcm))
    sim = Simulator(builder.Build())
    sim.Initialize()
    sctx = sub.GetMyContextFromRoot(sim.get_context())
    good = sample_state()

    lcm.Publish(CHANNEL_LOW_STATE, good.encode(), None)
    lcm.HandleSubscriptions(0)
    sim.AdvanceTo(0.001)
    assert sub.get_output_port(0).Eval(sctx).valid

    lcm.Publish(CHANNEL_LOW_STATE, b"\x00" * 10, None)  # wrong length
    lcm.HandleSubscriptions(0)
    sim.AdvanceTo(0.002)  # would raise with a strict type
    out = sub.get_output_port(0).Eval(sctx)
    assert not out.valid and "10 bytes" in out.error
    assert rejections() == {"length": 1}

    lcm.Publish(CHANNEL_LOW_STATE, nan_payload(good), None)
    lcm.HandleSubscriptions(0)
    sim.AdvanceTo(0.003)
    out = sub.get_output_port(0).Eval(sctx)
    assert not out.valid and "non-finite" in out.error and not np.isnan(out.q).any()
    assert rejections() == {"length": 1, "non_finite": 1}

    good2 = sample_state(tick=3000)
    lcm.Publish(CHANNEL_LOW_STATE, good2.encode(), None)
    lcm.HandleSubscriptions(0)
    sim.AdvanceTo(0.004)
    out = sub.get_output_port(0).Eval(sctx)
    assert out.valid and out.tick == 3000


def test_bad_payload_on_the_published_channel_among_good_ones():
    """A publisher and a rogue raw sender share the channel; the sim keeps running."""
    lcm = DrakeLcm("memq://")
    diagram, pub, sub, sim = build_loop(lcm, interface=True)  # LcmInterfaceSystem pumps
    ctx = sim.get_mutable_context()
    diagram.get_input_port(0).FixValue(ctx, AbstractValue.Make(sample_state()))
    sctx = sub.GetMyContextFromRoot(ctx)
    sim.AdvanceTo(0.005)
    assert sub.get_output_port(0).Eval(sctx).valid
    lcm.Publish(CHANNEL_LOW_STATE, b"garbage", None)  # newest payload when the next step pumps
    sim.AdvanceTo(0.0055)
    assert not sub.get_output_port(0).Eval(sctx).valid
    sim.AdvanceTo(0.010)  # the publisher's next messages restore a valid output
    assert sub.get_output_port(0).Eval(sctx).valid
    assert rejections() == {"length": 1}


def test_strict_type_in_a_subscriber_raises_out_of_advance_to():
    """Why the guarded types exist: Drake decodes in the update event and re-raises."""
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmSubscriberSystem.Make(CHANNEL_LOW_STATE, LowState, lcm))
    sim = Simulator(builder.Build())
    sim.Initialize()
    lcm.Publish(CHANNEL_LOW_STATE, b"bad", None)
    lcm.HandleSubscriptions(0)  # only stores the bytes
    with pytest.raises(PayloadError, match="3 bytes"):
        sim.AdvanceTo(0.001)


def test_subscriber_decodes_only_the_newest_payload_monitor_counts_all():
    lcm = DrakeLcm("memq://")
    monitor = ChannelMonitor(lcm, CHANNEL_LOW_STATE)
    builder = DiagramBuilder()
    sub = builder.AddSystem(LcmSubscriberSystem.Make(CHANNEL_LOW_STATE, GuardedLowState, lcm))
    sim = Simulator(builder.Build())
    sim.Initialize()
    sctx = sub.GetMyContextFromRoot(sim.get_context())

    lcm.Publish(CHANNEL_LOW_STATE, sample_state(tick=1000).encode(), None)
    lcm.Publish(CHANNEL_LOW_STATE, b"bad", None)
    lcm.Publish(CHANNEL_LOW_STATE, nan_payload(sample_state()), None)
    lcm.Publish(CHANNEL_LOW_STATE, sample_state(tick=3000).encode(), None)
    lcm.Publish(CHANNEL_LOW_STATE, sample_state(tick=5000).encode(), None)
    assert lcm.HandleSubscriptions(0) == 5
    sim.AdvanceTo(0.001)
    out = sub.get_output_port(0).Eval(sctx)
    assert out.valid and out.tick == 5000
    assert rejections() == {}  # the two bad ones were overwritten before the update
    snap = monitor.snapshot()
    assert snap["received"] == 5 and snap["rejected"] == 2
    assert snap["rejected_by_reason"] == {"length": 1, "non_finite": 1}
    assert snap["last_tick"] == 5000 and snap["max_tick_step"] == 2000
    assert monitor.latest.tick == 5000
