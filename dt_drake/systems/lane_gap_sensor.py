"""LaneGapSensor: the GapSensor's distance features for N robots, each on its own terrain lane."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from dt_drake import gap_features as gf
from dt_drake import kinematics, robot_state
from dt_drake.systems.packed_outputs import PackedOutputs
from dt_drake.terrain import TerrainMap


def lane_readings(x: list, terrain: TerrainMap, lane_y: float, clip, margin: float) -> list:
    """One robot's 18 readings on its lane, as `GapSensor` computes them on a terrain centred at
    y = 0: feet_gap_distances (8), feet_in_gap (4), base_gap_distances (2), then
    front_feet_gap_distances (4).  `x` is its robot_state (37 floats, world), the lane's terrain
    map is centred at y = `lane_y` in the world."""
    base = list(x[robot_state.POS])
    base[1] -= lane_y
    feet = kinematics.feet_in_world_rows(base, x[robot_state.QUAT], x[robot_state.JOINT_Q])
    distances = []
    for foot in feet:
        distances += gf.edge_distances(foot[0], terrain, clip)
    flags = [float(gf.in_gap(foot, terrain, margin)) for foot in feet]
    return distances + flags + list(gf.edge_distances(base[0], terrain, clip)) + distances[:4]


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
    robot's feet_in_gap, ...).  Computed only when pulled (the policy rate).  LiDAR and the
    height scan are not served here.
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
        self.lanes, self.lane_y = list(lanes), [float(y) for y in lane_y]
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
        x = self._state.Eval(context).tolist()
        lanes = context.get_numeric_parameter(self._lane_param).value().tolist()
        size = robot_state.SIZE
        per_robot = [lane_readings(x[size * k:size * (k + 1)], self.lanes[int(j)],
                                   self.lane_y[int(j)], self._clip, self._margin)
                     for k, j in enumerate(lanes)]
        output.SetFromVector([v for part in self._PARTS for r in per_robot for v in r[part]])
