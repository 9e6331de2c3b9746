"""GapSensor: the exteroceptive gap features of paper Methods "Observation Space" as a LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from dt_drake import gap_features as gf
from dt_drake import kinematics, robot_state
from dt_drake.terrain import TerrainMap


class GapSensor(LeafSystem):
    """Gap distances, in-gap booleans, LiDAR depths and a height scan from the robot state.

    The math lives in `dt_drake.gap_features`; this system unpacks `robot_state` (layout in
    `dt_drake.robot_state`), computes the foot-sphere centres with `dt_drake.kinematics.feet_in_world`
    (once per input change, in a cache entry) and calls it.  Every output depends on the
    `robot_state` input only (not on time, state or parameters), and nothing is computed unless the
    port is evaluated, i.e. at the policy rate.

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
        super().__init__()
        config = config or gf.GapFeaturesConfig()
        config.validate()
        self._terrain = terrain_map
        self._config = config
        self._clip = (float(config.distance_clip[0]), float(config.distance_clip[1]))
        self._lidar_dirs = config.lidar.directions_base()
        self._scan_points = config.height_scan.points_base()

        self._state_port = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        state_ticket = {self.input_port_ticket(self._state_port.get_index())}
        self._feet_cache = self.DeclareCacheEntry(
            "foot sphere centres in world (4 x 3)",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros((4, 3))),
                          calc=self._calc_feet),
            prerequisites_of_calc=state_ticket,
        )
        feet_ticket = {self._feet_cache.ticket()}
        self._distances_cache = self.DeclareCacheEntry(
            "per-foot (start, end) distances to the next gap (4 x 2)",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros((4, 2))),
                          calc=self._calc_distances),
            prerequisites_of_calc=feet_ticket,
        )
        distances_ticket = {self._distances_cache.ticket()}
        self.DeclareVectorOutputPort(
            "feet_gap_distances", 8,
            lambda c, o: o.SetFromVector(self._distances_cache.Eval(c).ravel()),
            prerequisites_of_calc=distances_ticket)
        self.DeclareVectorOutputPort(
            "front_feet_gap_distances", 4,
            lambda c, o: o.SetFromVector(self._distances_cache.Eval(c)[list(gf.FRONT_LEGS)].ravel()),
            prerequisites_of_calc=distances_ticket)
        self.DeclareVectorOutputPort("base_gap_distances", 2, self._calc_base_distances,
                                     prerequisites_of_calc=state_ticket)
        self.DeclareVectorOutputPort("feet_in_gap", 4, self._calc_feet_in_gap,
                                     prerequisites_of_calc=feet_ticket)
        self.DeclareVectorOutputPort("lidar", config.lidar.num_rays, self._calc_lidar,
                                     prerequisites_of_calc=state_ticket)
        self.DeclareVectorOutputPort("height_scan", config.height_scan.num_points,
                                     self._calc_height_scan, prerequisites_of_calc=state_ticket)

    @property
    def terrain_map(self) -> TerrainMap:
        return self._terrain

    @property
    def config(self) -> gf.GapFeaturesConfig:
        return self._config

    # ------------------------------------------------------------------------------- calcs

    def _state(self, context) -> np.ndarray:
        return self._state_port.Eval(context)

    def _calc_feet(self, context, abstract_value) -> None:
        x = self._state(context)
        feet = kinematics.feet_in_world(x[robot_state.POS], x[robot_state.QUAT],
                                        x[robot_state.JOINT_Q])
        abstract_value.set_value(np.asarray(feet, dtype=float))

    def _feet(self, context) -> np.ndarray:
        return self._feet_cache.Eval(context)

    def _calc_distances(self, context, abstract_value) -> None:
        abstract_value.set_value(gf.feet_gap_distances(self._feet(context), self._terrain,
                                                       self._clip))

    def _calc_base_distances(self, context, output: BasicVector) -> None:
        x = self._state(context)
        output.SetFromVector(gf.base_gap_distances(x[robot_state.POS], self._terrain, self._clip))

    def _calc_feet_in_gap(self, context, output: BasicVector) -> None:
        flags = gf.feet_in_gap(self._feet(context), self._terrain, self._config.in_gap_margin)
        output.SetFromVector(flags.astype(float))

    def _calc_lidar(self, context, output: BasicVector) -> None:
        x = self._state(context)
        R = robot_state.quat_to_rotation(x[robot_state.QUAT])
        output.SetFromVector(gf.lidar(x[robot_state.POS], R, self._terrain, self._config.lidar,
                                      directions_base=self._lidar_dirs))

    def _calc_height_scan(self, context, output: BasicVector) -> None:
        x = self._state(context)
        yaw = robot_state.roll_pitch_yaw(x[robot_state.QUAT])[2]
        output.SetFromVector(gf.height_scan(x[robot_state.POS], yaw, self._terrain,
                                            self._config.height_scan,
                                            points_base=self._scan_points))
