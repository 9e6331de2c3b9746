# Gap crossing (paper Methods "Training ... Gap Crossing"): no oscillator coupling,
# a = [mu, omega, x_off], reward r2 with case 19's weights (viability high, CoT low, peak force
# low: the env's default), observation = blind + distances of all feet to the next gap (Fig. 5
# case 1), 4 gaps of U[0.14, 0.20] m.  PPO hyper-parameters: Supplementary Table S.1 (defaults).
#
# Physics at 2.5 ms (4 steps per 10 ms control step) instead of the paper's 1 ms: measured in
# docs/training.md, a gap policy trained at 5 ms crosses as many gaps at 2.5 ms as at 1 ms and
# none at 5 ms, so 2.5 ms is the coarsest step that behaves like 1 ms at the gap edges.  Every
# evaluation runs at 1 ms.  Run-up 1.5 m instead of the terrain's 3 m (the paper gives none): the
# episodes meet the gaps twice as early, and the observation (distances to the next gap) does not
# depend on where the run-up starts.  A gap-width curriculum (not in the paper): narrow gaps first,
# the paper's U[0.14, 0.20] m from the fourth level on, each level once 60 % of the gaps of the
# last 100 episodes were crossed (measured against the plain setting in docs/training.md).  The
# first 2.4M samples promoted at 75 %: the 8-12 cm level then plateaued at 55-64 % of its gaps
# with the stochastic training policy while the deterministic policy already crossed 50-68 % of
# the paper's 14-20 cm gaps at 1 ms, so the bar was lowered to 60 % from 2.4M samples on.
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
total_timesteps: 35000000
# The batched engine (docs/training.md): the n_envs robots in one plant per process, split as
# evenly as they go over one process per core (robots_per_worker 0: two plants of 16 on a 2-core
# host, the measured best end to end; --n-envs 1 runs one robot in one process), each process on
# 32 lanes of each curriculum level (the terrain_pool above is the single engine's).  PPO's
# batch stays Table S.1's 4096 = 32 robots x 128 steps.  engine: single runs one Diagram per env.
engine: batched
n_envs: 32
lanes_per_level: 32
seed: 0
checkpoint_every: 100000
# Exploration: Table S.1's entropy bonus 0.01; with it the action std grew from 1.0 to 1.25 (on
# the [-1, 1] action scale) by 2.5M samples.  Tried and undone (docs/training.md): from 2.5M, std
# 0.5 and no bonus; 400k samples later the deterministic policy crossed 9 of 40 of the paper's
# gaps at 1 ms against 18 of 40 before, so the run went on from 2.5M with the bonus and std kept.
curriculum:
  gap_widths: [[0.04, 0.08], [0.08, 0.12], [0.11, 0.16], [0.14, 0.20]]
  promote_at: 0.6
  window: 100
