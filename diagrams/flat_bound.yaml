# Open-loop bound on flat ground (front pair, then rear pair half a cycle later): the CPG with the
# bound coupling (Supplementary S.4) and a constant drive tuned so that the feet step in the bound's
# pattern without falling.
#   dt-drake simulate diagrams/flat_bound.yaml --duration 6 --json bound.json
#
# Why these values.  While one pair swings the body pitches about the other (about g / 0.18 m =
# 55 rad/s^2), and a fast swing that lands hard throws it into the air: at 3 Hz, duty 0.75 and 7 cm
# clearance the front feet touched down twice per stride and the robot hopped (4 of 22 strides a
# bound).  Here the pitching is the gait: 5.25 Hz (near the body's pitch resonance on its PD legs),
# duty 0.63, a low swing (5 cm) on a slightly crouched body (0.285 m), a shallow stance (1 cm);
# the front feet 6.5 cm behind their hips and the rear ones 3.2 cm behind carry the load evenly.
# Measured: 47 of 47 strides after the first second labelled "bound" in 10 s, 0.18 m/s, no fall,
# and at least 96 % "bound" with any one of f, duty, mu, x_offset, clearance, penetration, height
# moved by about 10 %.
duration: 10.0
cpg:
  gait: bound
pattern:
  height: 0.285
  ground_clearance: 0.05
  ground_penetration: 0.01
drive:
  mu: [0.65, 0.65, 0.65, 0.65]
  # Stride frequency 5.25 Hz with duty factor 0.63: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [44.58, 44.58, 44.58, 44.58]
  omega_stance: [26.18, 26.18, 26.18, 26.18]
  x_offset: [-0.065, -0.065, -0.032, -0.032]
terrain:
  kind: flat
