# The open-loop trot of flat_trot.yaml sent over 4 consecutive gaps, widths ~ U[0.14, 0.20] m with
# 0.14 m platforms (paper Methods "Training ... Gap Crossing").  Without a supraspinal drive that
# sees the gaps it is expected to fall into one: the report says so (fell, gaps_crossed).
#   dt-drake simulate diagrams/gaps_open_loop.yaml --json gaps.json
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
  num_gaps: 4
  gap_width_min: 0.14
  gap_width_max: 0.20
  platform_length: 0.14
  # A 1.5 m run-up: the open-loop trot reaches the gaps within the 10 s.
  run_up: 1.5
  seed: 0
