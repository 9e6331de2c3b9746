env_id: dt_drake/FlatTerrain-v0
env_config: ''
env_overrides: [scenario.plant_config.time_step=0.0025]
total_timesteps: 800000
n_envs: 4
seed: 0
checkpoint_every: 100000
normalize_observations: true
run_root: runs
run_name: flat_trot
ppo:
  batch_size: 4096
  minibatch_size: 128
  n_epochs: 10
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.01
  gamma: 0.99
  gae_lambda: 0.95
  target_kl: 0.01
  hidden_layers: [256, 256]
  activation: tanh
curriculum:
  gap_widths: []
  promote_at: 0.75
  window: 100
