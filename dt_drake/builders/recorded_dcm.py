"""The DCM offset of recorded robot states (hardware logs, replays), as the DcmEstimator computes
it in simulation: the LIPM of `dt_drake.core.lipm` with the CoM from the A1's MultibodyPlant and the
centre of pressure from the foot forces at the foot kinematics' contact points."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from dt_drake.core import a1, lipm, robot_state
from dt_drake.builders.plant import robot_state_permutation


class CenterOfMass:
    """CoM position and velocity (world) of robot_state rows, from the A1 model's plant."""

    def __init__(self, model_path: str | None = None):
        self._plant = MultibodyPlant(0.0)
        Parser(self._plant).AddModels(str(model_path or a1.model_path()))
        self._plant.Finalize()
        self._context = self._plant.CreateDefaultContext()
        self._perm = robot_state_permutation(self._plant)
        self._plant_x = np.empty(robot_state.SIZE)

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._plant_x[self._perm] = x
        self._plant.SetPositionsAndVelocities(self._context, self._plant_x)
        return (self._plant.CalcCenterOfMassPositionInWorld(self._context),
                self._plant.CalcCenterOfMassTranslationalVelocityInWorld(self._context))


def dcm_offsets(x: np.ndarray, foot_pos: np.ndarray, foot_force: np.ndarray,
                threshold: float = a1.CONTACT_THRESHOLD, terrain_map=None,
                com: CenterOfMass | None = None) -> np.ndarray:
    """(N, 2) horizontal DCM offset xi - CoP of N robot_state rows.

    foot_pos (N, 4, 3) are the foot-sphere centres in world; a loaded foot (force > threshold, N)
    presses at the sphere's lowest point.  With no foot loaded the CoP is the CoM's ground
    projection and dz is measured from the terrain under the CoM (`terrain_map`, flat ground at
    z = 0 when None), as in `dt_drake.core.lipm.dcm_state`.
    """
    com = com or CenterOfMass()
    contact_points = np.asarray(foot_pos, dtype=float) - [0.0, 0.0, a1.FOOT_RADIUS]
    out = np.empty((len(x), 2))
    for k, (row, points, forces) in enumerate(zip(np.asarray(x, dtype=float), contact_points,
                                                  np.asarray(foot_force, dtype=float))):
        c, c_dot = com(row)
        cop = lipm.center_of_pressure(points, forces, threshold)
        ground = 0.0
        if cop is None and terrain_map is not None:
            ground = terrain_map.height_at_point(float(c[0]), float(c[1]))
        out[k] = lipm.dcm_state(c, c_dot, cop, ground)[2]
    return out
