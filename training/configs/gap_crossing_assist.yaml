# A dead end (training/runs/INDEX.md): gap_assist and its source gap_pronk left the tree: `git
# checkout 04a85b8 -- training/runs/gap_pronk` before a new run.
# gap_assist (docs/journal/training-sessions.md, session 18): the paper's gap setting (no coupling,
# w_ij = 0, judged so), started from the pronk-coupled gap drive training/runs/gap_pronk, with the
# training aid coupling_assist: the pronk's coupling w_ij = 1 at the first sample, falling linearly
# to 0 at 2M samples and held there.  Every episode starts at the trot's phases, as in evaluation
# (with the pronk coupling the exact trot is an equilibrium, an unstable one, so the drive's own
# omega decides when it leaves it).  The question: does a drive that pronks over the gaps with the
# coupling's help keep the pronk, and where does it leave the trot, once it must hold the pronk
# alone?  Everything else as gap_crossing_wider.yaml from the paper's widths on.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../runs/gap_pronk
# Within issue 10's 1e7 with the lineage before it (flat_pronk_probe and gap_pronk; the config
# test checks the sum against their committed learning curves).
total_timesteps: 5000000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
coupling_assist:
  gait: pronk
  strength: [1.0, 0.0]
  until: 2000000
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
