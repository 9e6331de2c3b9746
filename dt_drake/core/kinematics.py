"""A1 leg kinematics in pure numpy (no pydrake): FK, IK with workspace projection, Jacobian.

Leg frame: origin at the leg's hip (abduction) joint, axes parallel to the trunk (x forward, y left,
z up).  Legs FR, FL, RR, RL; joints per leg (hip, thigh, calf); every constant comes from
`dt_drake.core.a1`.  All functions take leg-stacked arrays of shape (..., 4, 3) (a flat (12,) joint
vector is accepted too and treated as (4, 3)).

Forward kinematics (s1 = sin q1, c23 = cos(q2 + q3), side = a1.LEG_SIDE):
    x = -l3 s23 - l2 s2
    y =  l1 side c1 + l3 s1 c23 + l2 c2 s1
    z =  l1 side s1 - l3 c1 c23 - l2 c1 c2
i.e. the sagittal (thigh-plane) foot point (x, side l1, zs), zs = -l3 c23 - l2 c2, rotated about x
by the abduction angle q1.

Inverse kinematics branch choice.  The knee is the negative branch (the only one inside the calf
limits) and the thigh angle is wrapped into its 300-degree limit range, so both are unique.  The
abduction is not: |zs| is fixed by the target, but its sign is not, giving two hip candidates.
`leg_ik` prefers the "foot below the hip" candidate (zs <= 0) whenever it is inside the hip limits
and only otherwise uses the zs > 0 one.  Hence IK(FK(q)) == q for every in-limit q with zs(q) <= 0
(all locomotion poses) and for those with zs(q) > 0 whose mirror candidate is out of limits.  The
remaining in-limit q (foot swung above hip height in the thigh plane, 0 < zs < l1 tan(hip range / 2)
~ 0.087 m; about 7 % of uniformly drawn in-limit q) share their foot point with a second in-limit q,
and IK returns that zs < 0 one: the same foot position, different joints.
"""

from __future__ import annotations

from math import acos as _acos
from math import atan2 as _atan2
from math import cos as _cos
from math import isfinite as _isfinite
from math import sin as _sin
from math import sqrt as _sqrt

import numpy as np

from dt_drake.core import a1
from dt_drake.core.robot_state import as_floats, rotation_rows

_L1, _L2, _L3 = a1.L_HIP, a1.L_THIGH, a1.L_CALF
_SIDE = np.asarray(a1.LEG_SIDE, dtype=float)  # (4,)
_Y0 = _SIDE * _L1  # sagittal-plane lateral offset of each leg, (4,)
_HIP_MIN, _THIGH_MIN, _CALF_MIN = (float(v) for v in a1.Q_MIN[:3])
_HIP_MAX, _THIGH_MAX, _CALF_MAX = (float(v) for v in a1.Q_MAX[:3])
_TWO_PI = 2.0 * np.pi

# Knee: cos(q3) range reachable inside the calf limits (q3 < 0 throughout, so q3 = -arccos(c3)).
# q3 in [min, max] (both negative, |min| < pi) <=> arccos(c3) = -q3 in [-max, -min].
assert -np.pi < _CALF_MIN < _CALF_MAX < 0.0
_C3_LO = float(np.cos(_CALF_MIN))
_C3_HI = float(np.cos(_CALF_MAX))
_K_NUM = _L2 * _L2 + _L3 * _L3
_K_DEN = 2.0 * _L2 * _L3

#: A target counts as reachable when the returned joints put the foot within this distance (m).
REACH_TOL = 1e-6
_LIMIT_EPS = 1e-12  # slack on the hip-limit test so q exactly at a limit round-trips


def _as_legs(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape == (a1.NUM_JOINTS,):
        q = q.reshape(a1.NUM_LEGS, 3)
    if q.shape[-2:] != (a1.NUM_LEGS, 3):
        raise ValueError(f"expected shape (12,) or (..., 4, 3), got {q.shape}")
    return q


def leg_fk(q: np.ndarray) -> np.ndarray:
    """Foot-centre positions (..., 4, 3) in each leg frame for joints q of shape (..., 4, 3)
    or (12,)."""
    q = _as_legs(q)
    q1, q2 = q[..., 0], q[..., 1]
    q23 = q2 + q[..., 2]
    s1, c1 = np.sin(q1), np.cos(q1)
    xs = -_L3 * np.sin(q23) - _L2 * np.sin(q2)
    zs = -_L3 * np.cos(q23) - _L2 * np.cos(q2)
    return np.stack([xs, c1 * _Y0 - s1 * zs, s1 * _Y0 + c1 * zs], axis=-1)


def leg_ik(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles (..., 4, 3) for foot targets p (..., 4, 3) in the leg frames, and reachability.

    Returns (q, reachable): q always finite and inside the joint limits; reachable (..., 4) is True
    where FK(q) is within `REACH_TOL` of the target.  Unreachable targets are projected: the hip
    candidate nearer to its limits is clamped, the thigh-plane distance is clamped to the knee's
    range and the thigh angle to its limits, so the leg points at the target as far as it can.
    Non-finite targets are treated as the origin (and reported unreachable).
    See the module docstring for the branch choice.

    A single (4, 3) target (the per-physics-step case) goes through a scalar `math` path, several
    times faster than numpy on arrays this small; batches use the vectorised path.  Both compute
    the same thing (tests compare them).
    """
    p = np.asarray(p, dtype=float)
    if p.shape == (a1.NUM_LEGS, 3):
        return _leg_ik_single(p)
    with np.errstate(over="ignore"):  # |p| ~ 1e300 squares to inf; the clamps handle it
        return _leg_ik_batch(_as_legs(p))


def _leg_ik_batch(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    finite = np.isfinite(p).all(axis=-1)
    all_finite = bool(finite.all())
    if not all_finite:
        p = np.where(finite[..., None], p, 0.0)
    px, py, pz = p[..., 0], p[..., 1], p[..., 2]

    # Abduction: the target's yz projection is the sagittal point (y0, zs) rotated by q1, with
    # |zs| = h.  q1 = atan2(pz, py) - atan2(zs, y0); candidates zs = -h (preferred), zs = +h.
    h = np.sqrt(np.maximum(py * py + pz * pz - _L1 * _L1, 0.0))
    ang = np.arctan2(pz, py)
    t = np.arctan2(h, _Y0)
    qa = (ang + t + np.pi) % _TWO_PI - np.pi
    qb = (ang - t + np.pi) % _TWO_PI - np.pi
    # Distance outside the hip range (0 inside) of each candidate.
    oa = np.maximum(qa - _HIP_MAX, 0.0) + np.maximum(_HIP_MIN - qa, 0.0)
    ob = np.maximum(qb - _HIP_MAX, 0.0) + np.maximum(_HIP_MIN - qb, 0.0)
    q1 = np.clip(np.where((oa > _LIMIT_EPS) & (ob < oa), qb, qa), _HIP_MIN, _HIP_MAX)

    # Thigh plane: rotate the target by -q1 about x; its z is the sagittal zs.
    s1, c1 = np.sin(q1), np.cos(q1)
    zs = c1 * pz - s1 * py
    c3 = np.clip((px * px + zs * zs - _K_NUM) / _K_DEN, _C3_LO, _C3_HI)
    q3 = np.clip(-np.arccos(c3), _CALF_MIN, _CALF_MAX)
    # (-xs, -zs) = l2 (s2, c2) + l3 (s23, c23)  =>  atan2(-xs, -zs) = q2 + atan2(l3 s3, l2 + l3 c3)
    q2 = np.arctan2(-px, -zs) - np.arctan2(_L3 * np.sin(q3), _L2 + _L3 * c3)
    q2 = _THIGH_MIN + (q2 - _THIGH_MIN) % _TWO_PI  # wrap into [min, min + 2 pi)
    # In the gap above the max: go to the nearer limit (the min lies 2 pi below its wrapped image).
    gap_to_max = q2 - _THIGH_MAX
    q2 = np.where(gap_to_max > 0.0,
                  np.where(gap_to_max < _THIGH_MIN + _TWO_PI - q2, _THIGH_MAX, _THIGH_MIN), q2)

    q = np.stack([q1, q2, q3], axis=-1)
    err = leg_fk(q) - p
    reachable = np.einsum("...i,...i->...", err, err) <= REACH_TOL * REACH_TOL
    if not all_finite:
        reachable &= finite
    return q, reachable


def _leg_ik_single(
    p: np.ndarray,
    # Constants bound as locals: this loop runs every physics step, global lookups add up.
    _legs=tuple(enumerate(_Y0.tolist())),
    _l1sq=_L1 * _L1,
    _l2=_L2,
    _l3=_L3,
    _k_num=_K_NUM,
    _k_den=_K_DEN,
    _c3_lo=_C3_LO,
    _c3_hi=_C3_HI,
    _hmin=_HIP_MIN,
    _hmax=_HIP_MAX,
    _tmin=_THIGH_MIN,
    _tmax=_THIGH_MAX,
    _tmin_wrapped=_THIGH_MIN + 2.0 * np.pi,
    _cmin=_CALF_MIN,
    _cmax=_CALF_MAX,
    _pi=float(np.pi),
    _two_pi=2.0 * float(np.pi),
    _eps=_LIMIT_EPS,
    _tol2=REACH_TOL * REACH_TOL,
    _isfinite=_isfinite,
    _sqrt=_sqrt,
    _atan2=_atan2,
    _sin=_sin,
    _cos=_cos,
    _acos=_acos,
) -> tuple[np.ndarray, np.ndarray]:
    """`_leg_ik_batch` for one (4, 3) target, the same steps with `math` on Python floats."""
    out = []
    reach = []
    rows = p.tolist()
    for leg, y0 in _legs:
        px, py, pz = rows[leg]
        finite = _isfinite(px) and _isfinite(py) and _isfinite(pz)
        if not finite:
            px = py = pz = 0.0
        h = _sqrt(max(py * py + pz * pz - _l1sq, 0.0))
        ang = _atan2(pz, py)
        t = _atan2(h, y0)
        q1 = (ang + t + _pi) % _two_pi - _pi
        oa = q1 - _hmax if q1 > _hmax else (_hmin - q1 if q1 < _hmin else 0.0)
        if oa > _eps:
            qb = (ang - t + _pi) % _two_pi - _pi
            ob = qb - _hmax if qb > _hmax else (_hmin - qb if qb < _hmin else 0.0)
            if ob < oa:
                q1 = qb
        q1 = _hmin if q1 < _hmin else (_hmax if q1 > _hmax else q1)

        s1 = _sin(q1)
        c1 = _cos(q1)
        zs = c1 * pz - s1 * py
        c3 = (px * px + zs * zs - _k_num) / _k_den
        c3 = _c3_lo if c3 < _c3_lo else (_c3_hi if c3 > _c3_hi else c3)
        q3 = -_acos(c3)
        q3 = _cmin if q3 < _cmin else (_cmax if q3 > _cmax else q3)
        q2 = _atan2(-px, -zs) - _atan2(_l3 * _sin(q3), _l2 + _l3 * c3)
        q2 = _tmin + (q2 - _tmin) % _two_pi
        if q2 > _tmax:
            q2 = _tmax if q2 - _tmax < _tmin_wrapped - q2 else _tmin

        q23 = q2 + q3
        zf = -_l3 * _cos(q23) - _l2 * _cos(q2)
        ex = -_l3 * _sin(q23) - _l2 * _sin(q2) - px
        ey = c1 * y0 - s1 * zf - py
        ez = s1 * y0 + c1 * zf - pz
        reach.append(finite and ex * ex + ey * ey + ez * ez <= _tol2)
        out.append((q1, q2, q3))
    return np.array(out), np.array(reach)


def leg_jacobian(q: np.ndarray) -> np.ndarray:
    """d(foot position in leg frame)/d(leg joints), shape (..., 4, 3, 3); J[..., i, j] = dp_i/dq_j.
    """
    q = _as_legs(q)
    q1, q2 = q[..., 0], q[..., 1]
    q23 = q2 + q[..., 2]
    s1, c1 = np.sin(q1), np.cos(q1)
    s23, c23 = np.sin(q23), np.cos(q23)
    xs = -_L3 * s23 - _L2 * np.sin(q2)
    zs = -_L3 * c23 - _L2 * np.cos(q2)
    y = c1 * _Y0 - s1 * zs
    z = s1 * _Y0 + c1 * zs
    zero = np.zeros_like(q1)
    return np.stack(
        [
            np.stack([zero, zs, -_L3 * c23], axis=-1),
            np.stack([-z, s1 * xs, -_L3 * s1 * s23], axis=-1),
            np.stack([y, -c1 * xs, _L3 * c1 * s23], axis=-1),
        ],
        axis=-2,
    )


def foot_positions_in_base(q12: np.ndarray) -> np.ndarray:
    """Foot-sphere centres (4, 3) in the trunk frame for joints (12,) or (4, 3)
    (batched (..., 4, 3) ok).

    A single pose (the sensors' case, every policy step) runs the FK formulas on floats."""
    q12 = np.asarray(q12, dtype=float)
    if q12.size != a1.NUM_JOINTS:
        return a1.HIP_ORIGINS + leg_fk(q12)
    return np.array(_feet_in_base_rows(q12.ravel().tolist()))


def _feet_in_base_rows(q: list) -> list:
    """The four foot-sphere centres in the trunk frame, as (x, y, z) float tuples."""
    rows = []
    for leg, (hx, hy, hz), y0 in zip(range(4), _HIP_ORIGINS, _Y0_LIST):
        q1, q2, q3 = q[3 * leg:3 * leg + 3]
        s1, c1 = _sin(q1), _cos(q1)
        xs = -_L3 * _sin(q2 + q3) - _L2 * _sin(q2)
        zs = -_L3 * _cos(q2 + q3) - _L2 * _cos(q2)
        rows.append((hx + xs, hy + c1 * y0 - s1 * zs, hz + s1 * y0 + c1 * zs))
    return rows


_HIP_ORIGINS = a1.HIP_ORIGINS.tolist()
_Y0_LIST = _Y0.tolist()


def foot_motion_in_base(q: list, dq: list) -> list:
    """Per leg ((x, y, z), (vx, vy, vz)): the foot-sphere centre in the trunk frame and its velocity
    relative to the trunk, J(q) dq (`leg_jacobian`), for joint angles q and rates dq (12 Python
    floats each, A1 order).  The FK and Jacobian rows written out on floats: the state estimator
    calls it every command tick."""
    out = []
    for leg, (hx, hy, hz), y0 in zip(range(4), _HIP_ORIGINS, _Y0_LIST):
        q1, q2, q3 = q[3 * leg:3 * leg + 3]
        d1, d2, d3 = dq[3 * leg:3 * leg + 3]
        s1, c1 = _sin(q1), _cos(q1)
        s2, c2 = _sin(q2), _cos(q2)
        s23, c23 = _sin(q2 + q3), _cos(q2 + q3)
        xs = -_L3 * s23 - _L2 * s2
        zs = -_L3 * c23 - _L2 * c2
        y = c1 * y0 - s1 * zs
        z = s1 * y0 + c1 * zs
        out.append(((hx + xs, hy + y, hz + z),
                    (zs * d2 - _L3 * c23 * d3,
                     -z * d1 + s1 * xs * d2 - _L3 * s1 * s23 * d3,
                     y * d1 - c1 * xs * d2 + _L3 * c1 * s23 * d3)))
    return out


def feet_in_world(base_pos: np.ndarray, base_quat_wxyz: np.ndarray, q12: np.ndarray) -> np.ndarray:
    """Foot-sphere centres (4, 3) in world for a base pose (position, unit quaternion w, x, y, z).
    """
    return np.array(feet_in_world_rows(base_pos, base_quat_wxyz, q12))


def feet_in_world_rows(base_pos, base_quat_wxyz, q12) -> list:
    """`feet_in_world` as four (x, y, z) float tuples: one pose, on Python floats (the gap sensor
    calls it every policy step).  Accepts arrays or sequences."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation_rows(base_quat_wxyz)
    px, py, pz = as_floats(base_pos)
    return [(px + r00 * x + r01 * y + r02 * z, py + r10 * x + r11 * y + r12 * z,
             pz + r20 * x + r21 * y + r22 * z)
            for x, y, z in _feet_in_base_rows(as_floats(q12))]
