"""PolicyIO (dt_drake.task.policy_io): the one observation and action chain of the gym env and the
Diagram's PolicySystem, checked on its own numbers."""

import numpy as np
import pytest

from dt_drake.task import observations as om
from dt_drake.task.config import EnvConfig, FlatTerrainEnvConfig
from dt_drake.task.policy_io import PolicyIO
from tests.envs.test_observations import crafted_signals


def test_flat_trot_bound_follows_the_commanded_speed():
    io = PolicyIO(FlatTerrainEnvConfig())
    # Blind (66 = 58 + 8 previous actions), a = [mu, omega] in R^8, from the robot's state,
    # its contact forces and the oscillators.
    assert (io.observation_size, io.action_size) == (66, 8)
    assert io.port_names == ("contact_forces", "cpg_state", "robot_state")
    # f(v_des): omega_max 30 -> 70 rad/s over v_des in [0.9, 2.1] m/s; 50 at 1.5 m/s.
    assert (io.v_des, io.actions.omega_max) == (0.9, 30.0)
    io.command(1.5)
    assert (io.v_des, io.actions.omega_max) == (1.5, 50.0)
    mu, omega, x_off = io.drive(np.zeros(8))  # mid-range: mu in [0.5, 4], omega in [0, 50]
    np.testing.assert_array_equal(mu, [2.25] * 4)
    np.testing.assert_array_equal(omega, [25.0] * 4)
    np.testing.assert_array_equal(x_off, [0.0] * 4)  # flat terrain: no x offset in the action


def test_act_sanitises_then_drives():
    io = PolicyIO(FlatTerrainEnvConfig())
    io.command(2.1)
    a, nonfinite, (mu, omega, _) = io.act([np.nan, -3.0, 0.0, 1.0, 0.5, 2.0, -1.0, 0.0])
    assert nonfinite  # NaN -> 0 (mid-range), the rest clipped to [-1, 1]
    np.testing.assert_array_equal(a, [0.0, -1.0, 0.0, 1.0, 0.5, 1.0, -1.0, 0.0])
    np.testing.assert_allclose(mu, [2.25, 0.5, 2.25, 4.0])
    np.testing.assert_allclose(omega, [52.5, 70.0, 0.0, 35.0])
    with pytest.raises(ValueError, match="expected 8 values"):
        io.act(np.zeros(12))


def test_gap_crossing_observation_is_the_assembled_one():
    cfg = EnvConfig()
    io = PolicyIO(cfg)
    assert (io.observation_size, io.action_size) == (78, 12)
    assert io.port_names[-1] == "robot_state" and "feet_gap_distances" in io.port_names
    assert io.actions.omega_max == cfg.action.omega_range[1]  # no schedule: the range's top
    io.command(1.0)
    previous = np.linspace(-1, 1, 12)
    obs = io.observe(crafted_signals(), previous)
    groups = om.resolve_groups(cfg.observation.groups)
    np.testing.assert_array_equal(obs, om.assemble_observation(groups, crafted_signals(),
                                                               previous, 1.0))
    assert obs.dtype == np.float32 and obs.shape == (78,)
    assert obs[io.slices["v_des"]][0] == 1.0
    np.testing.assert_allclose(obs[io.slices["previous_action"]], previous, atol=1e-7)
