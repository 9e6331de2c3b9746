"""LaneGapSensor: the GapSensor's distance features for N robots, each on its own terrain lane."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from dt_drake.core import a1, kinematics, robot_state
from dt_drake.core import gap_features as gf
from dt_drake.systems.packed_outputs import PackedOutputs
from dt_drake.core.terrain import TerrainMap


class LaneArrays:
    """The gap edges and platform rectangles of a lane pool as padded arrays, for the readings of
    many robots in one numpy pass (`lane_readings`).  Each lane is a TerrainMap centred at
    y = 0; missing gaps and platforms are padded with +inf edges and empty rectangles."""

    def __init__(self, lanes: list[TerrainMap]):
        g = max(len(lane.gaps) for lane in lanes)
        p = max(len(lane.platforms) for lane in lanes)
        self.starts = np.full((len(lanes), max(g, 1)), np.inf)
        self.ends = np.full((len(lanes), max(g, 1)), np.inf)
        self.box_lo = np.full((len(lanes), max(p, 1), 2), np.inf)
        self.box_hi = np.full((len(lanes), max(p, 1), 2), -np.inf)
        for j, lane in enumerate(lanes):
            self.starts[j, :len(lane.gaps)] = lane.gap_starts
            self.ends[j, :len(lane.gaps)] = lane.gap_ends
            self.box_lo[j, :len(lane.platforms)] = lane._xy_lo
            self.box_hi[j, :len(lane.platforms)] = lane._xy_hi
        self.top = lanes[0].surface_top


def _edge_distances(x: np.ndarray, starts: np.ndarray, ends: np.ndarray, clip) -> np.ndarray:
    """(N, M, 2) `gap_features.gap_edge_distances` of points x (N, M), each robot's on its own
    lane's edges (N, G): the next gap is the first whose far edge lies ahead (end > x)."""
    lo, hi = clip
    idx = (ends[:, None, :] <= x[..., None]).sum(axis=-1)  # gaps behind each point
    valid = idx < np.isfinite(ends).sum(axis=1)[:, None]
    safe = np.minimum(idx, ends.shape[1] - 1)
    start = np.take_along_axis(starts, safe, axis=1)
    end = np.take_along_axis(ends, safe, axis=1)
    d = np.stack([start - x, end - x], axis=-1)
    return np.clip(np.where(valid[..., None], d, hi), lo, hi)


def lane_readings(x: np.ndarray, lanes: np.ndarray, lane_y: np.ndarray, pool: LaneArrays,
                  clip, margin: float) -> np.ndarray:
    """(N, 18) readings of N robots as `GapSensor` computes them, robot k on lane `lanes[k]`
    (whose terrain is centred at y = `lane_y[k]` in the world): feet_gap_distances (8),
    feet_in_gap (4), base_gap_distances (2), front_feet_gap_distances (4).  x: (N, 37)
    robot_states (world)."""
    R = robot_state.rotations(x[:, robot_state.QUAT])
    feet_base = a1.HIP_ORIGINS + kinematics.leg_fk(x[:, robot_state.JOINT_Q].reshape(-1, 4, 3))
    base = x[:, robot_state.POS] - np.stack([np.zeros_like(lane_y), lane_y,
                                             np.zeros_like(lane_y)], axis=1)
    feet = base[:, None, :] + np.einsum("nij,nkj->nki", R, feet_base)  # (N, 4, 3), lane frame
    starts, ends = pool.starts[lanes], pool.ends[lanes]
    distances = _edge_distances(np.concatenate([feet[..., 0], base[:, :1]], axis=1), starts,
                                ends, clip)  # (N, 5, 2): the feet, then the base
    xy = feet[..., None, :2]  # against each platform rectangle of the lane
    on = ((xy >= pool.box_lo[lanes][:, None]) & (xy <= pool.box_hi[lanes][:, None])) \
        .all(axis=-1).any(axis=-1)
    in_gap = (feet[..., 2] - a1.FOOT_RADIUS < pool.top - margin) & ~on
    feet_d = distances[:, :4].reshape(-1, 8)
    return np.concatenate([feet_d, in_gap.astype(float), distances[:, 4], feet_d[:, :4]],
                          axis=1)


class LaneGapSensor(PackedOutputs):
    """Gap distances and in-gap flags of N robots, robot k on lane `lane_of[k]` of a lane pool.

    @system
    name: LaneGapSensor
    input_ports:
    - robot_state (37 N): the robots' states one after the other (world frame)
    output_ports:
    - feet_gap_distances (8 N)
    - feet_in_gap (4 N)
    - base_gap_distances (2 N)
    - front_feet_gap_distances (4 N)
    @endsystem

    The batched engine's `GapSensor` (`dt_drake.builders.fleet`): lane j's terrain is
    `lanes[j]` (a TerrainMap centred at y = 0, built with its own seed) placed at y =
    `lane_y[j]` in the plant.  Which lane each robot runs on is a numeric parameter of the
    context (`set_lane`): a reset moves a robot to another lane by setting its state and this
    parameter, and nothing is rebuilt.  Each robot's readings are `GapSensor`'s on its lane
    (`lane_readings`); the ports are port-major (every robot's feet_gap_distances, then every
    robot's feet_in_gap, ...), computed for all robots in one numpy pass.  Computed only when
    pulled (the policy rate).  LiDAR and the height scan are not served here.
    """

    def __init__(self, lanes: list[TerrainMap], lane_y, num_robots: int,
                 config: gf.GapFeaturesConfig | None = None):
        calc = _LaneFeatures(lanes, lane_y, num_robots, config or gf.GapFeaturesConfig())
        n = num_robots
        slices = {"feet_gap_distances": slice(0, 8 * n), "feet_in_gap": slice(8 * n, 12 * n),
                  "base_gap_distances": slice(12 * n, 14 * n),
                  "front_feet_gap_distances": slice(14 * n, 18 * n)}
        super().__init__(calc, "readings", slices, list(slices))

    def set_lane(self, context, robot: int, lane: int) -> None:
        """Put `robot` on lane `lane` in this system's `context`."""
        self.calc.set_lane(self.calc.GetMyMutableContextFromRoot(context), robot, lane)


class _LaneFeatures(LeafSystem):
    """`LaneGapSensor`'s packed `readings` (18 N)."""

    _PARTS = (slice(0, 8), slice(8, 12), slice(12, 14), slice(14, 18))

    def __init__(self, lanes, lane_y, num_robots: int, config: gf.GapFeaturesConfig):
        super().__init__()
        config.validate()
        if len(lanes) != len(lane_y) or not lanes:
            raise ValueError(f"LaneGapSensor: {len(lanes)} lanes but {len(lane_y)} lane offsets")
        self.lanes, self.lane_y = list(lanes), np.asarray(lane_y, dtype=float)
        self._pool = LaneArrays(self.lanes)
        self.num_robots = num_robots
        self._clip = (float(config.distance_clip[0]), float(config.distance_clip[1]))
        self._margin = config.in_gap_margin
        self._lane_param = self.DeclareNumericParameter(
            BasicVector(np.arange(num_robots, dtype=float) % len(lanes)))
        self._state = self.DeclareVectorInputPort("robot_state", robot_state.SIZE * num_robots)
        self.DeclareVectorOutputPort(
            "readings", 18 * num_robots, self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._state.get_index()),
                                   self.numeric_parameter_ticket(NumericParameterIndex(self._lane_param))})

    def set_lane(self, context, robot: int, lane: int) -> None:
        if not 0 <= lane < len(self.lanes):
            raise ValueError(f"lane {lane}: the pool has lanes 0-{len(self.lanes) - 1}")
        context.get_mutable_numeric_parameter(self._lane_param).SetAtIndex(robot, float(lane))

    def _calc(self, context, output: BasicVector) -> None:
        x = self._state.Eval(context).reshape(self.num_robots, robot_state.SIZE)
        lanes = context.get_numeric_parameter(self._lane_param).value().astype(int)
        readings = lane_readings(x, lanes, self.lane_y[lanes], self._pool, self._clip,
                                 self._margin)
        # Port-major: every robot's feet_gap_distances, then every robot's feet_in_gap, ...
        output.SetFromVector(np.concatenate([readings[:, part].ravel() for part in self._PARTS]))
