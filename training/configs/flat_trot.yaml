# Blind trot on flat terrain (paper Methods "Normal Gait on Flat Terrain"): trot coupling,
# a = [mu, omega] with omega in [0, f(v_des)] (30 -> 70 rad/s over v_des in [0.9, 2.1] m/s),
# reward r1 (Supplementary S.2), blind observation.  PPO: Table S.1.
env_id: dt_drake/FlatTerrain-v0
total_timesteps: 35000000
n_envs: 2
seed: 0
checkpoint_every: 100000
