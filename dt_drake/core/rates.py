"""The study's clocks, one place: physics, oscillators and supraspinal drive
(paper Supplementary S.1).

The paper steps physics, the oscillators and the joint PD at 1 kHz and the policy at 100 Hz.  Here
the physics step is a setting (training runs coarser, `docs/training.md`); the oscillators always
advance in 1 ms sub-steps, so their trajectory does not depend on the physics step, and the drive
always acts every 10 ms.  So a physics step must divide the control period, and the sub-step
the drive period: `check_physics_step` and `steps_per_period`, the one statement of that rule.
"""

from __future__ import annotations

from dt_drake.core.config import ConfigError

PHYSICS_DT = 1e-3  # the paper's physics and PD step, the default of every scenario
CPG_DT = 1e-3  # oscillator integration sub-step, whatever the physics step
CONTROL_DT = 0.01  # supraspinal drive (policy) period, 100 Hz

_TOL = 1e-9


def steps_per_period(step, period: float, key: str, what: str = "period", hint: str = "") -> int:
    """The whole number (>= 1) of `step`s in `period`; ConfigError naming `key` when `step` is
    not a positive number dividing it.  The one place the "a step divides its period" rule is
    written: the physics step and the control period (`check_physics_step`), the oscillators'
    sub-step and the drive period, the physics step and the drive period of the held pattern
    formation."""
    ok = isinstance(step, (int, float)) and not isinstance(step, bool) and step > 0
    n = round(period / step) if ok else 0
    if not (n >= 1 and abs(n * step - period) <= _TOL * period):
        raise ConfigError(f"{key}: must divide the {period} s {what}{hint}, got {step!r}")
    return n


def check_physics_step(time_step, key: str = "plant_config.time_step") -> int:
    """Physics steps per control period: the physics step must divide the 10 ms control period
    (the drive is held over whole physics steps); ConfigError naming `key` otherwise."""
    return steps_per_period(time_step, CONTROL_DT, key, "control period",
                            " (e.g. 0.001, 0.002, 0.0025, 0.005)")
