# Issue 34, step 1 (b): the authors' Isaac Gym gap-crossing setting (their public code,
# MiladShafiee/DeepTransition, legged_gym/envs/base/quadruped_config.py, quadruped.py,
# utils/terrain.py, CPG.py), uncoupled, from scratch, no training aid.  The premise test's
# trot-coupled twin is this file with scenario.cpg.gait=trot added to env_overrides.
#
# Terrain, as the authors' collision mesh makes it.  Their tiles are 6 m heightfields of 0.05 m
# cells in a row along x; each tile holds four full-width gaps of 5, 5, 5 and 7 cells (0.25, 0.25,
# 0.25, 0.35 m) between 3-cell (0.15 m) strips, ending at the tile's end, and at the next tile's
# start two more 7-cell gaps between 4-cell strips.  The trimesh the robot collides with turns
# every step steeper than the slope threshold into a vertical wall by moving the low vertex one
# cell towards the high one, so each gap gains a cell and each strip loses one: gaps 0.30, 0.30,
# 0.30, 0.40, then 0.40, 0.40 m, strips 0.10 m (0.15 m next to the 0.40 m gaps), 3.30 m of flat
# ground to the next tile's gaps, gaps 0.7 m deep.  That mesh is what the physics sees, so it is
# modelled, not the cell counts.  The robot starts 1.3872 m behind its tile's centre: 2.787 m
# before the first gap's edge, 0.51 m after the far edge of the gap behind it.  Five tiles' worth
# of gaps lie ahead (30 gaps, the last 29.5 m out): 20 s at the 1.2 m/s the reward favours (24 m)
# pass the fourth tile's.  3 m wide, as the tiles.
#
# Drive: the official code's scaling, the raw action times 0.25 then clipped to [-1, 1]
# (action.scale; the action space is [-4, 4]); omega in [-5, 40] rad/s; mu in [1, 16] with
# sqrt(mu) as the amplitude target (alpha 150, the core default); x_off +-7 cm; no coupling;
# the trot's phases and r ~ U(0, 0.1) at every reset (the gap env's defaults).
#
# Reward: legged_gym multiplies each scale by the 0.01 s policy period, so each weight here is
# the config's scale times 0.01 (the env sums weight x term once per control step):
#   locomotion_distance    800.723 -> forward_progress 8.00723, with v_max 1.2 m/s (0.012 m a
#                          step) and overspeed_slope 0.13 (progress beyond the cap costs 0.13 of it)
#   orientation            -20     -> gravity_xy -0.2
#   orientation_yaw        -30.003 -> gravity_z -0.30003
#   energy                 -0.01   -> power -0.0001 in power_mode abs_power (sum |tau_j q_dot_j|)
#   feet_contact_forces    -0.1    -> peak_contact_force -0.001 above 180 N
#   tracking_lin_vel       0.01    -> base_velocity_tracking 0.0001 (sigma 0.25)
# and case 19's base_orientation off.  (A second stored version of quadruped_config.py has
# energy -0.001 and feet_contact_forces -0.01; the ones above are the issue's.)
#
# Termination: base below 0.19 m, or any trunk contact above 1 N (the default threshold);
# 20 s episodes; v_des ~ U[1.0, 1.243] m/s (their lin_vel_x command range; it only enters the
# tracking term and the observation).  Randomisation: friction U[0.2, 1.5], added base mass
# U[-1, 6] kg, both drawn per episode.
#
# Not the authors': the observation is the project's case 1 (blind + all feet's gap distances, as
# gap_premise_*.yaml) instead of their height scan; L_step = step_length x r (the env's 0.025 m:
# 0.025-0.10 m over r in [1, 4]) where their CPG.py maps r in [1, 4] to 0-0.03 m (a constant
# drive of mu 16, x_off 0, omega 28.75 / 40 rad/s runs 1.40 / 0.98 m/s on flat ground at 1 ms
# here, 0.25 / 0.16 m/s at step_length 0.0075, the nearest step_length x r comes to their
# amplitudes); friction drawn per episode where they draw 64 buckets once per robot; the
# foot-force penalty and the trunk contact use normal forces where they use the norm of the net
# contact force; no lateral start offset (theirs U[-0.14, 0.14] m); v_des held per episode
# (theirs redrawn every 5 s); Table S.1's PPO (theirs rsl_rl, [512, 256, 128] elu, lr 1e-3
# adaptive).
# Physics at 2.5 ms for training (gap_crossing.yaml says why); judged at 1 ms, the authors' step.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.cpg.amplitude_target=sqrt_mu
  - scenario.terrain.widths=[0.30, 0.30, 0.30, 0.40, 0.40, 0.40]
  - scenario.terrain.platform_lengths=[0.10, 0.10, 0.10, 0.15, 0.15]
  - scenario.terrain.num_series=5
  - scenario.terrain.series_spacing=3.30
  - scenario.terrain.landing_length=3.30
  - scenario.terrain.run_up=2.787
  - scenario.terrain.start_x=-0.51
  - scenario.terrain.depth=0.7
  - scenario.terrain.lateral_width=3.0
  - action.scale=0.25
  - action.mu_range=[1.0, 16.0]
  - action.omega_range=[-5.0, 40.0]
  - action.x_offset_range=[-0.07, 0.07]
  - reward.weights.forward_progress=8.00723
  - reward.weights.gravity_xy=-0.2
  - reward.weights.gravity_z=-0.30003
  - reward.weights.power=-0.0001
  - reward.weights.peak_contact_force=-0.001
  - reward.weights.base_velocity_tracking=0.0001
  - reward.weights.base_orientation=0.0
  - reward.v_max=1.2
  - reward.overspeed_slope=0.13
  - reward.power_mode=abs_power
  - reward.contact_force_threshold=180.0
  - episode.duration=20.0
  - episode.fall_height=0.19
  - episode.trunk_contact_threshold=1.0
  - episode.v_des_range=[1.0, 1.243]
  - randomisation.friction=[0.2, 1.5]
  - randomisation.added_base_mass=[-1.0, 6.0]
  # Every course is the same, so one terrain: a pool of 1 builds one Diagram per worker (the
  # single engine), and the batched engine needs no more lanes than robots.
  - episode.terrain_pool=1
  - episode.terrain_cache_size=1
total_timesteps: 5000000
engine: batched
robots_per_worker: 16
lanes_per_level: 16
n_envs: 32
seed: 0
# The name issue 34's report (dt-drake experiment transition) looks for under training/runs/.
run_name: gap_official_none
checkpoint_every: 100000
# Issue 34 judges the long runs every 5e6 samples: those checkpoints go to kept/ (committed).
keep_every: 5000000
