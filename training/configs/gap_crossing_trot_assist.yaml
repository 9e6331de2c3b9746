# A dead end (training/runs/INDEX.md): gap_trot_assist and its source gap_energy/judged_1.3M left
# the tree: `git checkout 910b3b5 -- training/runs/gap_energy/judged_1.3M` before a new run.
# gap_trot_assist (docs/journal/training-sessions.md, session 21): the uncoupled drive of gap_energy
# (judged_1.3M: pronks over the gaps, but also on the run-up, and never trots first) shown a trot on
# the run-up.  The training aid coupling_assist holds the trot's coupling only on the run-up: it
# comes off 0.5 m before the first gap's near edge, so the drive meets the gaps uncoupled, as
# judged.  Its strength falls from 3 (at 1 the trot coupling cannot hold the trot against this
# drive's own omega: the base stalls) to 0 at 1.2M samples.  The question: does a drive that has run
# the trot on the run-up keep it once the coupling is gone, with reward case 22's power weight
# making the trot worth about a tenth more reward there (session 20), and leave it for the pronk at
# the gaps?  A 2.5 m run-up (not 1.5 m) leaves the judge several run-up strides after evaluate's
# first settling second; restart lines move with it.  Everything else as gap_crossing_energy.yaml.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=2.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
  - reward.weights.power=-0.0001
warm_start: ../runs/gap_energy/judged_1.3M
# Within issue 10's 1e7 with the lineage before it (flat_pronk_probe, gap_pronk, gap_assist and
# gap_energy's first 1.3M; the config test checks the sum against their committed curves).
total_timesteps: 3000000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
coupling_assist:
  gait: trot
  strength: [3.0, 0.0]
  until: 1200000
  release_before_gap: 0.5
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
