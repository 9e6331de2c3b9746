"""Gymnasium environments of dt_drake; importing this module registers the ids.

    dt_drake/GapCrossing-v0   a = [mu, omega, x_off] in R^12, gaps terrain
                              (dt_drake.task.config.EnvConfig)
    dt_drake/FlatTerrain-v0   a = [mu, omega] in R^8, flat terrain, trot (FlatTerrainEnvConfig) or
                              gait="walk" (FlatWalkEnvConfig)

    gym.make(id, config="env.yaml", overrides=["reward.weights.power=-0.001"],
             episode__duration=5.0)

See dt_drake.envs.locomotion_env for the step / reset / episode semantics,
dt_drake.task.observations for the observation groups and dt_drake.task.rewards for the reward
terms (the task's math lives in dt_drake.task, below the simulator, so the Diagram's
PolicySystem shares it).
"""

from __future__ import annotations

import gymnasium

from dt_drake.task.config import ENV_IDS, FLAT_TERRAIN_ID, GAP_CROSSING_ID

_ENTRY_POINTS = {
    GAP_CROSSING_ID: "dt_drake.envs.locomotion_env:GapCrossingEnv",
    FLAT_TERRAIN_ID: "dt_drake.envs.locomotion_env:FlatTerrainEnv",
}


def register_envs() -> None:
    """Register the ids (idempotent).  No TimeLimit wrapper: the env truncates itself."""
    for env_id, entry_point in _ENTRY_POINTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


register_envs()

from dt_drake.task.observations import (assemble_observation, observation_size,  # noqa: E402
                                        required_ports, resolve_groups)

__all__ = ["GAP_CROSSING_ID", "FLAT_TERRAIN_ID", "ENV_IDS", "register_envs", "assemble_observation",
           "observation_size", "required_ports", "resolve_groups"]
