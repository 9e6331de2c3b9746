# A dead end (training/runs/INDEX.md): gap_trot_mixed and its source gap_trot_pronk left the tree:
# `git checkout dc3175d -- training/runs/gap_trot_pronk` before a new run.
# gap_trot_mixed (docs/journal/training-sessions.md, session 23): the trot lineage's gap_trot_pronk
# (trots on the run-up in 50 of 50 episodes, crosses 0.99 of 4 paper gaps after its 2.5 m run-up,
# but 0.78 after 3 m and 0.01 after 1.5 m) trained on run-ups of every length from 1.5 to 3 m.
# Every episode of gap_trot_pronk started from one state at x = 0, so the first gap came at one
# point of its pattern; start_x_range (a training aid, not in the paper; evaluation always starts at
# x = 0) starts the robot at x ~ U[0, 1.5] m on a 3 m run-up, so it meets the first gap at any
# point.  No coupling, and only the paper's gap widths U[0.14, 0.20] m (the terrain's default; the
# curriculum's wider levels cost the paper's widths, session 17).  Everything else (reward case 19,
# observation case 1, 8-gap 10 m wide courses, restarts among the gaps, half the workers at 1 ms) as
# gap_crossing_pronk_assist_gaps.yaml; the restart lines move 0.5 m with the run-up.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=3.0
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../runs/gap_trot_pronk
# Within issue 10's 1e7 with the lineage before it: the flat trot's 802,816, judged_5.61M's
# 5,614,312 and gap_trot_pronk's 1,765,344 (the config test checks the sum against the
# committed curves).
total_timesteps: 1800000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
start_x_range: [0.0, 1.5]
run_up_restarts:
  probability: 0.5
  save_x: [2.0, 4.9]
  capacity: 32
  confirm_steps: 20
ppo:
  ent_coef: 0.0
  learning_rate: 3.0e-5
  target_kl: 0.03
