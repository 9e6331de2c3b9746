env_id: dt_drake/GapCrossing-v0
env_config: ../../configs/observation_cases/01_all_feet_distances.yaml
env_overrides: [scenario.plant_config.time_step=0.0025, scenario.cpg.gait=trot, scenario.terrain.num_gaps=8,
  'randomisation.friction=[0.5, 0.5]', episode.terrain_pool=100, episode.terrain_cache_size=100]
total_timesteps: 5000000
n_envs: 32
vec_env: shared_memory
processes: 0
engine: batched
robots_per_worker: 16
lanes_per_level: 0
update_threads: 1
seed: 0
checkpoint_every: 100000
checkpoint_minutes: 10.0
normalize_observations: true
run_root: training/runs
run_name: gap_premise_trot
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
start_x_range: []
run_up_restarts:
  probability: 0.0
  save_x: []
  capacity: 32
  confirm_steps: 0
random_phase_share: 0.0
coupling_assist:
  gait: ''
  strength: [1.0, 0.0]
  until: 0
worker_time_steps: []
warm_start: ''
