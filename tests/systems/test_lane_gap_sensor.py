"""LaneGapSensor: N robots' gap features on their own lanes, equal to GapSensor's on each lane."""

import numpy as np
import pytest

from dt_drake.systems.gap_sensor import GapSensor
from dt_drake.systems.lane_gap_sensor import LaneGapSensor
from dt_drake.core.terrain import TerrainConfig, TerrainMap
from tests.systems.test_gap_sensor import a_state

LANES = [TerrainMap(TerrainConfig(num_gaps=g), seed) for seed, g in enumerate((4, 8, 1))]
LANE_Y = [0.0, 2.5, 5.0]
PORTS = ("feet_gap_distances", "feet_in_gap", "base_gap_distances", "front_feet_gap_distances")


@pytest.mark.parametrize("x", [-0.5, 2.9, 3.12, 3.6, 6.0])
def test_each_robot_reads_what_a_gap_sensor_reads_on_its_lane(x):
    """Four robots, lanes 2, 0, 1, 0 (a lane may hold two in this test), feet before, over and
    in gaps: every port, robot by robot, equals GapSensor's on that lane's terrain."""
    lanes = [2, 0, 1, 0]
    states = [a_state(x=x + 0.07 * k, y=0.03 * k, z=0.31 - 0.2 * (k == 3)) for k in range(4)]
    sensor = LaneGapSensor(LANES, LANE_Y, 4)
    context = sensor.CreateDefaultContext()
    world = []
    for k, (lane, s) in enumerate(zip(lanes, states)):
        sensor.set_lane(context, k, lane)
        w = s.copy()
        w[5] += LANE_Y[lane]
        world.append(w)
    sensor.get_input_port(0).FixValue(context, np.concatenate(world))
    for k, (lane, s) in enumerate(zip(lanes, states)):
        single = GapSensor(LANES[lane])
        sc = single.CreateDefaultContext()
        single.get_input_port(0).FixValue(sc, s)
        for name in PORTS:
            mine = sensor.GetOutputPort(name).Eval(context)
            size = mine.size // 4
            assert np.allclose(mine[size * k:size * (k + 1)],
                               single.GetOutputPort(name).Eval(sc), atol=1e-12), (name, k)


def test_a_lane_outside_the_pool_is_refused():
    sensor = LaneGapSensor(LANES, LANE_Y, 2)
    with pytest.raises(ValueError, match="lanes 0-2"):
        sensor.set_lane(sensor.CreateDefaultContext(), 0, 3)
