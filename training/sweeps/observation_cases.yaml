# Paper Fig. 5: the 13 observation / coupling cases of gap crossing, 3 seeds each (39 jobs).
#
#   dt-drake sweep training/sweeps/observation_cases.yaml            # local Ray, one job per core
#   dt-drake sweep training/sweeps/observation_cases.yaml --dry-run  # what each job would do
#
# Each job: training/configs/gap_crossing.yaml (GapCrossing-v0, 2.5 ms physics, r2 case 19, 4 gaps
# of U[0.14, 0.20] m) with the case's env config, one env (n_envs 1, DummyVecEnv: one core per
# job), then 14 seeded episodes judged at 1 ms (Fig. 5: 14 attempts of four gaps) with the lateral
# DCM offset on.  Results: runs/observation_cases/<case>_seed<k>/eval.json, the sweep summary and
# the Fig. 5 table in runs/observation_cases/results/ (dt_drake.experiments.observation_cases).
# A rerun skips finished jobs and resumes the others from their checkpoints.
#
# Budget (2-core machine; one gap-crossing training at 2.5 ms physics runs ~600 samples/s on both
# cores, so two one-core jobs are taken to share about the same 600 samples/s):
#   training   39 jobs x 1e6 samples = 3.9e7 samples / 600 per s ~ 65,000 s ~ 18 h
#   evaluation 39 jobs x 14 episodes x <= 1000 control steps at 1 ms (~150 steps/s a core)
#              ~ <= 95 s a job, ~ 0.5 h on two cores
#   total      ~ 19 h.  1e6 samples is 3 % of the paper's 3.5e7 per policy (39 policies at 3.5e7
#              would take ~26 days here): expect lower success rates than the paper's.
base: ../configs/gap_crossing.yaml
table: observation_cases
seeds: [0, 1, 2]
total_timesteps: 1000000
n_envs: 1
# The single engine (the base config trains batched), one env in the job's process:
# the lidar and height-scan cases need it.
overrides: [engine=single]
evaluation:
  episodes: 14
  seed: 1000
  time_step: 0.001
  overrides: [episode.metrics_dcm=true]
variants:
  - name: 01_all_feet_distances
    env_config: observation_cases/01_all_feet_distances.yaml
  - name: 02_front_feet_distances
    env_config: observation_cases/02_front_feet_distances.yaml
  - name: 03_lidar
    env_config: observation_cases/03_lidar.yaml
  - name: 04_no_contact_booleans
    env_config: observation_cases/04_no_contact_booleans.yaml
  - name: 05_no_proprioception
    env_config: observation_cases/05_no_proprioception.yaml
  - name: 06_no_front_feet_distances
    env_config: observation_cases/06_no_front_feet_distances.yaml
  - name: 07_no_vestibular
    env_config: observation_cases/07_no_vestibular.yaml
  - name: 08_base_distance
    env_config: observation_cases/08_base_distance.yaml
  - name: 09_penetration_only
    env_config: observation_cases/09_penetration_only.yaml
  - name: 10_no_gap_information
    env_config: observation_cases/10_no_gap_information.yaml
  - name: 11_walk_coupling
    env_config: observation_cases/11_walk_coupling.yaml
  - name: 12_trot_coupling
    env_config: observation_cases/12_trot_coupling.yaml
  - name: 13_bound_coupling
    env_config: observation_cases/13_bound_coupling.yaml
