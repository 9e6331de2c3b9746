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
# The batched engine (docs/training.md): the n_envs robots in one plant per process, split as
# evenly as they go over one process per core (robots_per_worker 0: two plants of 16 on a 2-core
# host, the measured best end to end; --n-envs 1 runs one robot in one process).  PPO's batch
# stays Table S.1's 4096 = 32 robots x 128 steps.  engine: single runs one Diagram per env.
engine: batched
n_envs: 32
seed: 0
checkpoint_every: 100000
