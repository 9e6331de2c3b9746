"""DcmEstimator: LIPM divergent component of motion, CoP and DCM offset (paper Supplementary S.3).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake.core import a1, lipm
from dt_drake.systems.packed_outputs import PackedOutputs


class DcmEstimator(PackedOutputs):
    """CoM from the plant's kinematics, omega0 = sqrt(g / dz), xi = c + c_dot / omega0.

    @system
    name: DcmEstimator
    input_ports:
    - plant_state (37, the plant's own ordering)
    - center_of_pressure (4): the ContactSensor's loaded-feet contact point and total force
    output_ports:
    - com (6): CoM position and velocity in world
    - dcm (2): xi, horizontal
    - cop (2): the centre of pressure (airborne: the CoM's ground projection)
    - dcm_offset (2): xi - CoP, x and y
    @endsystem

    dz is the CoM height above the CoP (see `dt_drake.core.lipm.dcm_state`).  Computed only when
    pulled; all outputs are slices of one evaluation.  The CoM comes from a model of the robot
    whose trunk mass and CoM offset are a parameter of this system (`set_trunk_offset`), so a
    randomised base mass reads as the plant's own CoM.
    """

    def __init__(self, plant, terrain_map, threshold: float = a1.CONTACT_THRESHOLD):
        slices = {"com": slice(0, 6), "dcm": slice(6, 8), "cop": slice(8, 10),
                  "dcm_offset": slice(10, 12)}
        self._estimate = _DcmEstimate(plant, terrain_map, threshold)
        super().__init__(self._estimate, "estimate", slices, list(slices))

    def set_trunk_offset(self, context, added_mass: float, com_offset) -> None:
        """In this system's `context`: the trunk carries `added_mass` kg more, its CoM moved by
        `com_offset` (m, trunk frame), as `dt_drake.core.a1.trunk_spatial_inertia` builds it."""
        inner = self.GetMutableSubsystemContext(self._estimate, context)
        inner.get_mutable_numeric_parameter(0).SetFromVector(
            [float(added_mass), *(float(v) for v in com_offset)])


class _DcmEstimate(LeafSystem):
    """The packed `estimate` (12) of `DcmEstimator`: com, dcm, cop, dcm_offset."""

    def __init__(self, plant, terrain_map, threshold: float):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._trunk = plant.GetBodyByName(a1.BASE_LINK)
        self._default_trunk = self._trunk.default_spatial_inertia()
        # Added trunk mass (kg) and CoM offset (3, m): a model parameter, zero by default.
        self._offset_index = self.DeclareNumericParameter(BasicVector(np.zeros(4)))
        self._applied = (0.0, 0.0, 0.0, 0.0)
        self._terrain = terrain_map
        self.threshold = threshold
        self._plant_state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._cop = self.DeclareVectorInputPort("center_of_pressure", 4)
        self.DeclareVectorOutputPort("estimate", 12, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket(),
                                                            self.all_parameters_ticket()})

    def _calc(self, context, output):
        plant, ctx = self._plant, self._plant_context
        offset = tuple(context.get_numeric_parameter(self._offset_index).value().tolist())
        if offset != self._applied:  # the model context is shared: follow this context's trunk
            self._trunk.SetSpatialInertiaInBodyFrame(
                ctx, a1.trunk_spatial_inertia(self._default_trunk, offset[0], offset[1:]))
            self._applied = offset
        plant.SetPositionsAndVelocities(ctx, self._plant_state.Eval(context))
        com = plant.CalcCenterOfMassPositionInWorld(ctx).tolist()
        com_vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx).tolist()
        cop = self._cop.Eval(context).tolist()
        if cop[3] > self.threshold:
            xi, cop, offset = lipm.dcm_state(com, com_vel, cop[:3])
        else:  # airborne: measured from the terrain under the CoM
            xi, cop, offset = lipm.dcm_state(
                com, com_vel, None, self._terrain.height_at_point(com[0], com[1]))
        output.SetFromVector(com + com_vel + xi + cop + offset)
