"""Observation assembly from named feature groups, pure numpy (paper Methods "Observation Space").

Shared by the gymnasium envs and by anything that runs a trained policy elsewhere (a Drake
`PolicySystem` inside the Diagram, the hardware bridge): give it the same group list, the same
signals and it builds the same vector.

    signals  = {port name: np.ndarray}   # the locomotion Diagram's output ports (dt_drake.diagrams.locomotion)
    obs      = assemble_observation(groups, signals, previous_action, v_des)   # float32
    size     = observation_size(groups, action_size)
    ports    = required_ports(groups)      # which Diagram output ports to read

The observation is the concatenation of the resolved groups in the canonical order of `GROUPS`
(below), whatever order the list gives.  Macros expand to groups:

    vestibular     = base_rpy, base_lin_vel, base_ang_vel  (IMU: body orientation, velocities)
    proprioceptive = joint_pos, joint_vel
    cpg            = cpg_r, cpg_r_dot, cpg_theta, cpg_theta_dot
    blind          = vestibular + proprioceptive + foot_contact + previous_action + cpg + v_des

Groups (size; source port; definition), canonical order:

    base_rpy (3; robot_state)        roll, pitch, yaw of the base (extrinsic XYZ, rad) -- the
                                     PyBullet course code's orientation observation (default)
    projected_gravity (3; robot_state)  R^T (0, 0, -1): gravity direction in the base frame
                                     (official Isaac code; alternative to base_rpy)
    base_quat (4; robot_state)       base quaternion (w, x, y, z) (alternative)
    base_lin_vel (3; robot_state)    base linear velocity in the base frame, m/s
    base_ang_vel (3; robot_state)    base angular velocity in the base frame, rad/s
    joint_pos (12; robot_state)      joint positions minus a1.STANDING_Q, rad (A1 order)
    joint_vel (12; robot_state)      joint velocities, rad/s
    foot_contact (4; contact_forces) 1 where the foot's normal force > 1 N (FR, FL, RR, RL): the
                                     ContactSensor's foot_contact definition, computed from its
                                     contact_forces port (already read for the rewards)
    previous_action (n_a)            the policy's previous action in [-1, 1] (after clipping)
    cpg_r (4; cpg_state)             oscillator amplitudes r
    cpg_r_dot (4; cpg_state)         dr/dt
    cpg_theta (8; cpg_state)         cos(theta) (4) then sin(theta) (4)
    cpg_theta_dot (4; cpg_state)     dtheta/dt, rad/s
    v_des (1)                        desired forward velocity, m/s
    feet_gap_distances (8; feet_gap_distances)          (start, end) per foot, m (GapSensor)
    front_feet_gap_distances (4; front_feet_gap_distances)  FR, FL only
    rear_feet_gap_distances (4; feet_gap_distances)     RR, RL only (Fig. 5 case 6)
    base_gap_distances (2; base_gap_distances)          (start, end) for the base
    feet_in_gap (4; feet_in_gap)     1 where the foot is in a gap (instantaneous "penetration")
    lidar (15 by default; lidar)     LiDAR ranges, m (GapSensor, 3 channels x 5 rays)
    height_scan (60 by default; height_scan)  12 x 5 terrain heights in front, relative to the base

No normalisation is applied (SB3's VecNormalize or the policy can do it).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from dt_drake.core import a1, robot_state
from dt_drake.core.gap_features import GapFeaturesConfig

_DEFAULT_FEATURES = GapFeaturesConfig()
DEFAULT_FEATURE_SIZES = {"lidar": _DEFAULT_FEATURES.lidar.num_rays,
                         "height_scan": _DEFAULT_FEATURES.height_scan.num_points}


class _Frame:
    """The signals of one control step plus lazily derived quantities (rotation, rpy)."""

    __slots__ = ("signals", "previous_action", "v_des", "_R", "_x")

    def __init__(self, signals, previous_action, v_des):
        self.signals = signals
        self.previous_action = previous_action
        self.v_des = v_des
        self._R = None
        self._x = None

    @property
    def x(self) -> np.ndarray:
        if self._x is None:
            self._x = np.asarray(self.signals["robot_state"], dtype=float)
        return self._x

    @property
    def R(self) -> np.ndarray:
        """Base -> world rotation."""
        if self._R is None:
            self._R = robot_state.quat_to_rotation(self.x[robot_state.QUAT])
        return self._R


class _Batch:
    """The signals of N robots at one control step ((N, size) arrays), for `Group.batch`."""

    __slots__ = ("signals", "previous_action", "v_des", "_R")

    def __init__(self, signals, previous_action, v_des):
        self.signals = signals
        self.previous_action = previous_action
        self.v_des = v_des
        self._R = None

    @property
    def x(self) -> np.ndarray:
        return self.signals["robot_state"]

    @property
    def R(self) -> np.ndarray:
        """(N, 3, 3) base -> world rotations."""
        if self._R is None:
            self._R = robot_state.rotations(self.x[:, robot_state.QUAT])
        return self._R

    def in_base(self, rows: slice) -> np.ndarray:
        """World vectors of robot_state `rows` in each robot's base frame, R^T v."""
        return np.einsum("nji,nj->ni", self.R, self.x[:, rows])

    def theta(self) -> np.ndarray:
        return self.signals["cpg_state"][:, 8:12]


def _rpy(f: _Frame) -> np.ndarray:
    return robot_state.rpy_from_rotation(f.R)


def _cpg(f: _Frame) -> np.ndarray:
    return np.asarray(f.signals["cpg_state"], dtype=float)


@dataclass(frozen=True)
class Group:
    name: str
    size: int | str  # an int, or a key of the feature sizes ("action", "lidar", "height_scan")
    ports: tuple[str, ...]
    fn: Callable[[_Frame], np.ndarray]
    # The same for N robots at once (a _Batch -> (N, size)); None: not batched.
    batch: Callable[[_Batch], np.ndarray] | None = None


def _rows(name: str, part: slice | None = None) -> Callable[[_Batch], np.ndarray]:
    return lambda b: b.signals[name] if part is None else b.signals[name][:, part]


def _port(name: str, rows: slice | None = None) -> Callable[[_Frame], np.ndarray]:
    if rows is None:
        return lambda f: f.signals[name]
    return lambda f: np.asarray(f.signals[name])[rows]


_GROUP_LIST = [
    Group("base_rpy", 3, ("robot_state",), _rpy,
          lambda b: robot_state.rpy_from_rotations(b.R)),
    Group("projected_gravity", 3, ("robot_state",), lambda f: -f.R[2, :],
          lambda b: -b.R[:, 2, :]),
    Group("base_quat", 4, ("robot_state",), lambda f: f.x[robot_state.QUAT],
          _rows("robot_state", robot_state.QUAT)),
    Group("base_lin_vel", 3, ("robot_state",), lambda f: f.R.T @ f.x[robot_state.LIN_VEL],
          lambda b: b.in_base(robot_state.LIN_VEL)),
    Group("base_ang_vel", 3, ("robot_state",), lambda f: f.R.T @ f.x[robot_state.ANG_VEL],
          lambda b: b.in_base(robot_state.ANG_VEL)),
    Group("joint_pos", 12, ("robot_state",), lambda f: f.x[robot_state.JOINT_Q] - a1.STANDING_Q,
          lambda b: b.x[:, robot_state.JOINT_Q] - a1.STANDING_Q),
    Group("joint_vel", 12, ("robot_state",), lambda f: f.x[robot_state.JOINT_V],
          _rows("robot_state", robot_state.JOINT_V)),
    Group("foot_contact", 4, ("contact_forces",),
          lambda f: (np.asarray(f.signals["contact_forces"]) > a1.CONTACT_THRESHOLD).astype(float),
          lambda b: (b.signals["contact_forces"] > a1.CONTACT_THRESHOLD).astype(float)),
    Group("previous_action", "action", (), lambda f: f.previous_action,
          lambda b: b.previous_action),
    Group("cpg_r", 4, ("cpg_state",), lambda f: _cpg(f)[0:4], _rows("cpg_state", slice(0, 4))),
    Group("cpg_r_dot", 4, ("cpg_state",), lambda f: _cpg(f)[4:8],
          _rows("cpg_state", slice(4, 8))),
    Group("cpg_theta", 8, ("cpg_state",),
          lambda f: np.concatenate([np.cos(_cpg(f)[8:12]), np.sin(_cpg(f)[8:12])]),
          lambda b: np.concatenate([np.cos(b.theta()), np.sin(b.theta())], axis=1)),
    Group("cpg_theta_dot", 4, ("cpg_state",), lambda f: _cpg(f)[12:16],
          _rows("cpg_state", slice(12, 16))),
    Group("v_des", 1, (), lambda f: np.array([f.v_des], dtype=float),
          lambda b: b.v_des[:, None]),
    Group("feet_gap_distances", 8, ("feet_gap_distances",), _port("feet_gap_distances"),
          _rows("feet_gap_distances")),
    Group("front_feet_gap_distances", 4, ("front_feet_gap_distances",),
          _port("front_feet_gap_distances"), _rows("front_feet_gap_distances")),
    Group("rear_feet_gap_distances", 4, ("feet_gap_distances",),
          _port("feet_gap_distances", slice(4, 8)), _rows("feet_gap_distances", slice(4, 8))),
    Group("base_gap_distances", 2, ("base_gap_distances",), _port("base_gap_distances"),
          _rows("base_gap_distances")),
    Group("feet_in_gap", 4, ("feet_in_gap",), _port("feet_in_gap"), _rows("feet_in_gap")),
    Group("lidar", "lidar", ("lidar",), _port("lidar")),
    Group("height_scan", "height_scan", ("height_scan",), _port("height_scan")),
]
GROUPS: dict[str, Group] = {g.name: g for g in _GROUP_LIST}
_ORDER = {name: i for i, name in enumerate(GROUPS)}

MACROS: dict[str, tuple[str, ...]] = {
    "vestibular": ("base_rpy", "base_lin_vel", "base_ang_vel"),
    "proprioceptive": ("joint_pos", "joint_vel"),
    "cpg": ("cpg_r", "cpg_r_dot", "cpg_theta", "cpg_theta_dot"),
}
MACROS["blind"] = (MACROS["vestibular"] + MACROS["proprioceptive"] + ("foot_contact",
                   "previous_action") + MACROS["cpg"] + ("v_des",))
EXTEROCEPTIVE = ("feet_gap_distances", "front_feet_gap_distances", "rear_feet_gap_distances",
                 "base_gap_distances", "feet_in_gap", "lidar", "height_scan")


@functools.lru_cache(maxsize=256)
def _resolve(groups: tuple[str, ...]) -> tuple[str, ...]:
    names = set()
    for g in groups:
        if g in MACROS:
            names.update(MACROS[g])
        elif g in GROUPS:
            names.add(g)
        else:
            raise ValueError(f"unknown observation group {g!r}; groups: {', '.join(GROUPS)}; "
                             f"macros: {', '.join(MACROS)}")
    if not names:
        raise ValueError("no observation groups given")
    return tuple(sorted(names, key=_ORDER.__getitem__))


def resolve_groups(groups: Sequence[str]) -> tuple[str, ...]:
    """Expand macros, drop duplicates, sort into the canonical order; ValueError on unknown names.
    """
    return _resolve(tuple(groups))


def _size(group: Group, action_size: int, feature_sizes: Mapping[str, int]) -> int:
    if isinstance(group.size, int):
        return group.size
    if group.size == "action":
        return int(action_size)
    return int(feature_sizes.get(group.size, DEFAULT_FEATURE_SIZES[group.size]))


def group_slices(groups: Sequence[str], action_size: int = 12,
                 feature_sizes: Mapping[str, int] | None = None) -> dict[str, slice]:
    """{group name: slice of the observation vector}, in order."""
    feature_sizes = feature_sizes or {}
    out, k = {}, 0
    for name in resolve_groups(groups):
        n = _size(GROUPS[name], action_size, feature_sizes)
        out[name] = slice(k, k + n)
        k += n
    return out


def observation_size(groups: Sequence[str], action_size: int = 12,
                     feature_sizes: Mapping[str, int] | None = None) -> int:
    """Length of the observation of `groups` (`feature_sizes` overrides the lidar / height-scan
    sizes when the GapSensor is configured differently from the default)."""
    slices = group_slices(groups, action_size, feature_sizes)
    return max((s.stop for s in slices.values()), default=0)


def required_ports(groups: Sequence[str]) -> tuple[str, ...]:
    """The Diagram output ports the groups read (sorted, unique)."""
    return tuple(sorted({p for name in resolve_groups(groups) for p in GROUPS[name].ports}))


def assemble_observation(groups: Sequence[str], signals: Mapping[str, np.ndarray],
                         previous_action: np.ndarray, v_des: float) -> np.ndarray:
    """The observation vector (float32) of `groups` from one control step's port values.

    `signals` maps Diagram output port names (at least `required_ports(groups)`) to arrays;
    `previous_action` is the policy's previous action (zeros after a reset); `v_des` in m/s.
    """
    frame = _Frame(signals, np.asarray(previous_action, dtype=float), float(v_des))
    parts = [np.asarray(GROUPS[name].fn(frame), dtype=float).ravel()
             for name in resolve_groups(groups)]
    return np.concatenate(parts).astype(np.float32)


def noise_std(noise: Mapping[str, float], slices: Mapping[str, slice], size: int) -> np.ndarray:
    """Per-entry std of the observation noise {group: std} (randomisation.observation_noise) on
    an observation laid out by `slices`; ValueError naming a group the observation lacks."""
    std = np.zeros(size)
    for name, value in noise.items():
        if name not in slices:
            raise ValueError(f"{name}: not an observation group of this env "
                             f"({', '.join(slices)})")
        std[slices[name]] = value
    return std


def assemble_observations(groups: Sequence[str], signals: Mapping[str, np.ndarray],
                          previous_actions: np.ndarray, v_des: np.ndarray) -> np.ndarray:
    """`assemble_observation` for N robots at once: `signals` maps port names to (N, size)
    arrays, previous_actions is (N, n_a), v_des (N,); returns (N, n_obs) float32, row k equal
    to assemble_observation of robot k's values (to rounding).  The batched engine's."""
    frame = _Batch(signals, np.asarray(previous_actions, dtype=float),
                   np.asarray(v_des, dtype=float))
    parts = []
    for name in resolve_groups(groups):
        group = GROUPS[name]
        if group.batch is None:
            raise ValueError(f"observation group {name!r} has no batched form")
        parts.append(np.asarray(group.batch(frame), dtype=float))
    return np.concatenate(parts, axis=1).astype(np.float32)


__all__ = ["GROUPS", "MACROS", "EXTEROCEPTIVE", "Group", "DEFAULT_FEATURE_SIZES", "resolve_groups",
           "group_slices", "observation_size", "required_ports", "assemble_observation",
           "assemble_observations", "noise_std"]
