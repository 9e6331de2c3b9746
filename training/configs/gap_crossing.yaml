# Gap crossing (paper Methods "Training ... Gap Crossing"): no oscillator coupling,
# a = [mu, omega, x_off], reward r2 with case 19's weights (viability high, CoT low, peak force
# low: the env's default), observation = blind + distances of all feet to the next gap (Fig. 5
# case 1), 4 gaps of U[0.14, 0.20] m.  PPO hyper-parameters: Supplementary Table S.1 (defaults).
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
total_timesteps: 35000000
n_envs: 2
seed: 0
checkpoint_every: 100000
