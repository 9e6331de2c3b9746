env_id: dt_drake/GapCrossing-v0
env_config: ../../configs/observation_cases/01_all_feet_distances.yaml
env_overrides: [scenario.plant_config.time_step=0.0025, scenario.terrain.run_up=3.0,
  scenario.terrain.num_gaps=8, scenario.terrain.lateral_width=10, episode.terrain_pool=100,
  episode.terrain_cache_size=100]
total_timesteps: 1800000
n_envs: 8
vec_env: shared_memory
processes: 0
update_threads: 1
seed: 0
checkpoint_every: 100000
normalize_observations: true
run_root: runs
run_name: gap_trot_mixed
ppo:
  batch_size: 4096
  minibatch_size: 128
  n_epochs: 10
  learning_rate: 3.0e-05
  clip_range: 0.2
  ent_coef: 0.0
  gamma: 0.99
  gae_lambda: 0.95
  target_kl: 0.03
  hidden_layers: [256, 256]
  activation: tanh
curriculum:
  gap_widths: []
  promote_at: 0.75
  window: 100
start_x_range: [0.0, 1.5]
run_up_restarts:
  probability: 0.5
  save_x: [2.0, 4.9]
  capacity: 32
  confirm_steps: 20
random_phase_share: 0.0
coupling_assist:
  gait: ''
  strength: [1.0, 0.0]
  until: 0
worker_time_steps: [0.001, 0.0025]
warm_start: ../gap_trot_pronk
