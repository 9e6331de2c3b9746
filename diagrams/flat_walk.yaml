# Open-loop walk on flat ground (lateral-sequence walk, three feet down most of the time): the CPG with the walk coupling
# (Supplementary S.4) and a constant drive tuned to run without falling.
#   dt-drake simulate diagrams/flat_walk.yaml --duration 5 --json walk.json
duration: 10.0
cpg:
  gait: walk
drive:
  mu: [1.00, 1.00, 1.00, 1.00]
  # Stride frequency 2.0 Hz with duty factor 0.75: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [25.13, 25.13, 25.13, 25.13]
  omega_stance: [8.38, 8.38, 8.38, 8.38]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
