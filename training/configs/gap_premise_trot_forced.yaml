# Issue 34, step 1 (a), the forced-gait test made to force: gap_premise_trot.yaml with the trot
# coupling at w_ij = 20 instead of the paper's 1.  At w_ij = 1 the coupling pulls at most a few
# rad/s while the trained drive spreads the four omegas over 40 rad/s, and the premise runs'
# oscillators sat in the trot in 0.07-0.09 of their run-up (docs/training.md).  Replayed through
# the oscillators alone, the 5.0M premise policies' own drives stay in the trot in 0.97-1.00 of
# their control steps at w_ij = 20, against 0.01-0.06 at 1 and 0.54-0.70 at 10
# (`python -m dt_drake.analysis.coupling_replay` on their judged episode logs, 1 ms and 2.5 ms
# alike).  Everything else is gap_premise_trot.yaml's: from scratch, no training aid, the paper's
# PyBullet geometry at friction 0.5, the same seed and budget.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.cpg.gait=trot
  - scenario.cpg.coupling_strength=20.0
  - scenario.terrain.num_gaps=8
  - randomisation.friction=[0.5, 0.5]
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
total_timesteps: 5000000
# The batched engine (docs/training.md): 2 processes of 16 robots, each on its own lanes.
engine: batched
robots_per_worker: 16
n_envs: 32
seed: 0
checkpoint_every: 100000
# Issue 34 judges the long runs every 5e6 samples: those checkpoints go to kept/ (committed).
keep_every: 5000000
