"""PatternFormation: eqs. 3-4 in hip frames, then IK to joint targets for the plant's PD."""

import numpy as np
from dt_drake.core import cpg, kinematics
from dt_drake.core.config import PatternConfig
from dt_drake.systems.pattern_formation import PatternFormation


def evaluate(system, cpg_state, x_offset):
    context = system.CreateDefaultContext()
    system.GetInputPort("cpg_state").FixValue(context, cpg_state)
    system.GetInputPort("x_offset").FixValue(context, x_offset)
    return {name: system.GetOutputPort(name).Eval(context)
            for name in ("foot_positions", "joint_targets", "ik_reachable")}


def test_foot_positions_and_joint_targets():
    config = PatternConfig(step_length=0.06, height=0.28, ground_clearance=0.08,
                           ground_penetration=0.02)
    system = PatternFormation(config)
    state = np.zeros(16)
    state[cpg.R] = [1.0, 1.0, 2.0, 0.5]
    state[cpg.THETA] = [0.0, np.pi / 2, np.pi, 3 * np.pi / 2]
    x_off = np.array([0.0, 0.02, -0.01, 0.03])
    out = evaluate(system, state, x_off)
    feet = out["foot_positions"].reshape(4, 3)
    side = np.array([-1, 1, -1, 1]) * 0.0838
    expected = np.array([[-0.06, side[0], -0.28],            # theta 0: back, on the ground
                         [0.02, side[1], -0.28 + 0.08],     # pi/2: top of the swing
                         [-0.01 + 0.12, side[2], -0.28],    # pi: front
                         [0.03, side[3], -0.28 - 0.02]])    # 3pi/2: deepest stance
    np.testing.assert_allclose(feet, expected, atol=1e-12)
    q = out["joint_targets"][:12].reshape(4, 3)
    np.testing.assert_allclose(kinematics.leg_fk(q), expected, atol=1e-9)
    np.testing.assert_array_equal(out["joint_targets"][12:], np.zeros(12))
    np.testing.assert_array_equal(out["ik_reachable"], np.ones(4))


def test_unreachable_target_is_flagged_not_nan():
    system = PatternFormation(PatternConfig(step_length=0.5))
    state = np.zeros(16)
    state[cpg.R] = 1.0  # 0.5 m behind the hip: out of reach
    out = evaluate(system, state, np.zeros(4))
    assert np.all(np.isfinite(out["joint_targets"]))
    np.testing.assert_array_equal(out["ik_reachable"], np.zeros(4))


def test_joint_targets_recompute_on_input_change_only(monkeypatch):
    calls = []
    real_ik = kinematics.leg_ik
    monkeypatch.setattr(kinematics, "leg_ik", lambda p: calls.append(1) or real_ik(p))
    system = PatternFormation()
    context = system.CreateDefaultContext()
    system.GetInputPort("cpg_state").FixValue(context, np.zeros(16))
    system.GetInputPort("x_offset").FixValue(context, np.zeros(4))
    port = system.GetOutputPort("joint_targets")
    port.Eval(context)
    context.SetTime(1.0)  # time is not a prerequisite: the cached value stays valid
    port.Eval(context)
    assert len(calls) == 1
    system.GetInputPort("x_offset").FixValue(context, np.full(4, 0.01))
    port.Eval(context)
    assert len(calls) == 2


def test_held_drive_pattern_reads_as_the_per_tick_one_at_any_time():
    """Built on a held-drive OscillatorNetwork, every output at every 0.5 ms instant of a
    changing drive (cached physics-step rows, drive ticks, off-grid times) is what the per-tick
    pattern formation gives on the per-tick oscillators' state (to 1e-12)."""
    import pytest
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from dt_drake.core.config import CpgConfig
    from dt_drake.systems.oscillator_network import OscillatorNetwork

    builder = DiagramBuilder()
    config = PatternConfig(step_length=0.025)
    tick_osc = builder.AddSystem(OscillatorNetwork(CpgConfig(gait="none")))
    held_osc = builder.AddSystem(OscillatorNetwork(CpgConfig(gait="none"), drive_period=0.01))
    tick_pf = builder.AddSystem(PatternFormation(config))
    held_pf = builder.AddSystem(PatternFormation(config, held_osc, time_step=0.0025))
    builder.Connect(tick_osc.get_output_port(), tick_pf.GetInputPort("cpg_state"))
    builder.Connect(held_osc.GetOutputPort("cpg_trajectory"),
                    held_pf.GetInputPort("cpg_trajectory"))
    for name, systems in (("mu", (tick_osc, held_osc)), ("omega", (tick_osc, held_osc)),
                          ("x_offset", (tick_pf, held_pf))):
        port = builder.ExportInput(systems[0].GetInputPort(name), name)
        builder.ConnectInput(port, systems[1].GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    rng = np.random.default_rng(2)
    worst = 0.0
    for period in range(30):
        for name, lo, hi in (("mu", 0.5, 4.0), ("omega", 0.0, 70.0), ("x_offset", -0.07, 0.07)):
            diagram.GetInputPort(name).FixValue(context, rng.uniform(lo, hi, 4))
        for k in range(1, 21):
            simulator.AdvanceTo((20 * period + k) * 5e-4)
            for name in ("foot_positions", "joint_targets", "ik_reachable"):
                a = tick_pf.GetOutputPort(name).Eval(tick_pf.GetMyContextFromRoot(context))
                b = held_pf.GetOutputPort(name).Eval(held_pf.GetMyContextFromRoot(context))
                worst = max(worst, np.abs(a - b).max())
    assert worst < 1e-12
    with pytest.raises(ValueError, match="time_step: must divide the 0.01 s drive period"):
        PatternFormation(config, held_osc, time_step=0.003)
