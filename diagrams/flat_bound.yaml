# Open-loop bound on flat ground: the CPG with the bound coupling (Supplementary S.4), a constant drive.
# dt-drake simulate diagrams/flat_bound.yaml --duration 5 --json out/bound.json
duration: 10.0
cpg:
  gait: bound
drive:
  mu: [1.0, 1.0, 1.0, 1.0]
  # Stride frequency f = 2 Hz; swing at 1.5 f, stance at 0.75 f (duty factor 2/3).
  omega_swing: [18.85, 18.85, 18.85, 18.85]
  omega_stance: [9.42, 9.42, 9.42, 9.42]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
