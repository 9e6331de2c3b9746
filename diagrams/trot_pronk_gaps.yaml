# The scripted trot -> pronk of diagrams/trot_to_pronk.yaml on the gap course of
# diagrams/gaps_open_loop.yaml (4 gaps of U[0.14, 0.20] m, 0.14 m platforms, 1.5 m run-up): the
# switch comes once the base is 1.3 m before the first gap (x = 0.2 m), so that the pronk has
# settled when the front feet reach it, as the paper's policy pronks from the gaps on.
#   dt-drake simulate diagrams/trot_pronk_gaps.yaml --json trot_pronk_gaps.json --plot tpg_plots
#
# An open-loop pronk does not see the gaps: it lands where its 0.2 m strides put it.  Measured
# (1 ms, --seed 0 to 5, which draws the course and the initial amplitudes): the switch at
# 1.43-1.45 s, trot -> pronk at 1.85-2.03 s, then it crosses 1 or 2 of the 4 gaps and falls into
# the next at 2.99-3.46 s (seed 0, as shipped: 1 gap, a fall at 2.99 s).  Crossing them takes a
# drive that places the feet: the study's gap policy.
duration: 10.0
cpg:
  gait: trot
pattern:
  step_length: 0.025
drive:
  # diagrams/trot_to_pronk.yaml's trot (flat_trot.yaml's 0.05 m step at mu 2 on a 0.025 m
  # step length).
  mu: [2.0, 2.0, 2.0, 2.0]
  omega_swing: [23.80, 23.80, 23.80, 23.80]
  omega_stance: [11.72, 11.72, 11.72, 11.72]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: gaps
  num_gaps: 4
  gap_width_min: 0.14
  gap_width_max: 0.20
  platform_length: 0.14
  run_up: 1.5
  landing_length: 15.0
  seed: 0
schedule:
  # the pronk of diagrams/trot_to_pronk.yaml
  - x: 0.2
    ramp: 0.1
    cpg:
      gait: pronk
    drive:
      mu: [3.0, 3.0, 3.0, 3.0]
      omega_swing: [40.0, 40.0, 40.0, 40.0]
      omega_stance: [35.0, 35.0, 35.0, 35.0]
      x_offset: [-0.06, -0.06, -0.06, -0.06]
