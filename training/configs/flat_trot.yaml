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
# Four workers on two cores keep both cores stepping physics while the others wait on the learner.
n_envs: 4
seed: 0
checkpoint_every: 100000
