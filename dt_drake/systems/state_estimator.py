"""StateEstimator: the simulation's `robot_state` (37) rebuilt from IMU, encoders and foot forces.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from dt_drake.core import a1, kinematics, robot_state
from dt_drake.core.hardware_config import ESTIMATORS, HardwareConfig
from dt_drake.core.robot_state import rotation, yaw
from dt_drake.systems import low_state_decoder as meas

_DEFAULTS = HardwareConfig()  # the `hardware:` section's defaults are the estimator's

# Estimator state layout (9 values).
EST_SIZE = 9
EST_POS = slice(0, 3)  # base position in the (yaw-zeroed) odometry frame, m
EST_VEL = slice(3, 6)  # base linear velocity in that frame, m/s
EST_YAW0 = 6  # IMU yaw at the first valid measurement (removed when zero_initial_yaw)
EST_INIT = 7  # 1 once initialised from a valid measurement
EST_STANCE = 8  # number of legs in contact at the last update


def leg_motion(R: tuple, gyro, q, dq):
    """Per leg: the base velocity (world) implied by a fixed foot, and the height of the base
    over that foot's sphere centre, from joints q, dq (12 floats each) and the body gyro.

    v = -R (gyro x p + J(q) dq), with p the foot centre in the base frame and J dq its velocity
    (`dt_drake.core.kinematics.foot_motion_in_base`); height = -(R p)_z.
    """
    wx, wy, wz = gyro
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R
    vels, heights = [], []
    for (px, py, pz), (jx, jy, jz) in kinematics.foot_motion_in_base(q, dq):
        bx = -(wy * pz - wz * py + jx)
        by = -(wz * px - wx * pz + jy)
        bz = -(wx * py - wy * px + jz)
        vels.append((r00 * bx + r01 * by + r02 * bz, r10 * bx + r11 * by + r12 * bz,
                     r20 * bx + r21 * by + r22 * bz))
        heights.append(-(r20 * px + r21 * py + r22 * pz))
    return vels, heights


class EstimatorCore:
    """The estimator's math, shared by the LeafSystem and the LCM-log replay.

    * orientation: the IMU quaternion, with the yaw it had at start-up removed when
      `zero_initial_yaw` (the odometry frame's x axis is the robot's initial heading);
    * angular velocity (world) = R gyro;
    * foot forces in newtons: max(footForce - `force_offset`, 0) x `force_scale` (the A1's foot
      sensors read raw counts: calibrate; the simulated robot sends newtons, scale 1, offset 0);
      contact: that force > `contact_threshold` (N);
    * linear velocity: every stance foot is assumed fixed, v = -R (gyro x p_foot + J(q) dq),
      averaged over the stance legs ("kinematic"); "complementary" also integrates the
      accelerometer (a = R f_specific - g) and blends, v = alpha (v + a dt) + (1 - alpha) v_kin
      with alpha = tau / (tau + dt) (pure integration while no foot is loaded);
    * position: x, y integrate v (odometry); z blends the same way towards the stance feet's
      height (feet on a surface at z = `ground_height`).
    Scalar Python math throughout (this runs every command tick).
    """

    def __init__(self, kind: str = _DEFAULTS.estimator,
                 contact_threshold: float = _DEFAULTS.contact_force_threshold,
                 time_constant: float = _DEFAULTS.velocity_time_constant,
                 zero_initial_yaw: bool = _DEFAULTS.zero_initial_yaw,
                 ground_height: float = 0.0, force_scale: float = _DEFAULTS.foot_force_scale,
                 force_offset: float = _DEFAULTS.foot_force_offset):
        if kind not in ESTIMATORS:
            raise ValueError(f"estimator: expected one of {ESTIMATORS}, got {kind!r}")
        self.kind = kind
        self.contact_threshold = float(contact_threshold)
        self.force_scale = float(force_scale)
        self.force_offset = float(force_offset)
        self.time_constant = float(time_constant)
        self.zero_initial_yaw = bool(zero_initial_yaw)
        self.ground_height = float(ground_height)

    def initial(self) -> np.ndarray:
        return np.zeros(EST_SIZE)

    def forces(self, m: np.ndarray) -> np.ndarray:
        """Foot normal forces in newtons: max(footForce - offset, 0) x scale."""
        return np.maximum(m[meas.FOOT_FORCE] - self.force_offset, 0.0) * self.force_scale

    def contact(self, m: np.ndarray) -> np.ndarray:
        return self.forces(m) > self.contact_threshold

    def orientation(self, yaw0: float, m) -> tuple:
        """Unit quaternion (w, x, y, z) in the odometry frame (m: the measurement, any sequence)."""
        w, x, y, z = m[0], m[1], m[2], m[3]
        n = math.sqrt(w * w + x * x + y * y + z * z)
        if not n > 0:
            return 1.0, 0.0, 0.0, 0.0
        w, x, y, z = w / n, x / n, y / n, z / n
        if self.zero_initial_yaw and yaw0 != 0.0:
            c, s = math.cos(-0.5 * yaw0), math.sin(-0.5 * yaw0)  # (c, 0, 0, s) * q
            w, x, y, z = c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w
        return w, x, y, z

    def step(self, xs: np.ndarray, m: np.ndarray, dt: float) -> np.ndarray:
        """The estimator state after one period `dt` with measurement `m` (54)."""
        ml = m.tolist()
        if ml[meas.VALID] <= 0:
            return np.array(xs, dtype=float)
        new = xs.tolist()
        thr, off, scale = self.contact_threshold, self.force_offset, self.force_scale
        stance = [(ml[49 + i] - off) * scale > thr for i in range(4)]
        n_st = sum(stance)
        q, dq, gyro = ml[13:25], ml[25:37], ml[4:7]
        g0 = self.ground_height + a1.FOOT_RADIUS
        if new[EST_INIT] <= 0:
            new[EST_YAW0] = yaw(ml[0:4])
            new[EST_INIT] = 1.0
            R = rotation(*self.orientation(new[EST_YAW0], ml))
            _, hs = leg_motion(R, gyro, q, dq)
            pick = [h for h, s in zip(hs, stance) if s] or hs
            new[0:6] = [0.0, 0.0, g0 + sum(pick) / len(pick), 0.0, 0.0, 0.0]
            new[EST_STANCE] = float(n_st)
            return np.array(new)
        R = rotation(*self.orientation(new[EST_YAW0], ml))
        px, py, pz, vx, vy, vz = new[0:6]
        if self.kind == "complementary":
            fx, fy, fz = ml[7:10]
            ax = R[0] * fx + R[1] * fy + R[2] * fz
            ay = R[3] * fx + R[4] * fy + R[5] * fz
            az = R[6] * fx + R[7] * fy + R[8] * fz - a1.GRAVITY
            ux, uy, uz = vx + ax * dt, vy + ay * dt, vz + az * dt
        else:
            ux, uy, uz = vx, vy, vz
        zp = pz + vz * dt
        if n_st:
            vels, hs = leg_motion(R, gyro, q, dq)
            kx = sum(v[0] for v, s in zip(vels, stance) if s) / n_st
            ky = sum(v[1] for v, s in zip(vels, stance) if s) / n_st
            kz = sum(v[2] for v, s in zip(vels, stance) if s) / n_st
            zk = g0 + sum(h for h, s in zip(hs, stance) if s) / n_st
            if self.kind == "complementary":
                a = self.time_constant / (self.time_constant + dt)
                b = 1.0 - a
                ux, uy, uz, zn = a * ux + b * kx, a * uy + b * ky, a * uz + b * kz, a * zp + b * zk
            else:
                ux, uy, uz, zn = kx, ky, kz, zk
        else:
            zn = zp
        new[0:6] = [px + 0.5 * (vx + ux) * dt, py + 0.5 * (vy + uy) * dt, zn, ux, uy, uz]
        new[EST_STANCE] = float(n_st)
        return np.array(new)

    def robot_state(self, xs: np.ndarray, m: np.ndarray) -> np.ndarray:
        """The 37-vector in `dt_drake.core.robot_state` layout."""
        x = np.empty(robot_state.SIZE)
        quat = self.orientation(float(xs[EST_YAW0]), m[0:4].tolist())
        R = rotation(*quat)
        gx, gy, gz = m[4:7].tolist()
        x[0:4] = quat
        x[4:7] = xs[EST_POS]
        x[7:19] = m[meas.JOINT_Q]
        x[19:22] = (R[0] * gx + R[1] * gy + R[2] * gz, R[3] * gx + R[4] * gy + R[5] * gz,
                    R[6] * gx + R[7] * gy + R[8] * gz)
        x[22:25] = xs[EST_VEL]
        x[25:37] = m[meas.JOINT_V]
        return x


class StateEstimator(LeafSystem):
    """Proprioceptive state estimation for the hardware bridge (and for simulated sensors).

    @system
    name: StateEstimator
    input_ports:
    - measurement (54, `dt_drake.systems.low_state_decoder` layout)
    output_ports:
    - robot_state (37, dt_drake.core.robot_state layout; base pose by odometry)
    - contact_forces (4): foot normal forces, N (calibrated footForce, see EstimatorCore)
    - foot_contact (4): 1 where the force exceeds the contact threshold
    - estimator_state (9): position, velocity, initial yaw, initialised flag, stance count
    @endsystem

    The math is `EstimatorCore` (see its docstring); it runs as a periodic discrete update every
    `period` seconds.  Orientation, angular velocity, joints and contacts in the outputs come
    straight from the current measurement (feedthrough); position and linear velocity from the
    discrete state.  Before the first valid measurement the state is zero and `robot_state`
    reports the identity attitude.  World-frame quantities are in the odometry frame: origin
    below the start position, x along the initial heading when `zero_initial_yaw`.
    """

    def __init__(self, period: float, core: EstimatorCore | None = None):
        super().__init__()
        self.period = float(period)
        self.core = core or EstimatorCore()
        self._m = self.DeclareVectorInputPort("measurement", meas.MEAS_SIZE)
        self._xd = self.DeclareDiscreteState(self.core.initial())
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        m_ticket = self.input_port_ticket(self._m.get_index())
        self.DeclareVectorOutputPort("robot_state", robot_state.SIZE, self._calc_state,
                                     prerequisites_of_calc={m_ticket, self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "contact_forces", 4, lambda c, o: o.SetFromVector(self.core.forces(self._m.Eval(c))),
            prerequisites_of_calc={m_ticket})
        self.DeclareVectorOutputPort(
            "foot_contact", 4,
            lambda c, o: o.SetFromVector(self.core.contact(self._m.Eval(c)).astype(float)),
            prerequisites_of_calc={m_ticket})
        self.DeclareVectorOutputPort(
            "estimator_state", EST_SIZE,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._xd).value()),
            prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        xs = context.get_discrete_state(self._xd).value()
        discrete_state.get_mutable_vector(self._xd).SetFromVector(
            self.core.step(xs, self._m.Eval(context), self.period))

    def _calc_state(self, context, output):
        output.SetFromVector(self.core.robot_state(context.get_discrete_state(self._xd).value(),
                                                   self._m.Eval(context)))
