"""DcmEstimator: LIPM divergent component of motion, CoP and DCM offset (paper Supplementary S.3)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from dt_drake import lipm
from dt_drake.systems.contact_sensor import CONTACT_THRESHOLD


class DcmEstimator(LeafSystem):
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
    pulled; all outputs share one cached evaluation.
    """

    def __init__(self, plant, terrain_map, threshold: float = CONTACT_THRESHOLD):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._terrain = terrain_map
        self.threshold = threshold
        self._plant_state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._cop = self.DeclareVectorInputPort("center_of_pressure", 4)
        self._cache = self.DeclareCacheEntry(
            "dcm", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(12)), calc=self._calc),
            {self.all_input_ports_ticket()})
        ticket = {self._cache.ticket()}
        for name, part in (("com", slice(0, 6)), ("dcm", slice(6, 8)), ("cop", slice(8, 10)),
                           ("dcm_offset", slice(10, 12))):
            self.DeclareVectorOutputPort(
                name, part.stop - part.start,
                lambda c, o, part=part: o.SetFromVector(self._cache.Eval(c)[part]),
                prerequisites_of_calc=ticket)

    def _calc(self, context, value):
        plant, ctx = self._plant, self._plant_context
        plant.SetPositionsAndVelocities(ctx, self._plant_state.Eval(context))
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        com_vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx)
        cop = self._cop.Eval(context)
        airborne = cop[3] <= self.threshold
        ground = float(self._terrain.height_at(np.array([com[0]]), np.array([com[1]]))[0]) \
            if airborne else 0.0
        xi, cop, offset = lipm.dcm_state(com, com_vel, None if airborne else cop[:3], ground)
        value.set_value(np.concatenate([com, com_vel, xi, cop, offset]))
