# Open-loop pronk on flat ground (all four feet together, short fast swings so the body barely
# drops): the CPG with the pronk coupling (Supplementary S.4) and a constant drive tuned so that
# the feet step in the pronk's pattern without falling.
#   dt-drake simulate diagrams/flat_pronk.yaml --duration 6 --json pronk.json
#
# Why these values.  The A1 carries 60 % of its weight on the rear feet when they stand under the
# hips, so a pronk pitched nose-up, the front feet touched the ground for a moment and bounced
# (0 of 17 strides a pronk).  All feet 3 cm behind their hips even out the load; short steps (mu
# 0.5: 2.5 cm) and a deeper stance (2 cm) keep the pitching small.  4 Hz at duty 0.82: a 45 ms
# swing, in which the body drops about 1 cm.  Measured: 35 of 35 strides after the first second
# labelled "pronk" in 10 s, 0.09 m/s, no fall, and every stride still "pronk" with any one of f,
# duty, mu, x_offset, clearance, penetration moved by about 10 %.
duration: 10.0
cpg:
  gait: pronk
pattern:
  ground_penetration: 0.02
drive:
  mu: [0.50, 0.50, 0.50, 0.50]
  # Stride frequency 4.0 Hz with duty factor 0.82: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [69.81, 69.81, 69.81, 69.81]
  omega_stance: [15.32, 15.32, 15.32, 15.32]
  x_offset: [-0.03, -0.03, -0.03, -0.03]
terrain:
  kind: flat
