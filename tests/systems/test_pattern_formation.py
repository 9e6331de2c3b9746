"""PatternFormation: eqs. 3-4 in hip frames, then IK to joint targets for the plant's PD."""

import numpy as np
from dt_drake import cpg, kinematics
from dt_drake.config import PatternConfig
from dt_drake.systems.pattern_formation import PatternFormation


def evaluate(system, cpg_state, x_offset):
    context = system.CreateDefaultContext()
    system.GetInputPort("cpg_state").FixValue(context, cpg_state)
    system.GetInputPort("x_offset").FixValue(context, x_offset)
    return {name: system.GetOutputPort(name).Eval(context)
            for name in ("foot_positions", "joint_targets", "ik_reachable")}


def test_foot_positions_and_joint_targets():
    config = PatternConfig(step_length=0.06, height=0.28, ground_clearance=0.08, ground_penetration=0.02)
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
