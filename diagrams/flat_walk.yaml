# Open-loop walk on flat ground (lateral-sequence walk: FR, RL, FL, RR footfalls a quarter cycle
# apart, three or four feet down all the time): the CPG with the walk coupling (Supplementary S.4)
# and a constant drive tuned so that the feet step in the walk's pattern without falling.
#   dt-drake simulate diagrams/flat_walk.yaml --duration 6 --json walk.json
#
# Why these values.  With the centre of mass on the diagonal of every three-leg support triangle, a
# slow walk tips towards the swinging foot and lifts the diagonally opposite one (at 2 Hz both front
# feet touched down twice per stride: 0 of 19 strides a walk).  A fast, short swing (3 Hz at duty
# 0.85: 50 ms) gives the body no time to tip; the rear feet a little back (x_offset -0.035) and the
# front feet a little forward even out the load (the A1 otherwise carries 60 % on its rear feet);
# a deeper stance (ground_penetration 0.03) keeps the stance feet loaded.  Measured: 26 of 26
# strides after the first second labelled "walk" in 10 s, 0.24 m/s, no fall, and every stride still
# "walk" with any one of f, duty, mu, x_offset, clearance, penetration moved by about 10 %.
duration: 10.0
cpg:
  gait: walk
pattern:
  ground_clearance: 0.045
  ground_penetration: 0.03
drive:
  mu: [0.65, 0.65, 0.65, 0.65]
  # Stride frequency 3.0 Hz with duty factor 0.85: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [62.83, 62.83, 62.83, 62.83]
  omega_stance: [11.09, 11.09, 11.09, 11.09]
  x_offset: [0.015, 0.015, -0.035, -0.035]
terrain:
  kind: flat
