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
    amplitude_target: mu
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
    run_up: 3.0
    start_x: -1.0
    num_gaps: 8
    gap_width_min: 0.14
    gap_width_max: 0.2
    widths: []
    platform_length: 0.14
    platform_lengths: []
    landing_length: 15.0
    depth: 0.5
    lateral_width: 2.0
    friction: 0.8
    seed: 0
    num_series: 1
    series_spacing: 2.0
    stone_gap_y: 0.06
  policy: ''
  v_des: 0.0
  state_source: ground_truth
  log_period: 0.01
  schedule: []
action:
  mu_range: [0.5, 4.0]
  omega_range: [0.0, 40.0]
  omega_max_schedule: []
  x_offset: true
  x_offset_range: [-0.07, 0.07]
  scale: 1.0
  nonfinite: zero
observation:
  groups: [blind, feet_gap_distances]
reward:
  weights:
    base_orientation: -0.25
    forward_progress: 8.0
    peak_contact_force: -0.0001
    power: -1.0e-05
  v_max: 0.0
  overspeed_slope: 0.0
  velocity_tracking_scale: 0.25
  contact_force_threshold: 180.0
  power_mode: power
episode:
  duration: 10.0
  fall_height: 0.15
  trunk_contact_threshold: 1.0
  v_des_range: [1.0, 1.0]
  v_des: 0.0
  terrain_pool: 100
  terrain_cache_size: 100
  metrics: true
  metrics_dcm: false
randomisation:
  friction: [0.5, 0.5]
  added_base_mass: []
  base_com_offset: []
  pd_gain_scale: []
  observation_noise: {}
  action_latency_steps: []
  push_force: []
  push_interval: [1.0, 3.0]
  push_duration: 0.1
