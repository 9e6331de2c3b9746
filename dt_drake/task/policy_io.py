"""PolicyIO: what a trained policy sees and what its action drives, for one robot (the math; no
Drake).  The gym env (dt_drake.envs.locomotion_env) and the Diagram's PolicySystem
(dt_drake.systems.policy_system) both go through it, so a policy acts the same in either:

    io = PolicyIO(env_config, port_sizes)   # observation groups, action map, sizes
    io.command(v_des)                       # the commanded speed and its omega bound f(v_des)
    obs = io.observe(signals, previous)     # the observation of one control step's port values
    a, nonfinite = io.sanitize(action)      # clipped to the action box, non-finite -> 0
    mu, omega, x_offset = io.drive(a)       # the CPG's drive (paper Methods "Action Space")

Observation noise (a training randomisation) is the env's own, added on top of `observe`.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from dt_drake.task import observations
from dt_drake.task.actions import ActionMap
from dt_drake.task.config import omega_upper_bound


class PolicyIO:
    """One env config's observation and action chain.  `port_sizes`: sizes of the ports whose
    size the config does not fix (the lidar / height-scan features; `observations._size`)."""

    def __init__(self, env_config, port_sizes: Mapping[str, int] | None = None):
        self.config = env_config
        self.groups = observations.resolve_groups(env_config.observation.groups)
        self.actions = ActionMap(env_config.action)
        self.action_size = n_a = self.actions.size
        sizes = dict(port_sizes or {})
        self.observation_size = observations.observation_size(self.groups, n_a, sizes)
        self.slices = observations.group_slices(self.groups, n_a, sizes)
        self.port_names = observations.required_ports(self.groups)
        self.v_des = float(env_config.episode.v_des_range[0])
        self.command(self.v_des)

    def command(self, v_des: float) -> None:
        """Command speed `v_des` (m/s): the observation's v_des and the omega bound f(v_des)
        (Methods "Normal Gait on Flat Terrain"; omega_range[1] without a schedule)."""
        self.v_des = float(v_des)
        self.actions.set_omega_max(omega_upper_bound(self.config.action, self.v_des,
                                                     self.config.episode.v_des_range))

    def observe(self, signals: Mapping[str, np.ndarray], previous_action) -> np.ndarray:
        """The observation (float32) of one control step's port values and the last action."""
        return observations.assemble_observation(self.groups, signals, previous_action,
                                                 self.v_des)

    def sanitize(self, action) -> tuple[np.ndarray, bool]:
        """(the action as floats clipped to the action box, whether non-finite entries were
        replaced by 0, mid-range)."""
        return self.actions.sanitize(action)

    def drive(self, action) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(mu, omega, x_offset), each (4,), of a sanitised action under the current bound."""
        return self.actions.drive(action)

    def act(self, action) -> tuple[np.ndarray, bool, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(sanitised action, whether it had non-finite entries, its drive): sanitize then
        drive, for a caller that applies the action at once (no latency queue)."""
        a, nonfinite = self.sanitize(action)
        return a, nonfinite, self.drive(a)
