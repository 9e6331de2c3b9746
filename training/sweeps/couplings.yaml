# Oscillator couplings in gap crossing (paper Fig. 5 cases 1, 11, 12, 13): walk, trot and bound
# coupling (w_ij = 1) against none, 3 seeds each (12 jobs).  Paper: 48, 13 and 25 % success with
# walk, trot and bound coupling; "none" (case 1) is among the highest, value not in the text.
#
#   dt-drake sweep training/sweeps/couplings.yaml
#
# The same four cases as observation_cases.yaml at twice its budget per job; the couplings table
# (dt_drake.experiments.couplings) also reads that sweep's folder (01_*, 11_*, 12_*, 13_*):
#   python -m dt_drake.experiments.couplings runs/observation_cases runs/observation_cases/couplings
#
# Budget (2-core machine, ~600 samples/s for the whole machine, one one-core job per core):
#   training   12 jobs x 2e6 samples = 2.4e7 samples / 600 per s ~ 40,000 s ~ 11 h
#   evaluation 12 jobs x 14 episodes at 1 ms, <= 95 s a job ~ 10 min on two cores
#   total      ~ 11 h (2e6 samples: 6 % of the paper's 3.5e7 per policy).
base: ../configs/gap_crossing.yaml
table: couplings
seeds: [0, 1, 2]
total_timesteps: 2000000
n_envs: 1
# The single engine (the base config trains batched), one env in the job's process:
# as its results were trained.
overrides: [engine=single]
evaluation:
  episodes: 14
  seed: 1000
  time_step: 0.001
  overrides: [episode.metrics_dcm=true]
variants:
  - name: none
    env_config: observation_cases/01_all_feet_distances.yaml
  - name: walk
    env_config: observation_cases/11_walk_coupling.yaml
  - name: trot
    env_config: observation_cases/12_trot_coupling.yaml
  - name: bound
    env_config: observation_cases/13_bound_coupling.yaml
