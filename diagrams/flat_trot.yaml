# Open-loop trot on flat ground (diagonal pairs in phase): the CPG with the trot coupling
# (Supplementary S.4) and a constant drive tuned to run without falling.
#   dt-drake simulate diagrams/flat_trot.yaml --duration 5 --json trot.json
duration: 10.0
cpg:
  gait: trot
drive:
  # The open-loop trot, dt_drake.core.config.open_loop_trot (tests/test_scenario.py keeps it equal).
  mu: [1.00, 1.00, 1.00, 1.00]
  # Stride frequency 2.5 Hz with duty factor 0.67: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [23.80, 23.80, 23.80, 23.80]
  omega_stance: [11.72, 11.72, 11.72, 11.72]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
