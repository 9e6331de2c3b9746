# Blind walk on flat terrain (paper Methods "Normal Gait on Flat Terrain"): walk coupling,
# a = [mu, omega] with omega in [0, f(v_des)] (23 -> 60 rad/s over v_des in [0.3, 1.0] m/s),
# reward r1, blind observation.  PPO: Table S.1.  (Equivalent to gym.make(..., gait="walk").)
env_id: dt_drake/FlatTerrain-v0
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.cpg.gait=walk
  - action.omega_range=[0.0, 60.0]
  - action.omega_max_schedule=[23.0, 60.0]
  - episode.v_des_range=[0.3, 1.0]
total_timesteps: 35000000
n_envs: 4
seed: 0
checkpoint_every: 100000
