# Fig. 5 case 11: case 1's observation with explicit oscillator coupling forcing a walk
# (w_ij = 1, the gait's phase biases; initial phases = the walk pattern).  Size 78.
# Use: gym.make("dt_drake/GapCrossing-v0", config=<this file>); everything not set here is the
# GapCrossing-v0 default (r2 case 19, a = [mu, omega, x_off], no oscillator coupling, 4 gaps).
# Groups: dt_drake/task/observations.py; "blind" = vestibular (base_rpy, base_lin_vel, base_ang_vel)
# + proprioceptive (joint_pos, joint_vel) + foot_contact + previous_action + cpg (r, r_dot,
# cos/sin theta, theta_dot) + v_des = 70 values.
observation:
  groups: [blind, feet_gap_distances]
scenario:
  cpg:
    gait: walk
    coupling_strength: 1.0
