# A dead end (training/runs/INDEX.md): gap_phases left the tree (files at 8a41406); its source
# gap_omega_wider/judged_5.61M is kept.
# gap_phases (docs/journal/training-sessions.md, session 18): gap_crossing_wider.yaml's task,
# started from the gap policy judged best on the paper's widths (gap_omega_wider at 5.61M, a trot on
# the run-up that splits its diagonal pairs over the gaps), with half the training episodes starting
# at random oscillator phases.  Every earlier run started each episode at the trot's phases
# (official code) and kept the phase pattern it drifted into; with no coupling, a pronk is half a
# cycle away for two of the legs, which the exploration noise on omega does not reach.  Started at
# random phases, the drive meets the pronk's phase relations (and every other) and what they are
# worth over gaps up to the hardware course's 0.30 m.  Evaluation starts at the trot's.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../runs/gap_omega_wider/judged_5.61M
# 1e7 less the lineage's 6,417,128 (flat trot 802,816 + gap_omega_wider's 5,614,312), in whole
# batches of 4096.
total_timesteps: 3579904
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
random_phase_share: 0.5
curriculum:
  # The paper's training widths, then on towards the hardware course's 0.30 m.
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
