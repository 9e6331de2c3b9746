"""Exteroceptive gap features (paper Methods "Observation Space"), plain Python and numpy.

Works on positions only (no Drake, no kinematics), so the same code serves the simulated sensor
(`dt_drake.systems.gap_sensor.GapSensor`) and hardware logs with odometry.  Geometry comes from a
`dt_drake.core.terrain.TerrainMap`.

Features:

* Predictive, explicit (paper: "foot distance and/or base distance to the beginning and end of a
  gap"): `feet_gap_distances` (4 x 2), `front_feet_gap_distances` (2 x 2), `base_gap_distances` (2).
  Each pair is (x_start - x, x_end - x) for the next gap whose far edge is ahead of x, clipped to
  `distance_clip` (default [-1, 1] m); with no gap ahead both are the clip maximum ("far away").
  Inside a gap the first is negative.  Distances are along world x (the travel direction; the gaps
  span the terrain's full width), measured from the foot sphere centre / base origin.
* Instantaneous (paper: "boolean indicators of stepping into a gap"): `feet_in_gap` (4).
* Visual depth (paper: "a LiDAR sensor at the front of the robot to return depth measurements along
  three channels"): `lidar`, analytic ray casting against the terrain (`TerrainMap.ray_distance`).
* Height map (paper Results, Isaac Gym; official code's 12 x 5 grid in front of the robot):
  `height_scan`.

The distance and in-gap features take arrays of any length (hardware logs); the sensor's single
pose goes through the per-point functions `edge_distances` and `in_gap`, and `lidar` and
`height_scan` work on one pose.  For one pose Python floats are cheaper than numpy here: the
simulator calls the sensor after ~10 ms of C++ physics, when numpy's call overhead is at its worst
(docs/performance.md).
"""


import dataclasses as dc
import math

import numpy as np

from dt_drake.core import a1
from dt_drake.core.config import require
from dt_drake.core.robot_state import as_floats

# Legs in A1 order FR, FL, RR, RL; the front feet are rows 0 and 1.
FRONT_LEGS = (0, 1)
# Default clip of the gap distances, metres (lower bound never binds: it is at most minus the
# widest gap; the upper bound is the look-ahead).
DEFAULT_DISTANCE_CLIP = (-1.0, 1.0)
# A foot is "in a gap" when it is over a gap and its lowest point (centre z - FOOT_RADIUS) is more
# than this below the platform top, i.e. it has dropped past the edge.
IN_GAP_MARGIN = 0.005




@dc.dataclass
class LidarConfig:
    """Front-mounted depth sensor: len(pitch_deg) channels x len(yaw_deg) rays.

    The paper's PyBullet LiDAR returns depth along three channels; it gives no angles, so these are
    our choice: three downward pitches covering ~0.3 to ~1.1 m ahead at standing height, and five
    rays per channel across +-20 deg.  Output order is channel-major: index = channel * n_yaw + ray.
    """

    # Mount point in the base frame: just ahead of the trunk's front face (half-length 0.1335 m).
    mount_xyz: list[float] = dc.field(default_factory=lambda: [0.15, 0.0, 0.0])
    # Downward pitch of each channel, degrees (0 = horizontal, 90 = straight down).
    pitch_deg: list[float] = dc.field(default_factory=lambda: [15.0, 30.0, 45.0])
    # Horizontal angle of each ray in a channel, degrees (positive = left).
    yaw_deg: list[float] = dc.field(default_factory=lambda: [-20.0, -10.0, 0.0, 10.0, 20.0])
    # Ranges beyond this (or no hit) read max_range, metres.
    max_range: float = 2.0

    @property
    def num_rays(self) -> int:
        return len(self.pitch_deg) * len(self.yaw_deg)

    def validate(self, prefix: str = "lidar") -> None:
        require(len(self.mount_xyz) == 3, f"{prefix}.mount_xyz",
                 f"needs 3 values, got {len(self.mount_xyz)}")
        require(len(self.pitch_deg) >= 1, f"{prefix}.pitch_deg", "needs at least one channel")
        require(len(self.yaw_deg) >= 1, f"{prefix}.yaw_deg", "needs at least one ray")
        for name in ("mount_xyz", "pitch_deg", "yaw_deg"):
            require(all(math.isfinite(v) for v in getattr(self, name)), f"{prefix}.{name}",
                     "must be finite")
        require(math.isfinite(self.max_range) and self.max_range > 0, f"{prefix}.max_range",
                 f"must be > 0, got {self.max_range}")

    def directions_base(self) -> np.ndarray:
        """(N, 3) unit ray directions in the base frame, channel-major."""
        p = np.radians(np.asarray(self.pitch_deg, dtype=float))[:, None]
        y = np.radians(np.asarray(self.yaw_deg, dtype=float))[None, :]
        d = np.stack(np.broadcast_arrays(np.cos(p) * np.cos(y), np.cos(p) * np.sin(y),
                                         -np.sin(p) * np.ones_like(y)), axis=-1)
        return d.reshape(-1, 3)


@dc.dataclass
class HeightScanConfig:
    """Grid of terrain-height samples in front of the robot, in the yaw-aligned base frame.

    Defaults are the official code's 12 x 5 grid: x from 0.13 to 0.67 m, y from -0.23 to 0.23 m
    (paper: "a height-map in front of the robot, beginning below its front hip").  Output order is
    x-major: index = ix * ny + iy.
    """

    x_min: float = 0.13
    x_max: float = 0.67
    nx: int = 12
    y_min: float = -0.23
    y_max: float = 0.23
    ny: int = 5
    # True: terrain height minus the base height (so flat ground under a standing A1 reads about
    # -0.30 and a gap reads -depth - base_z).  False: absolute terrain height (0 or -depth).
    relative_to_base: bool = True

    @property
    def num_points(self) -> int:
        return self.nx * self.ny

    def validate(self, prefix: str = "height_scan") -> None:
        for name in ("nx", "ny"):
            require(int(getattr(self, name)) >= 1, f"{prefix}.{name}", "must be >= 1")
        for name in ("x_min", "x_max", "y_min", "y_max"):
            require(math.isfinite(getattr(self, name)), f"{prefix}.{name}", "must be finite")
        require(self.x_min <= self.x_max, f"{prefix}.x_min",
                 f"must be <= {prefix}.x_max ({self.x_min} > {self.x_max})")
        require(self.y_min <= self.y_max, f"{prefix}.y_min",
                 f"must be <= {prefix}.y_max ({self.y_min} > {self.y_max})")

    def points_base(self) -> np.ndarray:
        """(nx * ny, 2) sample points (x, y) in the yaw-aligned base frame, x-major."""
        gx, gy = np.meshgrid(np.linspace(self.x_min, self.x_max, self.nx),
                             np.linspace(self.y_min, self.y_max, self.ny), indexing="ij")
        return np.stack([gx.ravel(), gy.ravel()], axis=1)


@dc.dataclass
class GapFeaturesConfig:
    """Options of the gap sensor (loadable with yaml_load_typed)."""

    distance_clip: list[float] = dc.field(default_factory=lambda: list(DEFAULT_DISTANCE_CLIP))
    in_gap_margin: float = IN_GAP_MARGIN
    lidar: LidarConfig = dc.field(default_factory=LidarConfig)
    height_scan: HeightScanConfig = dc.field(default_factory=HeightScanConfig)

    def validate(self, prefix: str = "gap_features") -> None:
        require(len(self.distance_clip) == 2, f"{prefix}.distance_clip",
                 f"needs 2 values (min, max), got {len(self.distance_clip)}")
        lo, hi = self.distance_clip
        require(math.isfinite(lo) and math.isfinite(hi) and lo < hi, f"{prefix}.distance_clip",
                 f"needs finite min < max, got {self.distance_clip}")
        require(math.isfinite(self.in_gap_margin) and self.in_gap_margin >= 0,
                 f"{prefix}.in_gap_margin", f"must be >= 0, got {self.in_gap_margin}")
        self.lidar.validate(f"{prefix}.lidar")
        self.height_scan.validate(f"{prefix}.height_scan")


# ----------------------------------------------------------------------------- gap distances


def gap_edge_distances(x, terrain_map, clip=DEFAULT_DISTANCE_CLIP) -> np.ndarray:
    """(..., 2): (x_start - x, x_end - x) of the next gap ahead of each x, clipped to `clip`.

    With no gap ahead both entries are clip[1].  Vectorised (logs); `edge_distances` is the same
    for one point on Python floats (the sensor, every policy step).
    """
    x = np.asarray(x, dtype=float)
    lo, hi = clip
    start, end, valid = terrain_map.next_gap_edges(x)
    d = np.stack([start - x, end - x], axis=-1)
    d = np.where(valid[..., None], d, hi)
    return np.clip(d, lo, hi)


def edge_distances(x: float, terrain_map, clip=DEFAULT_DISTANCE_CLIP) -> tuple[float, float]:
    """`gap_edge_distances` of one point, on Python floats."""
    lo, hi = clip
    gap = terrain_map.next_gap(x)
    if gap is None:
        return hi, hi
    return min(max(gap[0] - x, lo), hi), min(max(gap[1] - x, lo), hi)


def feet_gap_distances(foot_pos, terrain_map, clip=DEFAULT_DISTANCE_CLIP) -> np.ndarray:
    """(4, 2) per-foot distances to the front and back edge of its next gap (foot_pos (4, 2|3))."""
    foot_pos = np.asarray(foot_pos, dtype=float)
    return gap_edge_distances(foot_pos[:, 0], terrain_map, clip)


def front_feet_gap_distances(foot_pos, terrain_map, clip=DEFAULT_DISTANCE_CLIP) -> np.ndarray:
    """(2, 2): `feet_gap_distances` of the front feet (FR, FL) only.

    Accepts all four feet (4, 2|3), rows FR, FL, RR, RL, or only the front two (2, 2|3).
    """
    foot_pos = np.asarray(foot_pos, dtype=float)
    front = foot_pos[list(FRONT_LEGS)] if len(foot_pos) == 4 else foot_pos
    return gap_edge_distances(front[:, 0], terrain_map, clip)


def base_gap_distances(base_xy, terrain_map, clip=DEFAULT_DISTANCE_CLIP) -> np.ndarray:
    """(2,): distances of the base origin (x of base_xy / base_pos) to its next gap's edges."""
    return gap_edge_distances(np.asarray(base_xy, dtype=float)[0], terrain_map, clip)


def feet_in_gap(foot_pos, terrain_map, margin: float = IN_GAP_MARGIN,
                foot_radius: float = a1.FOOT_RADIUS) -> np.ndarray:
    """(4,) booleans: foot centre over no platform and foot bottom below -margin.

    foot_pos (4, 3) are the foot sphere centres in world; "over no platform" means the terrain
    height under the centre is below the platform top (a gap, or off a stepping stone).
    """
    return np.array([in_gap(foot, terrain_map, margin, foot_radius)
                     for foot in np.asarray(foot_pos, dtype=float).tolist()], dtype=bool)


def in_gap(foot, terrain_map, margin: float = IN_GAP_MARGIN,
           foot_radius: float = a1.FOOT_RADIUS) -> bool:
    """`feet_in_gap` of one foot centre (x, y, z), on Python floats."""
    x, y, z = foot
    top = terrain_map.surface_top
    return z - foot_radius < top - margin and terrain_map.height_at_point(x, y) < top


# -------------------------------------------------------------------------------------- lidar


def lidar(base_pos, base_rot, terrain_map, config: LidarConfig | None = None,
          directions_base=None) -> np.ndarray:
    """(num_rays,) depth readings of the front LiDAR (see `LidarConfig`), metres.

    base_pos (3,) and base_rot (3, 3) (base -> world, array or nested rows) are the trunk pose;
    `directions_base` lets a caller pass `config.directions_base()` precomputed (an (N, 3) array
    or a list of triples).  One pose, so the rays are rotated and cast on Python floats.
    """
    config = config or LidarConfig()
    if directions_base is None:
        directions_base = config.directions_base()
    if isinstance(directions_base, np.ndarray):
        directions_base = directions_base.tolist()
    if isinstance(base_rot, np.ndarray):
        base_rot = base_rot.tolist()
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = base_rot
    px, py, pz = as_floats(base_pos)
    mx, my, mz = config.mount_xyz
    origin = (px + r00 * mx + r01 * my + r02 * mz, py + r10 * mx + r11 * my + r12 * mz,
              pz + r20 * mx + r21 * my + r22 * mz)
    max_range = float(config.max_range)
    cast = terrain_map.ray_distance
    return np.array([cast(origin, (r00 * x + r01 * y + r02 * z, r10 * x + r11 * y + r12 * z,
                                   r20 * x + r21 * y + r22 * z), max_range)
                     for x, y, z in directions_base])


# --------------------------------------------------------------------------------- height scan


def height_scan(base_pos, base_yaw: float, terrain_map, config: HeightScanConfig | None = None,
                points_base=None) -> np.ndarray:
    """(nx * ny,) terrain heights on the grid in front of the robot (see `HeightScanConfig`).

    The grid is in the yaw-aligned base frame (rotated by base_yaw only, so roll/pitch do not tilt
    it).  Relative to base z by default: terrain height - base_pos[2].  `points_base` lets a
    caller pass `config.points_base()` precomputed (an (N, 2) array or a list of pairs).  One
    pose, so each point is a float `TerrainMap.height_at_point` query.
    """
    config = config or HeightScanConfig()
    if points_base is None:
        points_base = config.points_base()
    if isinstance(points_base, np.ndarray):
        points_base = points_base.tolist()
    x, y, z = as_floats(base_pos)
    c, s = math.cos(base_yaw), math.sin(base_yaw)
    offset = z if config.relative_to_base else 0.0
    height = terrain_map.height_at_point
    return np.array([height(x + c * u - s * v, y + s * u + c * v) - offset
                     for u, v in points_base])
