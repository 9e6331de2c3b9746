# A dead end (training/runs/INDEX.md): gap_pronk and its source flat_pronk_probe left the tree: `git
# checkout f138637 -- training/runs/flat_pronk_probe` before a new run.
# gap_pronk (docs/journal/training-sessions.md, session 18): is a pronk viable over the gaps here?
# The paper's robot, held to a walk, trot or bound by the coupling, does not learn the gaps well
# (Discussion) and, free, pronks over them; ours, free (w_ij = 0) from a trot, crosses them with a
# split trot and never meets a pronk it can run.  This is gap_crossing_wider.yaml with the pronk
# coupling (w_ij = 1, p = 0: Supplementary, "Phase biases") held on throughout, warm-started from
# the flat-ground pronk drive training/runs/flat_pronk_probe instead of the flat trot, so its
# learning curve (curriculum level against samples) and judged crossing compare with the uncoupled
# trot-started lineage gap_warm -> gap_omega -> gap_omega_wider.  A coupling ablation (Fig. 5's
# constrained gaits), not the paper's gap setting.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
  - scenario.cpg.gait=pronk
warm_start: ../runs/flat_pronk_probe
total_timesteps: 10000000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
curriculum:
  gap_widths: [[0.04, 0.08], [0.08, 0.12], [0.11, 0.16], [0.14, 0.20],
               [0.14, 0.24], [0.14, 0.27], [0.14, 0.30]]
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
