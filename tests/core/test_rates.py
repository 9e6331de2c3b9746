"""The step rule, stated once (dt_drake.core.rates): a physics step divides the 10 ms control
period, the oscillators' sub-step the drive period."""

import pytest

from dt_drake.core.config import ConfigError
from dt_drake.core.rates import CONTROL_DT, CPG_DT, check_physics_step, steps_per_period


@pytest.mark.parametrize("h, steps", [(0.001, 10), (0.002, 5), (0.0025, 4), (0.005, 2),
                                      (0.01, 1)])
def test_a_step_dividing_the_control_period_gives_its_steps(h, steps):
    assert check_physics_step(h) == steps


@pytest.mark.parametrize("h", [0.003, 0.0, -0.001, 0.02, 0.011, True, "0.001"])
def test_any_other_step_is_refused_naming_the_key(h):
    with pytest.raises(ConfigError, match=r"^worker_time_steps\[1\]: must divide the 0.01 s "
                                          r"control period \(e.g. 0.001, .*\), got "):
        check_physics_step(h, "worker_time_steps[1]")


def test_the_default_key_is_the_scenarios():
    with pytest.raises(ConfigError, match="^plant_config.time_step: must divide the 0.01 s"):
        check_physics_step(0.003)


def test_the_sub_step_rule_is_the_same_rule_on_another_period():
    assert steps_per_period(CPG_DT, CONTROL_DT, "k") == 10
    assert steps_per_period(0.0005, 0.015, "k") == 30
    with pytest.raises(ConfigError, match=r"^time_step: must divide the 0.015 s drive period, "
                                          r"got 0.004$"):
        steps_per_period(0.004, 0.015, "time_step", "drive period")
