# A scripted gait transition on flat ground: the open-loop trot, then from t = 5 s a fast pronk
# (all four feet together), switched by the scenario's schedule (the Diagram's DriveSchedule).
#   dt-drake simulate diagrams/trot_to_pronk.yaml --duration 10 --log x.npz
# The report's `schedule` section gives the switch's time and base x, the strides after it by
# gait label, the transitions, and Table 1 (CVs and CoT) before and after it.
#
# The trot is diagrams/flat_trot.yaml's (2.5 Hz, duty 0.67) on the pronk's pattern: L_step =
# step_length r, so a 0.025 m step length at mu 2 gives the same 0.05 m step as flat_trot.yaml's
# 0.05 m at mu 1.  The pronk lies in the corner of the action box where it is viable (issue 34:
# omega >= 35 rad/s, the feet 5-7 cm behind the hips; in the middle of the box it tips nose-up):
# the pronk coupling, mu 3, omega 40 rad/s in swing and 35 in stance, x_off -0.06 m, on the gap
# env's pattern (step length 0.025 m, height 0.30, clearance 0.07, penetration 0.01; with
# flat_pronk.yaml's pattern it falls).  The change blends in over 0.1 s.
# Measured (the command above, 1 ms, 10 s): no fall; trot at 0.25 m/s from 1 to 5 s, trot -> pronk
# 0.41 s after the switch, all 27 strides after it labelled pronk, 1.26 m/s from 6 to 10 s.
duration: 10.0
cpg:
  gait: trot
pattern:
  step_length: 0.025
drive:
  mu: [2.0, 2.0, 2.0, 2.0]
  # Stride frequency 2.5 Hz with duty factor 0.67: omega = pi f / (1 - duty) while a leg swings,
  # pi f / duty in stance (each half of the phase circle takes its share of the stride).
  omega_swing: [23.80, 23.80, 23.80, 23.80]
  omega_stance: [11.72, 11.72, 11.72, 11.72]
  x_offset: [0.0, 0.0, 0.0, 0.0]
terrain:
  kind: flat
schedule:
  - time: 5.0
    ramp: 0.1
    cpg:
      gait: pronk
    drive:
      mu: [3.0, 3.0, 3.0, 3.0]
      omega_swing: [40.0, 40.0, 40.0, 40.0]
      omega_stance: [35.0, 35.0, 35.0, 35.0]
      x_offset: [-0.06, -0.06, -0.06, -0.06]
