"""DcmEstimator: LIPM divergent component of motion, CoP and DCM offset (paper Supplementary S.3)."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from dt_drake import a1, lipm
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

    dz is the CoM height above the CoP (see `dt_drake.lipm.dcm_state`).  Computed only when
    pulled; all outputs are slices of one evaluation.
    """

    def __init__(self, plant, terrain_map, threshold: float = a1.CONTACT_THRESHOLD):
        slices = {"com": slice(0, 6), "dcm": slice(6, 8), "cop": slice(8, 10),
                  "dcm_offset": slice(10, 12)}
        super().__init__(_DcmEstimate(plant, terrain_map, threshold), "estimate", slices,
                         list(slices))


class _DcmEstimate(LeafSystem):
    """The packed `estimate` (12) of `DcmEstimator`: com, dcm, cop, dcm_offset."""

    def __init__(self, plant, terrain_map, threshold: float):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._terrain = terrain_map
        self.threshold = threshold
        self._plant_state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._cop = self.DeclareVectorInputPort("center_of_pressure", 4)
        self.DeclareVectorOutputPort("estimate", 12, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        plant, ctx = self._plant, self._plant_context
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
