# Open-loop pace on flat ground (lateral pairs in phase): the CPG with the pace coupling
# (Supplementary S.4) and a constant drive tuned to run without falling.
#   dt-drake simulate diagrams/flat_pace.yaml --duration 5 --json pace.json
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
