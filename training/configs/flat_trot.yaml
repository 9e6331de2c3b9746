# Blind trot on flat terrain (paper Methods "Normal Gait on Flat Terrain"): trot coupling,
# a = [mu, omega] with omega in [0, f(v_des)] (30 -> 70 rad/s over v_des in [0.9, 2.1] m/s),
# reward r1 (Supplementary S.2), blind observation.  PPO: Table S.1.
#
# Physics at 2.5 ms (4 steps per 10 ms control step) instead of the paper's 1 ms, where every
# evaluation runs.  Measured (docs/training.md): a trot trained at 5 ms keeps its speed at 1 ms
# for v_des up to 1.2 m/s but loses a third of it at 1.5-2.1 m/s, so 5 ms does not transfer.
env_id: dt_drake/FlatTerrain-v0
env_overrides:
  - scenario.plant_config.time_step=0.0025
total_timesteps: 35000000
# The batched engine (docs/training.md): the n_envs robots in one plant per process, split as
# evenly as they go over one process per core (robots_per_worker 0: two plants of 16 on a 2-core
# host, the measured best end to end; --n-envs 1 runs one robot in one process).  PPO's batch
# stays Table S.1's 4096 = 32 robots x 128 steps.  engine: single runs one Diagram per env.
engine: batched
n_envs: 32
seed: 0
checkpoint_every: 100000
