"""ContactSensor: per-foot normal force and contact flag from the plant's contact results."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem

from dt_drake.core import a1
from dt_drake.systems.packed_outputs import PackedOutputs


class ContactSensor(PackedOutputs):
    """Normal contact forces of the four feet (and of the trunk) from point contact results.

    @system
    name: ContactSensor
    input_ports:
    - contact_results (abstract ContactResults)
    output_ports:
    - contact_forces (4): normal force on each foot, N (FR, FL, RR, RL)
    - foot_contact (4): 1 where the force exceeds a1.CONTACT_THRESHOLD (1 N)
    - trunk_contact_force (1): normal force on the trunk, N (a fall on the body)
    - center_of_pressure (4): x, y, z of the force-weighted mean contact point of the loaded feet
      (world), then their total normal force (0 when airborne: the point is then meaningless)
    @endsystem

    All outputs are slices of one pass over the contact results (`normal_forces`, then
    `readings`), made only when a port is pulled (e.g. at the 100 Hz policy or log rate).

    `models` (the batched engine: N A1 model instances in one plant) sizes every port by N, the
    robots one after the other (contact_forces 4 N, foot_contact 4 N, trunk_contact_force N,
    center_of_pressure 4 N), from the same single pass over the plant's contact results.
    """

    def __init__(self, plant, threshold: float = a1.CONTACT_THRESHOLD, models=None):
        calc = _ContactReadings(plant, threshold, models)
        n = calc.num_robots
        slices = {"contact_forces": slice(0, 4 * n), "foot_contact": slice(4 * n, 8 * n),
                  "trunk_contact_force": slice(8 * n, 9 * n),
                  "center_of_pressure": slice(9 * n, 13 * n)}
        super().__init__(calc, "readings", slices, list(slices))


class _ContactReadings(LeafSystem):
    """The packed `readings` (13) of `ContactSensor`."""

    def __init__(self, plant, threshold: float, models=None):
        super().__init__()
        self.threshold = threshold
        self.num_robots = 1 if models is None else len(models)
        # Body -> slot: robot k's feet are 5 k .. 5 k + 3, its trunk 5 k + 4.
        self._body_to_slot = {}
        for k, model in enumerate([None] if models is None else models):
            for i, name in enumerate((*a1.FOOT_NAMES, a1.BASE_LINK)):
                body = plant.GetBodyByName(name) if model is None \
                    else plant.GetBodyByName(name, model)
                self._body_to_slot[body.index()] = 5 * k + i
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort(
            "readings", 13 * self.num_robots, self._calc_readings,
            prerequisites_of_calc={self.input_port_ticket(self._results.get_index())})

    def _calc_readings(self, context, output):
        forces, moments = normal_forces(self._results.Eval(context), self._body_to_slot,
                                        5 * self.num_robots)
        if self.num_robots == 1:
            output.SetFromVector(readings(forces, moments, self.threshold))
            return
        per_robot = [readings(forces[5 * k:5 * k + 5], moments[5 * k:5 * k + 4],
                              self.threshold) for k in range(self.num_robots)]
        # Port-major: every robot's foot forces, then every robot's flags, and so on.
        output.SetFromVector([v for part in (slice(0, 4), slice(4, 8), slice(8, 9),
                                             slice(9, 13)) for r in per_robot for v in r[part]])


def readings(forces, moments, threshold: float = a1.CONTACT_THRESHOLD) -> list:
    """The sensor's 13 outputs from `normal_forces`' per-slot sums (plain floats): the four foot
    forces, their contact flags, the trunk force, and the centre of pressure of the loaded feet
    (x, y, z, then their total force; zeros when airborne)."""
    flags, total, mx, my, mz = [], 0.0, 0.0, 0.0, 0.0
    for f, m in zip(forces[:4], moments):
        loaded = f > threshold
        flags.append(1.0 if loaded else 0.0)
        if loaded:
            total += f
            mx, my, mz = mx + m[0], my + m[1], mz + m[2]
    cop = [mx / total, my / total, mz / total] if total > 0.0 else [0.0, 0.0, 0.0]
    return forces[:4] + flags + [forces[4]] + cop + [total]


def normal_forces(results: ContactResults, body_to_slot: dict, slots: int = 5):
    """(forces [slots], moments [slots][3]): per slot, the sum of |f . n| over the point contacts
    touching a body in `body_to_slot`, and the sum of |f . n| times the contact point (world).

    Plain floats: a handful of contacts per robot, read at the policy rate."""
    forces, moments = [0.0] * slots, [[0.0, 0.0, 0.0] for _ in range(slots)]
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
