"""GapSensor: the exteroceptive gap features of paper Methods "Observation Space" as a system."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake.core import gap_features as gf
from dt_drake.core import kinematics, robot_state
from dt_drake.systems.packed_outputs import PackedOutputs
from dt_drake.core.terrain import TerrainMap

# The front feet FR, FL (gf.FRONT_LEGS) are the first two (start, end) rows of the distances.
_FRONT_ENTRIES = slice(0, 4)
assert gf.FRONT_LEGS == (0, 1)


class GapSensor(PackedOutputs):
    """Gap distances, in-gap booleans, LiDAR depths and a height scan from the robot state.

    The math lives in `dt_drake.core.gap_features`; this system unpacks `robot_state` (layout in
    `dt_drake.core.robot_state`), computes the foot-sphere centres with `dt_drake.core.kinematics` and calls
    it.  The four distance and in-gap outputs are slices of one pass (cheap float queries once the
    feet are known); LiDAR and height scan are computed apart.  Every output depends on the
    `robot_state` input only (not on time, state or parameters), and nothing is computed unless
    the port is evaluated, i.e. at the policy rate.

    @system
    name: GapSensor
    input_ports:
    - robot_state
    output_ports:
    - feet_gap_distances
    - front_feet_gap_distances
    - base_gap_distances
    - feet_in_gap
    - lidar
    - height_scan
    @endsystem

    Output layouts:
      feet_gap_distances (8): (start, end) distance per foot FR, FL, RR, RL, i.e. the (4, 2) array
        of `gap_features.feet_gap_distances` flattened row-major.
      front_feet_gap_distances (4): (start, end) for FR, FL.
      base_gap_distances (2): (start, end) for the base origin.
      feet_in_gap (4): 1.0 where the foot is in a gap, else 0.0 (FR, FL, RR, RL).
      lidar (config.lidar.num_rays, 15 by default): ranges, channel-major.
      height_scan (config.height_scan.num_points, 60 by default): x-major grid.
    """

    def __init__(self, terrain_map: TerrainMap, config: gf.GapFeaturesConfig | None = None):
        config = config or gf.GapFeaturesConfig()
        config.validate()
        slices = {"feet_gap_distances": slice(0, 8), "front_feet_gap_distances": _FRONT_ENTRIES,
                  "base_gap_distances": slice(12, 14), "feet_in_gap": slice(8, 12)}
        super().__init__(_GapFeatures(terrain_map, config), "distances_and_flags", slices,
                         list(slices) + ["lidar", "height_scan"])
        self.terrain_map = terrain_map
        self.config = config


class _GapFeatures(LeafSystem):
    """`GapSensor`'s computations: the packed `distances_and_flags` (14: feet_gap_distances,
    feet_in_gap, base_gap_distances), `lidar` and `height_scan`."""

    def __init__(self, terrain_map: TerrainMap, config: gf.GapFeaturesConfig):
        super().__init__()
        self._terrain = terrain_map
        self._config = config
        self._clip = (float(config.distance_clip[0]), float(config.distance_clip[1]))
        self._lidar_dirs = config.lidar.directions_base().tolist()
        self._scan_points = config.height_scan.points_base().tolist()
        self._state_port = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        state = {self.input_port_ticket(self._state_port.get_index())}
        self.DeclareVectorOutputPort("distances_and_flags", 14, self._calc_distances_and_flags,
                                     prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("lidar", config.lidar.num_rays, self._calc_lidar,
                                     prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("height_scan", config.height_scan.num_points,
                                     self._calc_height_scan, prerequisites_of_calc=state)

    def _state(self, context) -> np.ndarray:
        return self._state_port.Eval(context)

    def _calc_distances_and_flags(self, context, output: BasicVector) -> None:
        x = self._state(context).tolist()  # one pose: Python floats throughout
        base = x[robot_state.POS]
        feet = kinematics.feet_in_world_rows(base, x[robot_state.QUAT], x[robot_state.JOINT_Q])
        values = []
        for foot in feet:
            values += gf.edge_distances(foot[0], self._terrain, self._clip)
        values += [float(gf.in_gap(foot, self._terrain, self._config.in_gap_margin))
                   for foot in feet]
        values += gf.edge_distances(base[0], self._terrain, self._clip)
        output.SetFromVector(values)

    def _calc_lidar(self, context, output: BasicVector) -> None:
        x = self._state(context).tolist()
        R = robot_state.rotation_rows(x[robot_state.QUAT])
        output.SetFromVector(gf.lidar(x[robot_state.POS], R, self._terrain, self._config.lidar,
                                      directions_base=self._lidar_dirs))

    def _calc_height_scan(self, context, output: BasicVector) -> None:
        x = self._state(context).tolist()
        yaw = robot_state.yaw(x[robot_state.QUAT])
        output.SetFromVector(gf.height_scan(x[robot_state.POS], yaw, self._terrain,
                                            self._config.height_scan,
                                            points_base=self._scan_points))
