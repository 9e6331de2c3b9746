"""Leg kinematics: FK against the fact-sheet formula, IK round trip and projection, Jacobian."""

from __future__ import annotations

import numpy as np
import pytest

from dt_drake.core import a1
from dt_drake.core.kinematics import feet_in_world, foot_positions_in_base, leg_fk, leg_ik, leg_jacobian

Q_MIN = a1.Q_MIN.reshape(4, 3)
Q_MAX = a1.Q_MAX.reshape(4, 3)


def random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(a1.Q_MIN, a1.Q_MAX, size=(n, 12)).reshape(n, 4, 3)


def sagittal_z(q: np.ndarray) -> np.ndarray:
    """Foot z in the thigh plane (before abduction): zs = -l3 cos(q2 + q3) - l2 cos(q2)."""
    return -a1.L_CALF * np.cos(q[..., 1] + q[..., 2]) - a1.L_THIGH * np.cos(q[..., 1])


def assert_in_limits(q: np.ndarray) -> None:
    assert np.all(np.isfinite(q))
    assert np.all(q >= Q_MIN - 1e-12) and np.all(q <= Q_MAX + 1e-12)


def test_fk_known_poses():
    # All joints zero: foot straight below the thigh joint, offset sideways by l1.
    p0 = leg_fk(np.zeros(12))
    expected = np.stack([np.zeros(4), a1.LEG_SIDE * a1.L_HIP,
                         np.full(4, -(a1.L_THIGH + a1.L_CALF))], axis=1)
    np.testing.assert_allclose(p0, expected, atol=1e-15)
    # Standing pose (0, 0.785, -1.57): thigh and calf form an isosceles triangle, foot almost under
    # the hip at height 2 l cos(0.785).
    p = leg_fk(a1.STANDING_Q)
    c = np.cos(0.785)
    np.testing.assert_allclose(p[:, 2], -a1.L_THIGH * c - a1.L_CALF * np.cos(0.785 - 1.57),
                               atol=1e-15)
    np.testing.assert_allclose(p[:, 0],
                               -a1.L_THIGH * np.sin(0.785) - a1.L_CALF * np.sin(0.785 - 1.57),
                               atol=1e-15)
    assert abs(p[0, 0]) < 1e-3 and p[0, 2] == pytest.approx(-0.2828, abs=1e-3)
    # Positive thigh swings the foot backward; positive hip abduction moves the foot to +y.
    q = np.zeros(12)
    q[1::3] = 0.3
    assert np.all(leg_fk(q)[:, 0] < -0.1)
    q = np.zeros(12)
    q[0::3] = 0.3
    assert np.all(leg_fk(q)[:, 1] - p0[:, 1] > 0.1)


def test_fk_matches_fact_sheet_formula():
    rng = np.random.default_rng(1)
    q = random_q(rng, 200)
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    l1, l2, l3, side = a1.L_HIP, a1.L_THIGH, a1.L_CALF, a1.LEG_SIDE
    s1, c1, s2, c2 = np.sin(q1), np.cos(q1), np.sin(q2), np.cos(q2)
    s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
    x = -l3 * s23 - l2 * s2
    y = l1 * side * c1 + l3 * s1 * c23 + l2 * c2 * s1
    z = l1 * side * s1 - l3 * c1 * c23 - l2 * c1 * c2
    np.testing.assert_allclose(leg_fk(q), np.stack([x, y, z], axis=-1), atol=1e-15)


def test_ik_fk_round_trip_1000_random():
    rng = np.random.default_rng(12345)
    q = random_q(rng, 1000)
    p = leg_fk(q)
    q_ik, reachable = leg_ik(p)
    assert q_ik.shape == (1000, 4, 3) and reachable.shape == (1000, 4)
    assert reachable.all()
    assert_in_limits(q_ik)
    # Every target is reached exactly.
    np.testing.assert_allclose(leg_fk(q_ik), p, rtol=0, atol=1e-12)
    err = np.abs(q_ik - q).max(axis=-1)
    zs = sagittal_z(q)
    # Foot below the hip in the thigh plane (every locomotion pose): the joints are reproduced.
    below = zs <= 0.0
    assert below.mean() > 0.5
    assert err[below].max() < 1e-9
    # Otherwise q is reproduced unless it is the mirror of an in-limit foot-below solution: then IK
    # must return that other solution (different hip angle, zs < 0), never anything else.
    other = err > 1e-9
    assert 0 < other.sum() < 0.15 * other.size  # the ambiguous set is real but small
    assert np.all(sagittal_z(q_ik)[other] < 0.0)
    assert np.all(np.abs(q_ik[..., 0] - q[..., 0])[other] > 1e-3)
    assert np.all(zs[other] < a1.L_HIP * np.tan((a1.Q_MAX[0] - a1.Q_MIN[0]) / 2) + 1e-9)


def test_ik_round_trip_at_limits_and_standing():
    # Corners of the joint box restricted to foot-below poses, plus the standing pose.
    corners = []
    for hip in (a1.Q_MIN[0], 0.0, a1.Q_MAX[0]):
        for thigh in (a1.Q_MIN[1], 0.0, 0.785, 1.2):
            for calf in (a1.Q_MIN[2], -1.57, a1.Q_MAX[2]):
                corners.append([hip, thigh, calf])
    corners = np.array(corners)
    q = np.repeat(corners[:, None, :], 4, axis=1)
    q = q[np.all(sagittal_z(q) < 0, axis=1)]
    assert len(q) >= 30
    q_ik, reachable = leg_ik(leg_fk(q))
    assert reachable.all()
    np.testing.assert_allclose(q_ik, q, rtol=0, atol=1e-9)
    qs, rs = leg_ik(leg_fk(a1.STANDING_Q))
    np.testing.assert_allclose(qs.ravel(), a1.STANDING_Q, atol=1e-12)
    assert rs.all()


def test_ik_single_and_batch_paths_agree():
    rng = np.random.default_rng(7)
    targets = np.concatenate(
        [
            rng.uniform(-0.6, 0.6, size=(400, 4, 3)),  # mostly unreachable
            leg_fk(random_q(rng, 400)),  # reachable
            leg_fk(random_q(rng, 200))
            * rng.uniform(0.0, 1.5, size=(200, 4, 1)),  # near the boundary
        ]
    )
    q_b, r_b = leg_ik(targets)
    assert 0.2 < r_b.mean() < 0.9
    for i in range(len(targets)):
        q_s, r_s = leg_ik(targets[i])
        assert q_s.shape == (4, 3) and r_s.shape == (4,) and r_s.dtype == bool
        np.testing.assert_allclose(q_s, q_b[i], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(r_s, r_b[i])


@pytest.mark.parametrize("single", [True, False])
def test_ik_unreachable_targets_are_projected_and_flagged(single):
    side = a1.LEG_SIDE
    nominal = np.stack([np.zeros(4), side * a1.L_HIP, np.full(4, -0.28)], axis=1)
    cases = {
        "too far": nominal * np.array([1, 1, 2.0]),  # 0.56 m below the hip
        "far forward": nominal + np.array([0.5, 0, 0]),
        "at the hip": np.zeros((4, 3)),
        "too close": np.stack([np.zeros(4), side * a1.L_HIP, np.full(4, -0.05)], axis=1),
        "beyond hip limit": np.stack([np.zeros(4), side * 0.3, np.full(4, -0.05)], axis=1),
        "inside the abduction offset": np.stack([np.zeros(4), side * 0.04, np.zeros(4)], axis=1),
        "thigh gap": np.stack([np.full(4, 0.1), side * a1.L_HIP, np.full(4, 0.25)], axis=1),
        "extreme +1e3": np.full((4, 3), 1e3),
        "extreme -1e3": np.full((4, 3), -1e3),
        "extreme 1e300": np.full((4, 3), 1e300) * np.array([1, -1, 1]),
        "inf": np.full((4, 3), np.inf),
        "nan": np.full((4, 3), np.nan),
    }
    for name, p in cases.items():
        if single:
            q, reachable = leg_ik(p)
        else:
            q, reachable = leg_ik(np.stack([p, nominal]))
            assert reachable[1].all(), name  # a reachable neighbour in the batch is unaffected
            q, reachable = q[0], reachable[0]
        assert q.shape == (4, 3), name
        assert_in_limits(q)
        assert not reachable.any(), name
    # The projection points the leg at the target: a too-far target straight below gives the
    # fully stretched (knee at its upper limit) leg under the hip.
    q, _ = leg_ik(cases["too far"])
    np.testing.assert_allclose(q[:, 2], a1.Q_MAX[2], atol=1e-12)
    np.testing.assert_allclose(q[:, 0], 0.0, atol=1e-12)
    foot = leg_fk(q)
    assert np.all(foot[:, 2] < -0.3)
    assert np.all(np.abs(foot[:, 0]) < 1e-9)
    # And the reachable nominal target really is reachable.
    q, reachable = leg_ik(nominal)
    assert reachable.all()
    np.testing.assert_allclose(leg_fk(q), nominal, atol=1e-12)


def test_ik_reachability_boundary():
    # Just inside / just outside the maximum reach, straight below the hip.
    d_max = np.sqrt(a1.L_THIGH**2 + a1.L_CALF**2 + 2 * a1.L_THIGH * a1.L_CALF * np.cos(a1.Q_MAX[2]))
    side = a1.LEG_SIDE
    for depth, expect in ((d_max - 1e-4, True), (d_max + 1e-4, False)):
        p = np.stack([np.zeros(4), side * a1.L_HIP, np.full(4, -depth)], axis=1)
        q, reachable = leg_ik(p)
        assert reachable.tolist() == [expect] * 4
        if expect:
            np.testing.assert_allclose(leg_fk(q), p, atol=1e-12)
        else:
            assert np.linalg.norm(leg_fk(q) - p, axis=1) == pytest.approx(
                np.full(4, 1e-4), rel=1e-3)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(3)
    q = random_q(rng, 50)
    J = leg_jacobian(q)
    assert J.shape == (50, 4, 3, 3)
    eps = 1e-6
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = eps
        fd = (leg_fk(q + dq) - leg_fk(q - dq)) / (2 * eps)
        np.testing.assert_allclose(J[..., :, j], fd, rtol=0, atol=1e-9)
    # Not trivially zero: at the standing pose the thigh column has a large x component.
    Js = leg_jacobian(a1.STANDING_Q)
    assert Js.shape == (4, 3, 3)
    assert np.all(np.abs(Js[:, 0, 1]) > 0.2)


def test_vectorised_shapes():
    rng = np.random.default_rng(4)
    q = random_q(rng, 6).reshape(2, 3, 4, 3)
    p = leg_fk(q)
    assert p.shape == (2, 3, 4, 3)
    q_ik, r = leg_ik(p)
    assert q_ik.shape == (2, 3, 4, 3) and r.shape == (2, 3, 4) and r.dtype == bool
    assert leg_jacobian(q).shape == (2, 3, 4, 3, 3)
    # Batched results equal per-element results.
    np.testing.assert_allclose(p[1, 2], leg_fk(q[1, 2]), atol=0)
    np.testing.assert_allclose(leg_jacobian(q)[0, 1], leg_jacobian(q[0, 1]), atol=0)
    assert leg_fk(q[0, 0].ravel()).shape == (4, 3)
    with pytest.raises(ValueError):
        leg_fk(np.zeros((4, 2)))
    with pytest.raises(ValueError):
        leg_ik(np.zeros(5))


def test_foot_positions_in_base_and_world():
    q = a1.STANDING_Q
    base = foot_positions_in_base(q)
    np.testing.assert_allclose(base, a1.HIP_ORIGINS + leg_fk(q), atol=0)
    # Signs: front feet forward, left feet left, all below the trunk.
    assert np.all(np.sign(base[:, 0]) == a1.LEG_FRONT)
    assert np.all(np.sign(base[:, 1]) == a1.LEG_SIDE)
    assert np.all(base[:, 2] < -0.25)
    # Identity pose: world = base + position.
    pos = np.array([0.5, -0.2, 0.3])
    np.testing.assert_allclose(feet_in_world(pos, [1, 0, 0, 0], q), base + pos, atol=1e-15)
    # Yaw by +90 degrees: base x maps to world y, base y to world -x.  Quaternion need not be unit.
    quat = 2.0 * np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    world = feet_in_world(pos, quat, q)
    expected = np.stack([-base[:, 1], base[:, 0], base[:, 2]], axis=1) + pos
    np.testing.assert_allclose(world, expected, atol=1e-12)


def test_scalar_foot_motion_is_the_fk_and_jacobian():
    # The state estimator's per-tick FK and J dq (kinematics.foot_motion_in_base) are the
    # vectorised FK and Jacobian.
    from dt_drake.core.kinematics import foot_motion_in_base

    rng = np.random.default_rng(4)
    for _ in range(20):
        q = random_q(rng, 1)[0]
        dq = rng.uniform(-10, 10, size=(4, 3))
        rows = foot_motion_in_base(q.ravel().tolist(), dq.ravel().tolist())
        p = np.array([r[0] for r in rows])
        v = np.array([r[1] for r in rows])
        np.testing.assert_allclose(p, a1.HIP_ORIGINS + leg_fk(q), atol=1e-14)
        np.testing.assert_allclose(v, np.einsum("lij,lj->li", leg_jacobian(q), dq), atol=1e-12)


def test_rotation_and_roll_pitch_yaw_are_drakes():
    # robot_state's one rotation and one roll-pitch-yaw (used by the observation, the estimator,
    # the safety layer and the simulated IMU) against Drake's.
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RollPitchYaw, RotationMatrix

    from dt_drake.core import robot_state

    rng = np.random.default_rng(5)
    for _ in range(50):
        rpy = rng.uniform([-1.2, -1.2, -3.1], [1.2, 1.2, 3.1])
        q = RollPitchYaw(rpy).ToQuaternion().wxyz() * rng.uniform(0.5, 2.0)  # not unit
        R = RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()
        np.testing.assert_allclose(robot_state.quat_to_rotation(q), R, atol=1e-14)
        np.testing.assert_allclose(robot_state.roll_pitch_yaw(q), rpy, atol=1e-12)
        np.testing.assert_allclose(robot_state.rpy_from_rotation(R), rpy, atol=1e-12)
        np.testing.assert_allclose(robot_state.roll_pitch(*q), rpy[:2], atol=1e-12)
        assert robot_state.yaw(q) == pytest.approx(rpy[2], abs=1e-12)
    assert robot_state.rotation(0.0, 0.0, 0.0, 0.0) == (1, 0, 0, 0, 1, 0, 0, 0, 1)
