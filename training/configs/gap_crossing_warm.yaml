# Gap crossing from a trotting start (session 13): training/configs/gap_crossing.yaml, the paper's
# setting (no coupling, a = [mu, omega, x_off], case 19's reward, observation case 1) with its
# documented changes (2.5 ms physics, 1.5 m run-up, a width curriculum), started from the committed
# flat trot policy instead of a fresh network (the issue's "warm start from a flat policy"; not in
# the paper).  Every gap run from a fresh network (docs/training.md, sessions 5-12) settled into a
# four-beat lateral-sequence walk on the run-up within its first samples and kept it over the
# gaps; the flat trot policy keeps its trot uncoupled at 1 m/s (97 % of its strides, seeds
# 1000-1002), and warm-started onto the gap task, before any gap training, it trots on the run-up
# and crosses the first gap of 4 of 4 episodes.  The question is which gait PPO then finds
# over the gaps.
#
# Training aids the shipped gap policy used (docs/training.md), kept: 8-gap courses 10 m wide,
# half the envs at 1 ms, restarts on the run-up and among the gaps, no entropy bonus with a fixed
# exploration std (--action-std 0.3 at the start).  No action-rate penalty: case 19's reward as
# the paper has it.  A first try with gap_gait's -0.01 and std 0.5 (0.69M samples) trotted on
# the run-up but plateaued at 25 % of the 8-12 cm gaps; the penalty on the noise alone was about
# 0.06 per step, three quarters of the forward-progress reward, and the trot's drive switches
# omega every half stride.
env_id: dt_drake/GapCrossing-v0
env_config: observation_cases/01_all_feet_distances.yaml
env_overrides:
  - scenario.plant_config.time_step=0.0025
  - scenario.terrain.run_up=1.5
  - scenario.terrain.num_gaps=8
  - scenario.terrain.lateral_width=10
  - episode.terrain_pool=100
  - episode.terrain_cache_size=100
warm_start: ../../models/policies/flat_trot
total_timesteps: 10000000
n_envs: 8
seed: 0
checkpoint_every: 100000
worker_time_steps: [0.001, 0.0025]
curriculum:
  gap_widths: [[0.04, 0.08], [0.08, 0.12], [0.11, 0.16], [0.14, 0.20]]
  promote_at: 0.6
  window: 100
run_up_restarts:
  probability: 0.5
  save_x: [1.0, 3.4]
  capacity: 32
  confirm_steps: 20
ppo:
  ent_coef: 0.0
  # The first 1.58M samples ran at Table S.1's learning rate 1e-4 and KL target 0.01: every
  # update stopped inside its first epoch (the warm network with a std of 0.3 passes 1.5 x the KL
  # target within a few minibatches), and the deterministic policy crossed no more gaps than the
  # untrained transplant.  From 1.58M on, the shipped gap policy's later settings: all 10 epochs run.
  learning_rate: 3.0e-5
  target_kl: 0.03
