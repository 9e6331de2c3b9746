"""RobotStates: the plant state of N A1 model instances as N robot_state vectors."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from dt_drake.core import robot_state


class RobotStates(LeafSystem):
    """The batched engine's robot_state layout (`dt_drake.builders.fleet`).

    @system
    name: RobotStates
    input_ports:
    - plant_state (the plant's q and v)
    output_ports:
    - robot_state (37 N): each robot's state in `dt_drake.core.robot_state`'s layout, robot after robot
    @endsystem

    `index` (N, 37) holds the plant state index of each robot's entries.  The single-robot Diagram
    permutes with a C++ MatrixGain; for N robots that matrix is (37 N)^2, so this gathers with one
    numpy index instead (computed only when pulled: sensors and the env at the policy rate).
    """

    def __init__(self, index: np.ndarray, plant_state_size: int):
        super().__init__()
        self.index = np.asarray(index, dtype=int)
        if self.index.ndim != 2 or self.index.shape[1] != robot_state.SIZE:
            raise ValueError(f"RobotStates: index must be (N, {robot_state.SIZE}), got "
                             f"{self.index.shape}")
        self._flat = self.index.ravel()
        self._plant = self.DeclareVectorInputPort("plant_state", plant_state_size)
        self.DeclareVectorOutputPort(
            "robot_state", self._flat.size, self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._plant.get_index())})

    def _calc(self, context, output) -> None:
        output.SetFromVector(self._plant.Eval(context)[self._flat])
