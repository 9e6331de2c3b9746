# A fast open-loop pronk on flat ground (all four feet together), in the corner of the action box
# where the pronk is viable (issue 34: omega >= 35 rad/s, the feet 5-7 cm behind the hips; in the
# middle of the box it tips nose-up within 0.6 s): the pronk a gap policy could find, running on
# its own.  diagrams/flat_pronk.yaml is the slow, robust one (0.09 m/s).
#   dt-drake simulate diagrams/flat_pronk_fast.yaml --duration 10 --json pronk_fast.json
#
# The pronk coupling, mu 3 (r -> 3, so L_step = 0.025 m x 3 = 7.5 cm), omega 40 rad/s in swing
# and stance alike (6.4 Hz), all feet 6 cm behind their hips, on the gap env's pattern (step
# length 0.025 m, height 0.30, clearance 0.07, penetration 0.01; with flat_pronk.yaml's pattern
# it falls).  Measured at 1 ms (dt-drake simulate, 10 s): 13.06 m, 1.31 m/s, no fall, min base
# height 0.285 m.  Nearby drives, 10 s each: omega 40 / 40 and x_off -0.07 1.32 m/s; omega 40
# swing / 35 stance with x_off -0.06 1.20 m/s, -0.07 1.23 m/s, -0.05 1.10 m/s; none fell.
duration: 10.0
cpg:
  gait: pronk
pattern:
  step_length: 0.025
  height: 0.30
  ground_clearance: 0.07
  ground_penetration: 0.01
drive:
  mu: [3.0, 3.0, 3.0, 3.0]
  omega_swing: [40.0, 40.0, 40.0, 40.0]
  omega_stance: [40.0, 40.0, 40.0, 40.0]
  x_offset: [-0.06, -0.06, -0.06, -0.06]
terrain:
  kind: flat
