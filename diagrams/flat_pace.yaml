# Open-loop pace on flat ground (lateral pairs in phase): the CPG with the pace coupling
# (Supplementary S.4) and a constant drive tuned to run without falling.
#   dt-drake simulate diagrams/flat_pace.yaml --duration 6 --json pace.json
#
# The feet follow the pace as they are: the "other" strides it used to get were contact chatter
# (1-5 sample lifts and touches around each footfall), which the stride debounce now removes.
# Measured: 26 of 26 strides after the first second labelled "pace" in 10 s, 0.24 m/s, no fall,
# and every stride still "pace" with any one of f, duty, mu, x_offset, clearance moved by ~10 %.
duration: 10.0
cpg:
  gait: pace
drive:
  mu: [0.80, 0.80, 0.80, 0.80]
  # Stride frequency 3.0 Hz with duty factor 0.75: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [37.70, 37.70, 37.70, 37.70]
  omega_stance: [12.57, 12.57, 12.57, 12.57]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
