# Open-loop pronk on flat ground (all four feet together: short, fast swings so the body barely drops): the CPG with the pronk coupling
# (Supplementary S.4) and a constant drive tuned to run without falling.
#   dt-drake simulate diagrams/flat_pronk.yaml --duration 5 --json pronk.json
duration: 10.0
cpg:
  gait: pronk
drive:
  mu: [0.80, 0.80, 0.80, 0.80]
  # Stride frequency 4.0 Hz with duty factor 0.8: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [62.83, 62.83, 62.83, 62.83]
  omega_stance: [15.71, 15.71, 15.71, 15.71]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
