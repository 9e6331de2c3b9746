# A dead end (training/runs/INDEX.md): gap_trot_pronk left the tree (files at dc3175d); its source
# gap_omega_wider/judged_5.61M is kept.
# gap_trot_pronk (docs/journal/training-sessions.md, session 22): the trot lineage's best gap
# policy, gap_omega_wider/judged_5.61M (trots on a long run-up uncoupled, 47 of 50 episodes after 3
# m, and crosses the paper's gaps in a split trot), shown a pronk over the gaps only.  The training
# aid coupling_assist puts the pronk's coupling on 0.6 m before the first gap's near edge and holds
# it for the rest of the episode, so the run-up stays the drive's own, as judged.  Its strength
# falls from 1.5 to 0 over 1.2M samples: 3-episode checks of judged_5.61M at 2.5 ms (seeds
# 1000-1002) stall the base before the gaps at 3 and fall at the first gaps at 1 and 1.5.  The
# question: does a drive that trots by itself on the run-up and is shown a pronk at the gaps take
# the pronk over alone, and where?  Session 19 found a pronk shown by the coupling does outlast it
# over the gaps.  A 2.5 m run-up, so the judge sees several run-up strides; restart lines move with
# it.  Everything else (reward case 19, observation case 1, the seven-level width curriculum from
# the paper's widths on) as gap_crossing_wider.yaml, the config judged_5.61M was trained with.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=2.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../runs/gap_omega_wider/judged_5.61M
# Within issue 10's 1e7 with the lineage before it (the flat trot's 802,816 and judged_5.61M's
# 5,614,312; the config test checks the sum against the committed curves).
total_timesteps: 3500000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
coupling_assist:
  gait: pronk
  strength: [1.5, 0.0]
  until: 1200000
  engage_before_gap: 0.6
curriculum:
  gap_widths: [[0.14, 0.20], [0.14, 0.24], [0.14, 0.27], [0.14, 0.30]]
  promote_at: 0.6
  window: 100
run_up_restarts:
  probability: 0.5
  save_x: [1.5, 4.4]
  capacity: 32
  confirm_steps: 20
ppo:
  ent_coef: 0.0
  learning_rate: 3.0e-5
  target_kl: 0.03
