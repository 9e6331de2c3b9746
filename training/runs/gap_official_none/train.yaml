env_id: dt_drake/GapCrossing-v0
env_config: ../../configs/observation_cases/01_all_feet_distances.yaml
env_overrides: [scenario.plant_config.time_step=0.0025, scenario.cpg.amplitude_target=sqrt_mu,
  'scenario.terrain.widths=[0.30, 0.30, 0.30, 0.40, 0.40, 0.40]', 'scenario.terrain.platform_lengths=[0.10,
    0.10, 0.10, 0.15, 0.15]', scenario.terrain.num_series=5, scenario.terrain.series_spacing=3.30,
  scenario.terrain.landing_length=3.30, scenario.terrain.run_up=2.787, scenario.terrain.start_x=-0.51,
  scenario.terrain.depth=0.7, scenario.terrain.lateral_width=3.0, action.scale=0.25,
  'action.mu_range=[1.0, 16.0]', 'action.omega_range=[-5.0, 40.0]', 'action.x_offset_range=[-0.07,
    0.07]', reward.weights.forward_progress=8.00723, reward.weights.gravity_xy=-0.2,
  reward.weights.gravity_z=-0.30003, reward.weights.power=-0.0001, reward.weights.peak_contact_force=-0.001,
  reward.weights.base_velocity_tracking=0.0001, reward.weights.base_orientation=0.0,
  reward.v_max=1.2, reward.overspeed_slope=0.13, reward.power_mode=abs_power, reward.contact_force_threshold=180.0,
  episode.duration=20.0, episode.fall_height=0.19, episode.trunk_contact_threshold=1.0,
  'episode.v_des_range=[1.0, 1.243]', 'randomisation.friction=[0.2, 1.5]', 'randomisation.added_base_mass=[-1.0,
    6.0]', episode.terrain_pool=1, episode.terrain_cache_size=1]
total_timesteps: 35000000
n_envs: 32
vec_env: shared_memory
processes: 0
engine: batched
robots_per_worker: 16
lanes_per_level: 16
update_threads: 1
seed: 0
checkpoint_every: 100000
checkpoint_minutes: 10.0
keep_every: 5000000
normalize_observations: true
run_root: training/runs
run_name: gap_official_none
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
