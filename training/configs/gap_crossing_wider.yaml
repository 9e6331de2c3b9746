# gap_omega_wider (training/runs/INDEX.md, docs/journal/training-sessions.md sessions 15-16):
# gap_crossing_warm.yaml with its width curriculum carried past the paper's training widths
# U[0.14, 0.20] m (Methods, "Gap crossing") towards the 0.30 m of its hardware course (Results,
# "Hardware experiments"): a trot that crosses 20 cm gaps by direct registering is viable there,
# so wider gaps are where a gait change could pay.  Everything else as gap_crossing_warm.yaml.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../../models/policies/flat_trot
total_timesteps: 10000000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
curriculum:
  # The paper's training widths (level 3), then on towards its hardware course's 0.30 m.
  gap_widths: [[0.04, 0.08], [0.08, 0.12], [0.11, 0.16], [0.14, 0.20],
               [0.14, 0.24], [0.14, 0.27], [0.14, 0.30]]
  promote_at: 0.6
  window: 100
run_up_restarts:
  probability: 0.5
  save_x: [1.0, 3.4]
  capacity: 32
  confirm_steps: 20
ppo:
  ent_coef: 0.0
  # The first 1.58M samples ran at Table S.1's learning rate 1e-4 and KL target 0.01: every
  # update stopped inside its first epoch (the warm network with a std of 0.3 passes 1.5 x the KL
  # target within a few minibatches), and the deterministic policy crossed no more gaps than the
  # untrained transplant.  From 1.58M on, the shipped gap policy's later settings: all 10 epochs run.
  learning_rate: 3.0e-5
  target_kl: 0.03
