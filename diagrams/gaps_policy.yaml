# The gap-crossing policy (models/policies/gap_crossing) over 4 consecutive gaps, widths
# ~ U[0.14, 0.20] m with 0.14 m platforms (paper Methods "Training ... Gap Crossing"), at the
# paper's 1 kHz.  The policy sees the distances of its feet to the next gap (observation case 1,
# Fig. 5) and drives mu, omega and x_offset of the uncoupled oscillators at 100 Hz; v_des = 1 m/s.
# Run from the repository root (the policy path is relative to it):
#   dt-drake simulate diagrams/gaps_policy.yaml --json gaps_policy.json
# Seed 1001 is a course no training run saw (training pools use terrain seeds 0-799); the shipped
# policy crosses its 4 gaps, and all 4 of each of seeds 1000-1009 (--set terrain.seed=S).  The
# course is 10 m wide, as its last training courses were: it drifts sideways after the gaps and
# leaves a 2 m wide course (the terrain's default) about 2 m past the last gap (its README).
# The hardware course: diagrams/gaps_hardware.yaml.
duration: 10.0
policy: models/policies/gap_crossing
v_des: 1.0
# The CPG (no coupling), the pattern formation and the PD gains are the policy's own (its env.yaml).
terrain:
  kind: gaps
  num_gaps: 4
  gap_width_min: 0.14
  gap_width_max: 0.20
  platform_length: 0.14
  # The policy's training run-up (training/configs/gap_crossing.yaml).
  run_up: 1.5
  # Not in the paper, which gives no width; the official terrain's gaps span its full width.
  lateral_width: 10.0
  # The env's landing (GapCrossing-v0), long enough for 10 s at the policy's 1.1 m/s.
  landing_length: 15.0
  seed: 1001
