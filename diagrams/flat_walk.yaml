# Open-loop walk on flat ground: the CPG with the walk coupling (Supplementary S.4), a constant drive.
# dt-drake simulate diagrams/flat_walk.yaml --duration 5 --json out/walk.json
duration: 10.0
cpg:
  gait: walk
drive:
  mu: [1.0, 1.0, 1.0, 1.0]
  # Stride frequency f = 2 Hz; swing at 1.5 f, stance at 0.75 f (duty factor 2/3).
  omega_swing: [18.85, 18.85, 18.85, 18.85]
  omega_stance: [9.42, 9.42, 9.42, 9.42]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
