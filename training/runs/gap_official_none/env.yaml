scenario:
  duration: 10.0
  plant_config:
    time_step: 0.0025
    use_sampled_output_ports: true
    penetration_allowance: 0.001
    stiction_tolerance: 0.0001
    contact_model: point
    discrete_contact_approximation: sap
    sap_near_rigid_threshold: 1.0
    contact_surface_representation: polygon
    adjacent_bodies_collision_filters: true
  simulator_config:
    integration_scheme: runge_kutta3
    max_step_size: 0.1
    accuracy: 0.0001
    use_error_control: true
    start_time: 0.0
    target_realtime_rate: 0.0
    publish_every_time_step: false
  model: ''
  cpg:
    gait: none
    coupling_strength: 1.0
    alpha: 150.0
    amplitude_law: second_order
    amplitude_target: sqrt_mu
    integrator: trapezoidal
    initial_amplitude_max: 0.1
    seed: 0
  pattern:
    step_length: 0.025
    height: 0.3
    ground_clearance: 0.07
    ground_penetration: 0.01
  pd:
    kp: 100.0
    kd: 2.0
  drive:
    mu: [1.0, 1.0, 1.0, 1.0]
    omega_swing: [12.566370614359172, 12.566370614359172, 12.566370614359172, 12.566370614359172]
    omega_stance: [12.566370614359172, 12.566370614359172, 12.566370614359172, 12.566370614359172]
    x_offset: [0.0, 0.0, 0.0, 0.0]
  terrain:
    kind: gaps
    run_up: 2.787
    start_x: -0.51
    num_gaps: 4
    gap_width_min: 0.14
    gap_width_max: 0.2
    widths: [0.3, 0.3, 0.3, 0.4, 0.4, 0.4]
    platform_length: 0.14
    platform_lengths: [0.1, 0.1, 0.1, 0.15, 0.15]
    landing_length: 3.3
    depth: 0.7
    lateral_width: 3.0
    friction: 0.8
    seed: 0
    num_series: 5
    series_spacing: 3.3
    stone_gap_y: 0.06
  policy: ''
  v_des: 0.0
  state_source: ground_truth
  log_period: 0.01
  schedule: []
action:
  mu_range: [1.0, 16.0]
  omega_range: [-5.0, 40.0]
  omega_max_schedule: []
  x_offset: true
  x_offset_range: [-0.07, 0.07]
  scale: 0.25
  nonfinite: zero
observation:
  groups: [blind, feet_gap_distances]
reward:
  weights:
    base_orientation: 0.0
    base_velocity_tracking: 0.0001
    forward_progress: 8.00723
    gravity_xy: -0.2
    gravity_z: -0.30003
    peak_contact_force: -0.001
    power: -0.0001
  v_max: 1.2
  overspeed_slope: 0.13
  velocity_tracking_scale: 0.25
  contact_force_threshold: 180.0
  power_mode: abs_power
episode:
  duration: 20.0
  fall_height: 0.19
  trunk_contact_threshold: 1.0
  v_des_range: [1.0, 1.243]
  v_des: 0.0
  terrain_pool: 1
  terrain_cache_size: 1
  metrics: true
  metrics_dcm: false
randomisation:
  friction: [0.2, 1.5]
  added_base_mass: [-1.0, 6.0]
  base_com_offset: []
  pd_gain_scale: []
  observation_noise: {}
  action_latency_steps: []
  push_force: []
  push_interval: [1.0, 3.0]
  push_duration: 0.1
