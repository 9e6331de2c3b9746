# Blind trot on flat terrain (paper Methods "Normal Gait on Flat Terrain"): trot coupling,
# a = [mu, omega] with omega in [0, f(v_des)] (30 -> 70 rad/s over v_des in [0.9, 2.1] m/s),
# reward r1 (Supplementary S.2), blind observation.  PPO: Table S.1.
#
# Physics at 5 ms (2 steps per 10 ms control step; SAP with the plant's PD is stable there): on
# flat ground a policy trained at 5 ms keeps its gait at 1 ms, where every evaluation runs
# (docs/training.md).
env_id: dt_drake/FlatTerrain-v0
env_overrides:
  - scenario.plant_config.time_step=0.005
total_timesteps: 35000000
# Four workers on two cores keep both cores stepping physics while the others wait on the learner.
n_envs: 4
seed: 0
checkpoint_every: 100000
