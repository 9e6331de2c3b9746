# Open-loop trot on a Unitree A1 through the LCM bridge (or on `dt-drake sim-robot`).
# Dry run first, then live (see README "Running on the A1"):
#   dt-drake bridge diagrams/hardware_trot.yaml --lcm-url "udpm://239.255.76.67:7667?ttl=0" --dry-run --keepalive --log dry.lcmlog
#   dt-drake bridge diagrams/hardware_trot.yaml --lcm-url "udpm://239.255.76.67:7667?ttl=0" --log run.lcmlog --duration 20
duration: 10.0
cpg:
  gait: trot
pd:
  # The motors' PD gains while running (the motor law tau + Kp (q_cmd - q) + Kd (dq_cmd - dq)).
  kp: 100.0
  kd: 2.0
drive:
  # The open-loop trot, dt_drake.core.config.open_loop_trot (tests/test_scenario.py keeps it equal).
  mu: [1.00, 1.00, 1.00, 1.00]
  # Stride frequency 2.5 Hz, duty factor 0.67 (as diagrams/flat_trot.yaml): omega = pi f / (1 - duty)
  # in swing, pi f / duty in stance.  Measured through the LCM loop against sim-robot with a 0.3 s
  # soft start: 1.21 m in 5 s at 500 Hz, 1.18 m at 1 kHz (plain simulation of flat_trot: 1.18 m).
  omega_swing: [23.80, 23.80, 23.80, 23.80]
  omega_stance: [11.72, 11.72, 11.72, 11.72]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
hardware:
  lcm_url: "udpm://239.255.76.67:7667?ttl=0"
  # lcm_server's loop is 2 ms: command at 500 Hz, expect a LowState every 2 ms.
  command_rate: 500.0
  state_period: 0.002
  watchdog_timeout: 0.020
  roll_limit: 0.6
  pitch_limit: 0.6
  # Stand up from wherever the legs are with soft gains: fold them to a crouch, then stand;
  # then blend to pd gains, then trot.
  soft_start_fold_duration: 1.0
  soft_start_fold_q: [0.0, 1.2, -2.6, 0.0, 1.2, -2.6, 0.0, 1.2, -2.6, 0.0, 1.2, -2.6]
  soft_start_duration: 2.0
  soft_start_gain_ramp: 0.5
  soft_kp: 60.0
  soft_kd: 1.5
  damping_kd: 8.0
  torque_limit: 33.5
  power_level: 10
  jump_limit: 0.087
  # A1 footForce is in sensor units, not newtons: calibrate on your robot (the sim sends newtons).
  contact_force_threshold: 20.0
  estimator: complementary
sim_robot:
  # As lcm_server: LowState every 2 ms; the motors' law runs at 1 kHz.
  state_rate: 500.0
  command_timeout: 0.020
