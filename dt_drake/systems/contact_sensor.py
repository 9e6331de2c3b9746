"""ContactSensor: per-foot normal force and contact flag from the plant's contact results."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem, ValueProducer

from dt_drake import a1

CONTACT_THRESHOLD = 1.0  # N; a foot is in contact above this (official code: force > 1 N)


class ContactSensor(LeafSystem):
    """Normal contact forces of the four feet (and of the trunk) from point contact results.

    @system
    name: ContactSensor
    input_ports:
    - contact_results (abstract ContactResults)
    output_ports:
    - contact_forces (4): normal force on each foot, N (FR, FL, RR, RL)
    - foot_contact (4): 1 where the force exceeds 1 N
    - trunk_contact_force (1): normal force on the trunk, N (a fall on the body)
    - center_of_pressure (4): x, y, z of the force-weighted mean contact point of the loaded feet
      (world), then their total normal force (0 when airborne: the point is then meaningless)
    @endsystem

    All outputs share one pass over the contact results, made only when a port is pulled (e.g.
    at the 100 Hz policy or log rate).
    """

    def __init__(self, plant, threshold: float = CONTACT_THRESHOLD):
        super().__init__()
        self.threshold = threshold
        self._body_to_slot = {plant.GetBodyByName(name).index(): i
                              for i, name in enumerate(a1.FOOT_NAMES)}
        self._body_to_slot[plant.GetBodyByName(a1.BASE_LINK).index()] = 4
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        inputs = {self.input_port_ticket(self._results.get_index())}
        self._forces = self.DeclareCacheEntry(
            "normal forces (5) and centre of pressure (4)",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(9)), calc=self._calc_forces),
            inputs)
        ticket = {self._forces.ticket()}
        self.DeclareVectorOutputPort(
            "contact_forces", 4, lambda c, o: o.SetFromVector(self._get(c)[:4]),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "foot_contact", 4,
            lambda c, o: o.SetFromVector((self._get(c)[:4] > self.threshold).astype(float)),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "trunk_contact_force", 1, lambda c, o: o.SetFromVector(self._get(c)[4:5]),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "center_of_pressure", 4, lambda c, o: o.SetFromVector(self._get(c)[5:9]),
            prerequisites_of_calc=ticket)

    def _get(self, context) -> np.ndarray:
        return self._forces.Eval(context)

    def _calc_forces(self, context, value):
        forces, moments = normal_forces(self._results.Eval(context), self._body_to_slot)
        loaded = [i for i in range(4) if forces[i] > self.threshold]
        total = sum(forces[i] for i in loaded)
        cop = [sum(moments[i][k] for i in loaded) / total if total > 0.0 else 0.0
               for k in range(3)]
        value.set_value(np.array(forces + cop + [total]))


def normal_forces(results: ContactResults, body_to_slot: dict):
    """(forces [5], moments [5][3]): per slot, the sum of |f . n| over the point contacts touching
    a body in `body_to_slot`, and the sum of |f . n| times the contact point (world).

    Plain floats: a handful of contacts, read at the policy rate."""
    forces, moments = [0.0] * 5, [[0.0, 0.0, 0.0] for _ in range(5)]
    for k in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(k)
        slot = body_to_slot.get(info.bodyA_index())
        if slot is None:
            slot = body_to_slot.get(info.bodyB_index())
            if slot is None:
                continue
        fx, fy, fz = info.contact_force().tolist()
        nx, ny, nz = info.point_pair().nhat_BA_W.tolist()
        magnitude = abs(fx * nx + fy * ny + fz * nz)
        px, py, pz = info.contact_point().tolist()
        forces[slot] += magnitude
        m = moments[slot]
        m[0] += magnitude * px
        m[1] += magnitude * py
        m[2] += magnitude * pz
    return forces, moments
