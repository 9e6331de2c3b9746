# Gap crossing, the smooth-exploration variant (session 5): training/configs/gap_crossing.yaml
# (the paper's setting with its three documented changes: 2.5 ms physics, 1.5 m run-up, the width
# curriculum) plus three training aids, not in the paper, against the bang-bang policy the plain
# exploration grew (Table S.1's entropy bonus with clipped actions took the action std from 1.0
# to 1.33, and the deterministic policy's actions sit at the box's corners, switching every few
# control steps):
#   - a fixed exploration std of 0.5 (--action-std 0.5 at the start, no entropy bonus);
#   - an action-rate penalty -0.001 ||a_t - a_(t-1)||^2;
#   - training episodes start at x ~ U[0, 0.9] m (run-ups of 0.6-1.5 m; evaluation: 1.5 m).
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  # 100 terrains per worker, all kept built: pydrake does not free a Diagram that holds both the
  # plant and Python systems (about 0.7 MB per rebuild, measured), so a fresh terrain every
  # episode (the paper's draw, terrain_pool 0) grows each worker by 30 MB a minute.
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
  - reward.weights.action_rate=-0.001
total_timesteps: 35000000
# Eight workers on two cores: while the learner computes one batch of actions the others step.
# From scratch, 24,576 samples, quiet 2-vCPU machine (docs/journal/performance-sessions.md, session 7): 117 and
# 131 s with 8 against 140 and 158 s with 4, 1.2 x the samples/s.  The batch stays 4096 (512
# steps per worker instead of 1024); a run resumed from a 4-worker checkpoint keeps its batch.
# Each worker keeps its 100 terrains built: about 0.7 GB, 6 GB for the eight.
n_envs: 8
seed: 0
checkpoint_every: 100000
curriculum:
  gap_widths: [[0.04, 0.08], [0.08, 0.12], [0.11, 0.16], [0.14, 0.20]]
  # 75 %: with a small std the stochastic training policy acts like the deterministic one.
  promote_at: 0.75
  window: 100
start_x_range: [0.0, 0.9]
ppo:
  ent_coef: 0.0
