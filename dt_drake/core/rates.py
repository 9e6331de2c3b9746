"""The study's clocks, one place: physics, oscillators and supraspinal drive
(paper Supplementary S.1).

The paper steps physics, the oscillators and the joint PD at 1 kHz and the policy at 100 Hz.  Here
the physics step is a setting (training runs coarser, `docs/training.md`); the oscillators always
advance in 1 ms sub-steps, so their trajectory does not depend on the physics step, and the drive
always acts every 10 ms.
"""

from __future__ import annotations

PHYSICS_DT = 1e-3  # the paper's physics and PD step, the default of every scenario
CPG_DT = 1e-3  # oscillator integration sub-step, whatever the physics step
CONTROL_DT = 0.01  # supraspinal drive (policy) period, 100 Hz

_TOL = 1e-9


def divides(step: float, period: float) -> bool:
    """True when `period` is a whole number (>= 1) of `step`s."""
    n = round(period / step)
    return n >= 1 and abs(n * step - period) <= _TOL * period


def steps_per_control(time_step: float) -> int:
    """Physics steps per control period (the physics step must divide it)."""
    if not divides(time_step, CONTROL_DT):
        raise ValueError(f"physics step {time_step} s does not divide the {CONTROL_DT} s control "
                         "period (e.g. 0.001, 0.002, 0.0025, 0.005)")
    return round(CONTROL_DT / time_step)
