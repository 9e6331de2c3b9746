# The paper's hardware gap scenario (Results "Hardware Experimental Results"): four consecutive gaps
# of 0.30, 0.21, 0.18 and 0.14 m with 0.14 m platforms, crossed at 1.3 m/s by the trained policy.
# With the open-loop trot below (no policy) it falls; attach a policy with `policy: RUN_DIR`.
duration: 10.0
cpg:
  gait: trot
drive:
  # The open-loop trot, dt_drake.core.config.open_loop_trot (tests/test_scenario.py keeps it equal).
  mu: [1.00, 1.00, 1.00, 1.00]
  omega_swing: [23.80, 23.80, 23.80, 23.80]
  omega_stance: [11.72, 11.72, 11.72, 11.72]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: gaps
  widths: [0.30, 0.21, 0.18, 0.14]
  platform_length: 0.14
  run_up: 1.5
