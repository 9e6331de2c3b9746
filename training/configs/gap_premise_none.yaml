# Issue 34, step 1 (a): the viability premise on the paper's PyBullet gap geometry, uncoupled.
# Trained from scratch with no training aid (no warm start, curriculum, restarts or assist), so
# that it and gap_premise_trot.yaml differ in one thing only: the oscillators' coupling.
# Geometry (paper Methods, "Gap crossing"): 8 gaps of U[0.14, 0.20] m between 0.14 m platforms,
# the terrain's 3 m run-up; reward case 19 and observation case 1 (the env's defaults, Fig. 5).
# Friction 0.5 on every surface: PyBullet's effective default (link 0.5 x plane 1.0), the one
# physical setting measured to move pronk viability (issue 34); the project's default is 0.8.
# Physics at 2.5 ms for training (gap_crossing.yaml says why); judged at 1 ms.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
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
