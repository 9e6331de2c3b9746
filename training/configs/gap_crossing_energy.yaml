# A dead end (training/runs/INDEX.md): gap_energy and its source gap_assist left the tree: `git
# checkout 876d478 -- training/runs/gap_assist` before a new run.
# gap_energy (docs/journal/training-sessions.md, session 20): gap_assist's uncoupled drive (w_ij = 0
# in training and judging) with reward case 22 instead of 19: the paper's medium power weight,
# alpha_3 = -1e-4 (Supplementary Table S.2), ten times case 19's.  gap_assist pronks over the gaps
# but half-bounds on the run-up at a CoT of 1.40, where the flat trot runs at 0.71; the question is
# whether a power penalty that makes that difference worth about a tenth of the forward-progress
# reward brings the trot back on the run-up while viability keeps the pronk over the gaps.  Started
# from training/runs/gap_assist (2.78M samples, no coupling since 2M); everything else as
# gap_crossing_assist.yaml after its assist ended.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
  - reward.weights.power=-0.0001
warm_start: ../runs/gap_assist
# Within issue 10's 1e7 with the lineage before it (flat_pronk_probe, gap_pronk, gap_assist;
# the config test checks the sum against their committed learning curves).
total_timesteps: 2400000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
curriculum:
  gap_widths: [[0.14, 0.20], [0.14, 0.24], [0.14, 0.27], [0.14, 0.30]]
  promote_at: 0.6
  window: 100
run_up_restarts:
  probability: 0.5
  save_x: [1.0, 3.4]
  capacity: 32
  confirm_steps: 20
ppo:
  ent_coef: 0.0
  learning_rate: 3.0e-5
  target_kl: 0.03
