"""DriveSchedule: the open-loop drive of a scenario with a `schedule:`, its values changed at set
times or base positions (a gait transition scripted; dt_drake.core.config.ScheduledChange)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dt_drake.core import cpg, gaits, rates, robot_state
from dt_drake.core.config import PatternConfig

# The blended values: mu, omega_swing, omega_stance, x_offset (4 each), then the pattern's
# step_length, height, ground_clearance, ground_penetration.
PATTERN_KEYS = ("step_length", "height", "ground_clearance", "ground_penetration")
SIZE = 20
# The `schedule` output, logged: changes made so far, the time of the last one (s, -1 before
# any), its ramp's progress in [0, 1], the coupling in effect (gait index in gaits.GAITS,
# strength), and the pattern's four values in effect.
OUTPUT_SIZE = 9


# ------------------------------------------------------------------------------ plain numpy math


def values_of(drive, pattern) -> np.ndarray:
    """The blended vector (SIZE) of a DriveConfig and a PatternConfig."""
    return np.concatenate([drive.mu, drive.omega_swing, drive.omega_stance, drive.x_offset,
                           [getattr(pattern, k) for k in PATTERN_KEYS]]).astype(float)


def targets(scenario) -> list[tuple[np.ndarray, tuple[str, float]]]:
    """(values, (gait, coupling strength)) before any change, then after each of
    `scenario.schedule`'s changes in turn (each keeps what it does not name)."""
    c, d, p = scenario.cpg, scenario.drive, scenario.pattern
    out = [(values_of(d, p), (c.gait, c.coupling_strength))]
    for change in scenario.schedule:
        c, d, p = change.applied(c, d, p)
        out.append((values_of(d, p), (c.gait, c.coupling_strength)))
    return out


def ramp_progress(t: float, start: float, ramp: float) -> float:
    """How far a ramp of `ramp` s begun at `start` is at `t`: 0 to 1 (1 at once for no ramp)."""
    return 1.0 if ramp <= 0 else min(max((t - start) / ramp, 0.0), 1.0)


def coupling_at(before: tuple[str, float], after: tuple[str, float], s: float):
    """The coupling (gait, w) a fraction `s` of the way from `before` to `after`: w blended
    linearly for one gait; for a new gait the old one's w falls to 0 over the first half of the
    ramp and the new one's rises from 0 over the second (one gait's phase biases at a time)."""
    (gait_a, w_a), (gait_b, w_b) = before, after
    if s >= 1.0:
        return after
    if gait_a == gait_b:
        return gait_b, w_a + s * (w_b - w_a)
    return (gait_a, w_a * (1.0 - 2.0 * s)) if s < 0.5 else (gait_b, w_b * (2.0 * s - 1.0))


def is_due(change, t: float, base_x: float) -> bool:
    """Whether a change is due at time `t` with the base at `base_x`."""
    return t >= change.time - 1e-9 if change.time is not None else base_x >= change.x


# ------------------------------------------------------------------------------------ the system


class DriveSchedule(LeafSystem):
    """The open-loop drive (as OpenLoopDrive: omega switches between a swing and a stance value by
    phase) whose values, the oscillators' coupling and the pattern formation's follow a schedule.

    @system
    name: DriveSchedule
    input_ports:
    - cpg_state (16)
    - robot_state (37): for changes due at a base x
    output_ports:
    - mu (4)
    - omega (4)
    - x_offset (4)
    - omega_swing (4)
    - omega_stance (4)
    - schedule (9): changes made, time of the last (-1: none), its ramp's progress, the
      coupling's gait (index in gaits.GAITS) and strength, the pattern's step length, height,
      clearance and penetration in effect
    @endsystem

    Every drive period (`rates.CONTROL_DT`, from t = 0) an unrestricted update makes the next
    change once it is due and moves the blend on.  Drake applies it before the same tick's
    discrete updates (as PolicySystem's), so the oscillators and the pattern formation take the
    new values from that tick on and the drive holds until the next: the held-drive mode and
    the per-tick Diagram run the same (tests/diagrams/test_locomotion.py).  The coupling and the pattern
    are not inputs of those systems: the update sets them on them (`OscillatorNetwork.
    set_coupling`, `PatternFormation.config`) when they change, from this system's state alone,
    and an initialisation event puts the scenario's own back at the start of every simulation.
    """

    def __init__(self, scenario, oscillators, pattern):
        super().__init__()
        self.changes = list(scenario.schedule)
        self.targets = targets(scenario)
        self._oscillators, self._pattern = oscillators, pattern
        self._applied = None
        self._cpg = self.DeclareVectorInputPort("cpg_state", 16)
        self._robot = self.DeclareVectorInputPort("robot_state", robot_state.SIZE)
        # state: [changes made, time of the last, progress, values now (SIZE), values when the
        # last change began (SIZE), coupling then (gait index, strength)]
        self._initial = self._state(0, -1.0, 1.0, self.targets[0][0], self.targets[0][0],
                                    self.targets[0][1])
        self.DeclareDiscreteState(BasicVector(self._initial))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(rates.CONTROL_DT, 0.0, self._update)
        held = {self.xd_ticket()}
        for name, rows in (("mu", slice(0, 4)), ("omega_swing", slice(4, 8)),
                           ("omega_stance", slice(8, 12)), ("x_offset", slice(12, 16))):
            self.DeclareVectorOutputPort(
                name, 4, lambda c, o, r=rows: o.SetFromVector(self._now(c)[r]),
                prerequisites_of_calc=held)
        self.DeclareVectorOutputPort(
            "omega", 4, self._calc_omega,
            prerequisites_of_calc={self.xd_ticket(), self.input_port_ticket(self._cpg.get_index())})
        self.DeclareVectorOutputPort("schedule", OUTPUT_SIZE, self._calc_schedule,
                                     prerequisites_of_calc=held)

    @staticmethod
    def _state(made, time, progress, now, start, coupling) -> np.ndarray:
        return np.concatenate([[made, time, progress], now, start,
                               [gaits.GAITS.index(coupling[0]), coupling[1]]])

    @staticmethod
    def _now(context) -> np.ndarray:
        return context.get_discrete_state_vector().value()[3:3 + SIZE]

    def coupling(self, x: np.ndarray) -> tuple[str, float]:
        """The coupling in effect in state `x`."""
        made, progress = int(x[0]), float(x[2])
        start = (gaits.GAITS[int(x[3 + 2 * SIZE])], float(x[4 + 2 * SIZE]))
        return coupling_at(start, self.targets[made][1], progress)

    def _apply(self, x: np.ndarray) -> None:
        """Put the coupling and pattern of state `x` on the oscillators and pattern formation."""
        coupling = self.coupling(x)
        pattern = tuple(x[3 + 16:3 + SIZE])
        if self._applied == (coupling, pattern):
            return
        self._oscillators.set_coupling(*coupling)
        self._pattern.config = PatternConfig(**dict(zip(PATTERN_KEYS, pattern)))
        self._applied = (coupling, pattern)

    def _initialize(self, context, state):
        state.get_mutable_discrete_state().get_mutable_vector().SetFromVector(self._initial)
        self._applied = None
        self._apply(self._initial)

    def _update(self, context, state):
        x = context.get_discrete_state_vector().value().copy()
        made, t = int(x[0]), context.get_time()
        if made < len(self.changes) and is_due(
                self.changes[made], t, float(self._robot.Eval(context)[robot_state.POS][0])):
            start_coupling = self.coupling(x)
            now = x[3:3 + SIZE].copy()
            made += 1
            x = self._state(made, t, 0.0, now, now, start_coupling)
        if made:
            start = x[3 + SIZE:3 + 2 * SIZE]
            s = ramp_progress(t, x[1], self.changes[made - 1].ramp)
            x[2] = s
            x[3:3 + SIZE] = start + s * (self.targets[made][0] - start)
        state.get_mutable_discrete_state().get_mutable_vector().SetFromVector(x)
        self._apply(x)

    def _calc_omega(self, context, output):
        now = self._now(context)
        theta = self._cpg.Eval(context)[cpg.THETA].tolist()
        output.SetFromVector([swing if math.sin(th) > 0.0 else stance
                              for th, swing, stance in zip(theta, now[4:8], now[8:12])])

    def _calc_schedule(self, context, output):
        x = context.get_discrete_state_vector().value()
        gait, strength = self.coupling(x)
        output.SetFromVector(np.concatenate([x[:3], [gaits.GAITS.index(gait), strength],
                                             x[3 + 16:3 + SIZE]]))
